"""The audit on a real Dask cluster: a `dask scheduler` and two `dask worker` processes started here
on 127.0.0.1. The cluster's report equals the local pool's; killing a worker mid-run still gives
every asset exactly once."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import viewer
from tests.audit.defects import chain, write_defects
from tests.conftest import ROOT

pytestmark = pytest.mark.oracle  # a Dask cluster of processes

pytest.importorskip("distributed")
DASK = Path(sys.executable).with_name("dask")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(*args) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return subprocess.Popen([str(DASK), *args], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)  # the worker, its nanny and the audit's children alike
    proc.wait(timeout=30)


@pytest.fixture
def cluster():
    if not DASK.exists():
        pytest.skip("the dask command is not installed in this environment")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [_start("scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard")]
    try:
        for k in range(2):
            procs.append(_start("worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard",
                                "--name", f"w{k}", "--death-timeout", "60"))
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=90)
        yield address, procs[1:]
    finally:
        for p in reversed(procs):
            _stop(p)


@pytest.fixture
def library(tmp_path):
    expected = write_defects(tmp_path / "lib")
    for k in range(6):  # a few more, so that a run is still going when a worker is killed
        path = tmp_path / "lib" / f"extra{k}.glb"
        chain(joints=20 + k, names=[f"j{k}_{i}" for i in range(20 + k)]).save_glb(path)
        expected[str(path)] = set()
    return tmp_path / "lib", expected


def _comparable(report) -> list[dict]:
    out = []
    for a in report.assets:
        d = a.to_dict()
        for volatile in ("seconds", "cached"):
            d.pop(volatile)
        out.append(d)
    return out


def test_the_clusters_report_equals_the_local_one(cluster, library, tmp_path):
    address, _ = cluster
    folder, expected = library
    local = viewer.audit([str(folder)], out=tmp_path / "local", jobs=2, thumbnails="still")
    remote = viewer.audit([str(folder)], out=tmp_path / "remote", scheduler=address, thumbnails="still")
    assert sorted(a.path for a in remote.assets) == sorted(expected)
    assert _comparable(remote) == _comparable(local)
    for a in remote.assets:  # the thumbnails came back over the wire and were written here
        assert (tmp_path / "remote" / a.thumbnails["still"]).read_bytes()[:4] == b"\x89PNG"


def test_killing_a_worker_mid_run_loses_nothing_and_duplicates_nothing(cluster, library, tmp_path):
    from viewer.audit.dask_pool import run_dask

    address, workers = cluster
    folder, expected = library
    paths = sorted(expected)
    results = run_dask(paths, "still", address, timeout=120, memory_mb=4096)
    done = [next(results)["record"]]
    _stop(workers[0])  # mid-run: its queued and running tasks go to the other worker
    t0 = time.perf_counter()
    done += [r["record"] for r in results]
    assert sorted(r["path"] for r in done) == paths  # every asset, once
    failed = [(r["path"], r["findings"]) for r in done if r["status"] != "ok"]
    assert not failed  # retried on the survivor, not lost as a crash (the findings say why if not)
    assert time.perf_counter() - t0 < 240
