"""`viewer bench` and `viewer crowd` with a blend space per character (the kernel's K clip slots)."""

from __future__ import annotations

import json

import pytest

from tests.conftest import run_cli, shared_model


def test_bench_times_a_blend_space_per_character():
    r = run_cli("bench", shared_model("gltf/threejs/Xbot.glb"), "--blend-space", "idle@0,walk@1.5,run@4",
                "--sync", "markers", "--instances", "40", "--frames", "3", "--warmup", "1", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["slots"] == 3 and out["instances"] == 40 and out["ns_per_joint"] > 0
    assert out["clip_a"] == "blend space idle@0,walk@1.5,run@4" and out["weight"] == "sync markers"


@pytest.mark.parametrize("command, extra, message", [
    ("bench", ["--param", "0=0,2=1"], "--param '0=0,2=1': a crowd takes X"),
    ("crowd", ["--param", "1:2"], "--param '1:2': a crowd takes X"),
    ("crowd", ["--blend-space", "walk@0,jog@1"], "jog"),
])
def test_bad_blend_options_are_one_line(tmp_path, command, extra, message):
    args = [command, shared_model("gltf/threejs/Xbot.glb"), "--instances", "4", "--frames", "1"]
    if "--blend-space" not in extra:
        args += ["--blend-space", "walk@0,run@1"]
    if command == "crowd":
        args += ["--out", tmp_path / "c.png"]
    r = run_cli(*args, *extra)
    assert r.returncode == 2 and message in r.stderr and r.stderr.count("\n") == 1, r.stderr


@pytest.mark.parametrize("flag, value", [("--sync", "markers"), ("--param", "0.5")])
def test_a_blend_option_without_a_blend_space_is_refused(tmp_path, flag, value):
    r = run_cli("crowd", shared_model("gltf/threejs/Xbot.glb"), "--instances", "4", "--frames", "1",
                "--out", tmp_path / "c.png", flag, value)
    assert r.returncode == 2 and f"{flag} needs --blend-space" in r.stderr and r.stderr.count("\n") == 1, r.stderr
