"""`python -m viewer` as a process: its exit status and its streams, for good input, bad input and bad
options, are what the in-process runner the other CLI tests use (tests/conftest.py `run_cli`) reports,
and nothing but the one error line reaches stderr on the way out of the interpreter."""

from __future__ import annotations

import json

import pytest

from tests.conftest import ROOT, run_cli, run_cli_process
from tests.io.synthetic import two_joint_skin

BUNDLED = ROOT / "assets" / "skater.glb"


def _lines_mesh(tmp_path):
    """A glTF that loads with two warnings (a LINES primitive skipped, so its skin draws nothing)."""
    path = tmp_path / "w.gltf"
    two_joint_skin().save_gltf(path, embed=True)
    doc = json.loads(path.read_text())
    doc["meshes"][0]["primitives"][0]["mode"] = 1
    path.write_text(json.dumps(doc))
    return path


def _truncated_glb(tmp_path):
    path = tmp_path / "t.glb"
    two_joint_skin().save_glb(path)
    path.write_bytes(path.read_bytes()[:100])
    return path


def _broken_fbx(tmp_path):  # read in the FBX worker process: its failure crosses a pipe
    path = tmp_path / "b.fbx"
    path.write_bytes(b"Kaydara FBX Binary  \x00\x1a\x00" + b"\xff" * 64)
    return path


CASES = {
    "info": (0, lambda tmp: ("info", BUNDLED)),
    "pose with warnings": (0, lambda tmp: ("pose", _lines_mesh(tmp), "--out", tmp / "p.npz")),
    "missing file": (2, lambda tmp: ("info", tmp / "nope.glb")),
    "truncated glb": (2, lambda tmp: ("pose", _truncated_glb(tmp), "--out", tmp / "p.npz")),
    "broken fbx": (2, lambda tmp: ("info", _broken_fbx(tmp))),
    "unknown clip": (2, lambda tmp: ("shot", BUNDLED, "--clip", "dance", "--out", tmp / "s.png")),
    "unknown option": (2, lambda tmp: ("info", "--bogus", BUNDLED)),
    "help": (0, lambda tmp: ("pose", "--help")),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_process_and_the_in_process_runner_agree(case, tmp_path):
    status, make = CASES[case]
    args = make(tmp_path)
    process, here = run_cli_process(*args), run_cli(*args)
    assert process.returncode == status, process.stderr
    assert (here.returncode, here.stdout, here.stderr) == (process.returncode, process.stdout, process.stderr)
    assert "Traceback" not in process.stderr
    if status == 0:
        assert all(line.startswith("warning: ") for line in process.stderr.splitlines()), process.stderr
    elif case != "unknown option":
        assert len(process.stderr.splitlines()) == 1 and process.stderr.startswith("error: "), process.stderr
    else:  # argparse's line: the command, the option and the problem, without the usage lines before it
        assert process.stderr.splitlines() == [
            "viewer info: error: unrecognized arguments: --bogus (viewer info --help lists the options)"]


def test_the_in_process_runner_leaves_the_environment_and_folder_as_they_were(tmp_path, monkeypatch):
    import os

    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    here = os.getcwd()
    r = run_cli("crowd", BUNDLED, "--instances", "2", "--size", "32x18", "--msaa", "0", "--out", "c.png",
                cwd=tmp_path)  # `crowd` sets OMP_WAIT_POLICY for its threads
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "c.png").exists()  # written relative to cwd
    assert os.getcwd() == here and os.environ["DISPLAY"] == ":99" and "OMP_WAIT_POLICY" not in os.environ


def test_a_command_past_its_timeout_raises_as_the_process_runner_does(monkeypatch):
    import subprocess
    import time

    import viewer.cli.info

    monkeypatch.setattr(viewer.cli.info, "run", lambda args: time.sleep(5))
    t0 = time.perf_counter()
    with pytest.raises(subprocess.TimeoutExpired):
        run_cli("info", BUNDLED, timeout=0.3)
    assert time.perf_counter() - t0 < 3


@pytest.mark.parametrize("args, says", [
    (("pose", BUNDLED, "--sync", "foo", "--out", "p.npz"), "argument --sync: invalid choice: 'foo'"),
    (("pose", BUNDLED, "--interp", "smooth", "--out", "p.npz"), "argument --interp: invalid choice: 'smooth'"),
    (("shot", BUNDLED, "--time", "soon", "--out", "s.png"), "argument --time: invalid float value: 'soon'"),
])
def test_a_bad_option_is_one_line(args, says, tmp_path):
    r = run_cli(*args, cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1 and says in r.stderr, r.stderr


def test_viewer_open_is_the_window_command(tmp_path):
    """`viewer open MODEL` reads as `viewer MODEL` (the window), so a missing model is its one line."""
    r = run_cli("open", tmp_path / "nowhere.glb", "--frames", "1")
    same = run_cli(tmp_path / "nowhere.glb", "--frames", "1")
    assert r.returncode == same.returncode == 2 and r.stderr == same.stderr and "nowhere.glb" in r.stderr
