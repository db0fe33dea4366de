"""The worker process: reused across assets, and an asset that runs too long, grows too large or
kills the process costs that asset a finding, never the run."""

from __future__ import annotations

import threading
import time

import pytest

from tests.audit.defects import chain
from viewer.audit import runner
from viewer.audit.runner import GuardedWorker


@pytest.fixture
def files(tmp_path):
    paths = []
    for k in range(3):
        path = tmp_path / f"chain{k}.glb"
        chain(joints=4 + k).save_glb(path)
        paths.append(str(path))
    return paths


def codes(result):
    return [f["code"] for f in result["record"]["findings"]]


def test_one_process_serves_many_assets(files):
    worker = GuardedWorker(timeout=60)
    try:
        results = [worker.run(p, "still") for p in files]
        assert [r["record"]["status"] for r in results] == ["ok"] * 3
        assert all(r["images"]["still"].startswith(b"\x89PNG") for r in results)
        assert worker.started == 1
    finally:
        worker.close()
    assert worker.proc is None


def test_an_asset_past_its_time_is_stopped_and_the_next_runs(files):
    worker = GuardedWorker(timeout=0.05)  # less than the child's own start: the first asset times out
    try:
        first = worker.run(files[0], "still")
        assert codes(first) == ["load.timeout"] and first["record"]["status"] == "failed"
        assert "still running after 0.05 s" in first["record"]["findings"][0]["message"]
        worker.timeout = 60
        assert worker.run(files[1], "still")["record"]["status"] == "ok"
        assert worker.started == 2
    finally:
        worker.close()


def test_an_asset_over_its_memory_is_stopped(files):
    # the child is ready at ~30 MB (an interpreter with numpy); drawing the thumbnail loads Mesa's
    # llvmpipe, which takes it far past 60 MB: the asset, not the start, goes over
    worker = GuardedWorker(timeout=60, memory_mb=60)
    try:
        result = worker.run(files[0], "still")
        assert codes(result) == ["load.memory"]
        assert "went over 60 MB" in result["record"]["findings"][0]["message"]
        assert worker.started == 1 and worker.proc is None  # killed, and no other started for it
    finally:
        worker.close()


def test_a_child_over_its_memory_before_it_is_ready_is_ended_and_said_so(files):
    worker = GuardedWorker(timeout=60, memory_mb=5)  # the interpreter alone is past 5 MB
    try:
        result = worker.run(files[0], "none")
        assert codes(result) == ["load.memory"]
        assert worker.proc is None  # not left running behind the finding
    finally:
        worker.close()


def test_a_crash_costs_the_asset_and_the_worker_restarts(files):
    worker = GuardedWorker(timeout=60)
    try:
        worker.run(files[0], "none")
        victim = worker.proc

        def kill_soon():  # as a segfault in a native library would: the process just goes
            time.sleep(0.02)
            victim.kill()

        threading.Thread(target=kill_soon).start()
        assert codes(worker.run(files[1], "still")) == ["load.crash"]
        assert worker.run(files[2], "none")["record"]["status"] == "ok"
        assert worker.started == 2
    finally:
        worker.close()


def test_a_grown_process_is_recycled(files, monkeypatch):
    monkeypatch.setattr(runner, "GROWTH_FLOOR_MB", 0)
    monkeypatch.setattr(runner, "GROWTH", 0.5)  # any size counts as grown after the first asset
    worker = GuardedWorker(timeout=60)
    try:
        for p in files:
            assert worker.run(p, "none")["record"]["status"] == "ok"
        assert worker.started == 2  # 1st sets the baseline, 2nd is "grown" and retires the process
    finally:
        worker.close()


@pytest.mark.slow
def test_a_reused_worker_does_not_grow_with_each_model(tmp_path, monkeypatch):
    """Three passes over a dozen different models, thumbnails drawn: the worker's resident memory
    after the third pass stays within 1.25x of its size after the first (each model's GL objects
    are released with it)."""
    from tests.audit.defects import write_defects

    monkeypatch.setattr(runner, "GROWTH_FLOOR_MB", 1e9)  # no recycling: measure the process itself
    paths = sorted(write_defects(tmp_path))
    worker = GuardedWorker(timeout=60)
    try:
        sizes = []
        for _ in range(3):
            for p in paths:
                worker.run(p, "still")
            sizes.append(runner.resident_mb(worker.proc.pid))
        assert worker.started == 1
        assert sizes[2] <= 1.25 * sizes[0], sizes
    finally:
        worker.close()
