"""A whole run through the local pool: the report's records, thumbnails, resume from the cache,
Ctrl+C keeping what finished, and the command line's exits."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import viewer
from tests.audit.defects import chain, write_defects
from tests.conftest import ROOT, run_cli
from viewer.audit.records import SCHEMA, Report
from viewer.errors import UsageError


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    folder = tmp_path_factory.mktemp("library")
    expected = write_defects(folder / "defects")
    gltf = folder / "split" / "chain.gltf"  # a .gltf with its buffer beside it: a referenced file
    gltf.parent.mkdir()
    chain().save_gltf(gltf, embed=False, bin_name="chain.bin")
    expected[str(gltf)] = set()
    (folder / "notes.txt").write_text("not a model: skipped by the folder search")
    return folder, expected


@pytest.fixture(scope="module")
def first_run(library, tmp_path_factory):
    folder, _ = library
    out = tmp_path_factory.mktemp("audit")
    return out, viewer.audit([str(folder)], out=out, jobs=2, thumbnails="still")


def test_every_asset_once_with_its_codes(library, first_run):
    _, expected = library
    _, report = first_run
    assert sorted(a.path for a in report.assets) == sorted(expected)
    for a in report.assets:
        assert {f.code for f in a.findings} == expected[a.path], a.path
        assert not a.cached and a.hash


def test_report_json_and_thumbnails(first_run):
    out, report = first_run
    data = json.loads((out / "report.json").read_text())
    assert data["schema"] == SCHEMA and len(data["assets"]) == len(report.assets)
    assert Report.from_dict(data).summary() == report.summary()
    for a in data["assets"]:
        still = out / a["thumbnails"]["still"]
        assert still.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "report.html").read_text().count('id="report-data"') == 1


def test_a_second_run_takes_unchanged_files_from_the_cache(library, first_run, tmp_path):
    folder, _ = library
    out, report = first_run
    again = viewer.audit([str(folder)], out=out, jobs=2)
    assert all(a.cached for a in again.assets)
    assert [a.to_dict()["findings"] for a in again.assets] == [a.to_dict()["findings"] for a in report.assets]
    # change a referenced file: only its model is audited again
    bin_path = folder / "split" / "chain.bin"
    original = bin_path.read_bytes()
    try:
        bin_path.write_bytes(original[:-4] + b"\x00\x00\x80\x7f")  # the last float becomes +inf
        third = viewer.audit([str(folder)], out=out, jobs=1)
    finally:
        bin_path.write_bytes(original)
    redone = [a for a in third.assets if not a.cached]
    assert [a.path for a in redone] == [str(folder / "split" / "chain.gltf")]
    assert redone[0].status == "failed"
    fresh = viewer.audit([str(folder)], out=out, jobs=2, resume=False)
    assert not any(a.cached for a in fresh.assets)


def test_fail_on_levels(first_run):
    _, report = first_run
    assert report.fails("error")  # collapsed_root.glb's skin.joint-scale is an error
    assert report.fails("warning") and not report.fails("never")
    clean = Report(assets=[a for a in report.assets if a.worst is None])
    assert clean.assets and not clean.fails("warning")


def test_cli_exit_codes_and_json(library, tmp_path):
    folder, expected = library
    clean = folder / "defects" / "clean.glb"
    done = run_cli("audit", clean, "--out", tmp_path / "a", "--thumbnails", "none", "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["summary"]["assets"] == 1 and data["assets"][0]["findings"] == []
    broken = folder / "defects" / "collapsed_root.glb"  # skin.joint-scale: an error
    assert run_cli("audit", broken, "--out", tmp_path / "b", "--thumbnails", "none").returncode == 1
    assert run_cli("audit", broken, "--out", tmp_path / "b", "--fail-on", "never").returncode == 0
    missing = run_cli("audit", tmp_path / "nowhere", "--out", tmp_path / "c")
    assert missing.returncode == 2
    assert missing.stderr.strip() == f"error: {tmp_path / 'nowhere'}: no such file or folder"
    glob = run_cli("audit", f"{folder}/**/*.gltf", "--out", tmp_path / "d", "--thumbnails", "none", "--json")
    assert [a["path"] for a in json.loads(glob.stdout)["assets"]] == [str(folder / "split" / "chain.gltf")]


def _audit_children() -> set[int]:
    """Live audit worker processes (``python -m viewer.audit.child``) on this machine."""
    out = set()
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            if b"viewer.audit.child" in cmdline.read_bytes():
                out.add(int(cmdline.parent.name))
        except OSError:
            continue
    return out


@pytest.mark.slow
def test_ctrl_c_keeps_what_finished(tmp_path):
    folder = tmp_path / "many"
    folder.mkdir()
    for k in range(40):
        chain(names=[f"j{k}_{i}" for i in range(4)]).save_glb(folder / f"c{k:02d}.glb")  # 40 distinct files
    out = tmp_path / "out"
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    before = _audit_children()
    # clip strips make each asset ~0.5 s, and the signal goes after the first: a loaded machine that
    # reads the progress lines late still interrupts the run long before its 40th asset
    proc = subprocess.Popen([sys.executable, "-m", "viewer", "audit", str(folder), "--out", str(out), "--jobs", "1",
                             "--thumbnails", "clips"],
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, cwd=ROOT, env=env,
                            # an xdist worker ignores SIGINT, and a child inherits that: Python then installs
                            # no KeyboardInterrupt, and the run would go on to its end
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    for _line in proc.stderr:  # plain progress lines (not a terminal): stop after the first asset
        proc.send_signal(signal.SIGINT)
        break
    rest = proc.stderr.read()
    assert proc.wait(timeout=30) == 130
    assert "Traceback" not in rest and "interrupted:" in rest, rest
    time.sleep(0.5)
    assert not _audit_children() - before  # no worker left behind
    kept = json.loads((out / "report.json").read_text())
    assert kept["interrupted"] and 1 <= len(kept["assets"]) < 40
    assert len(list((out / "cache").glob("*.json"))) == len(kept["assets"])
    t0 = time.perf_counter()
    rest = viewer.audit([str(folder)], out=out, jobs=2, thumbnails="clips")
    assert sum(a.cached for a in rest.assets) == len(kept["assets"]) and len(rest.assets) == 40
    assert time.perf_counter() - t0 < 120


def _gltf_pair(folder, with_bin: bool):
    folder.mkdir(parents=True)
    chain().save_gltf(folder / "scene.gltf", embed=False, bin_name="scene.bin")
    if not with_bin:
        (folder / "scene.bin").unlink()
    return str(folder / "scene.gltf")


def test_identical_files_in_two_folders_are_audited_each_where_it_is(tmp_path):
    good = _gltf_pair(tmp_path / "lib" / "a", with_bin=True)
    bad = _gltf_pair(tmp_path / "lib" / "b", with_bin=False)  # the same .gltf bytes, its buffer missing
    for _ in range(2):  # the second run from the cache must keep them apart too
        report = viewer.audit([str(tmp_path / "lib")], out=tmp_path / "out", jobs=1, thumbnails="still")
        by_path = {a.path: a for a in report.assets}
        assert by_path[good].status == "ok" and by_path[bad].status == "failed"
        assert by_path[good].hash == by_path[bad].hash
    assert all(a.cached for a in report.assets)


def test_a_missing_file_that_appears_is_audited_again(tmp_path):
    path = _gltf_pair(tmp_path / "lib", with_bin=True)
    buffer = (tmp_path / "lib" / "scene.bin").read_bytes()
    (tmp_path / "lib" / "scene.bin").unlink()
    first = viewer.audit([path], out=tmp_path / "out", jobs=1, thumbnails="none")
    assert first.assets[0].status == "failed"
    (tmp_path / "lib" / "scene.bin").write_bytes(buffer)  # the user fixes it
    second = viewer.audit([path], out=tmp_path / "out", jobs=1, thumbnails="none")
    assert not second.assets[0].cached and second.assets[0].status == "ok"


@pytest.mark.slow  # Dask's 30 s connect timeout
def test_a_scheduler_that_cannot_be_reached_keeps_the_last_report(library, tmp_path):
    folder, _ = library
    out = tmp_path / "out"
    viewer.audit([str(folder / "defects" / "clean.glb")], out=out, jobs=1, thumbnails="none")
    before = (out / "report.json").read_text()
    done = run_cli("audit", folder, "--out", out, "--scheduler", "tcp://127.0.0.1:1", timeout=120)
    assert done.returncode == 2 and "cannot connect" in done.stderr and "Traceback" not in done.stderr
    assert (out / "report.json").read_text() == before


def test_bad_jobs_and_a_folder_named_like_a_glob(tmp_path):
    odd = tmp_path / "lib[v2]"
    odd.mkdir()
    chain().save_glb(odd / "a.glb")
    report = viewer.audit([str(odd)], out=tmp_path / "out", jobs=1, thumbnails="none")
    assert [a.path for a in report.assets] == [str(odd / "a.glb")]
    with pytest.raises(UsageError, match="jobs 0: must be at least 1"):
        viewer.audit([str(odd)], out=tmp_path / "out", jobs=0)


def test_a_terminal_gets_a_progress_bar(library, tmp_path):
    """On a terminal (a pty here, which reports no size): tqdm's bar with the count and the rate."""
    import pty

    folder, expected = library
    pid, fd = pty.fork()
    if pid == 0:  # the child: the CLI on the pty's side
        os.chdir(ROOT)
        os.execv(sys.executable, [sys.executable, "-m", "viewer", "audit", str(folder / "defects"), "--out",
                                  str(tmp_path / "out"), "--thumbnails", "none", "--fail-on", "never"])
    out = b""
    while True:
        try:
            chunk = os.read(fd, 4096)
        except OSError:  # the child closed its side
            break
        if not chunk:
            break
        out += chunk
    os.waitpid(pid, 0)
    n = len([p for p in expected if "/defects/" in p])
    text = out.decode(errors="replace")
    assert f"{n}/{n}" in text and "asset/s" in text, text[:800]


def test_a_second_run_stats_unchanged_files_instead_of_reading_them(tmp_path, monkeypatch):
    from viewer.audit import asset, cache

    folder = tmp_path / "lib"
    folder.mkdir()
    for k in range(3):
        chain(names=[f"h{k}_{i}" for i in range(4)]).save_glb(folder / f"c{k}.glb")
    viewer.audit([str(folder)], out=tmp_path / "out", jobs=1, thumbnails="none")
    viewer.audit([str(folder)], out=tmp_path / "out", jobs=1, thumbnails="none")  # hashes what it looks up
    read = []
    real = asset.file_hash
    monkeypatch.setattr(cache, "file_hash", lambda p: read.append(p) or real(p))
    third = viewer.audit([str(folder)], out=tmp_path / "out", jobs=1, thumbnails="none")
    assert all(a.cached for a in third.assets) and read == []
    (folder / "c1.glb").write_bytes((folder / "c1.glb").read_bytes() + b" " * 4)  # a changed size: read again
    fourth = viewer.audit([str(folder)], out=tmp_path / "out", jobs=1, thumbnails="none")
    assert [a.cached for a in fourth.assets] == [True, False, True] and len(read) == 1
