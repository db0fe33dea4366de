"""`viewer crowd`: the shot, frames, the window (under Xvfb), the render bench and bad input."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from tests.conftest import ROOT, run_cli, shared_model

BUNDLED = ROOT / "assets" / "skater.glb"


def test_crowd_shot_shows_the_crowd(tmp_path):
    out = tmp_path / "crowd.png"
    r = run_cli("crowd", BUNDLED, "--instances", "12", "--out", out, "--size", "320x180", "--no-grid",
                "--background", "0,0,0", "--msaa", "0")
    assert r.returncode == 0, r.stderr
    assert "12 instances, 12 visible" in r.stdout
    img = np.asarray(Image.open(out))
    assert img.shape == (180, 320, 3) and np.any(img > 0, axis=-1).mean() > 0.02


def test_crowd_of_cesiumman_shot_and_frames(tmp_path):
    model = shared_model("gltf/khronos/CesiumMan.glb")
    r = run_cli("crowd", model, "--instances", "30", "--frames", "3", "--out", tmp_path / "f.gif", "--size",
                "160x90", "--seed", "4", "--scatter")
    assert r.returncode == 0, r.stderr
    assert Image.open(tmp_path / "f.gif").n_frames == 3


def test_crowd_frames_to_a_png_keep_only_the_last(tmp_path):
    """--frames F --out X.png runs F frames and writes the last: a long run writes one file."""
    common = ("--instances", "6", "--size", "96x54", "--msaa", "0", "--fps", "10")
    r = run_cli("crowd", BUNDLED, *common, "--frames", "8", "--out", tmp_path / "last.png")
    assert r.returncode == 0, r.stderr
    assert "8 frames" in r.stdout and [p.name for p in tmp_path.iterdir()] == ["last.png"]
    r = run_cli("crowd", BUNDLED, *common, "--time", "0.7", "--out", tmp_path / "one.png")
    assert r.returncode == 0, r.stderr
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "last.png")),
                                  np.asarray(Image.open(tmp_path / "one.png")))  # frame 8 is t = 0.7 s


def test_close_camera_culls(tmp_path):
    r = run_cli("crowd", BUNDLED, "--instances", "100", "--distance", "2", "--out", tmp_path / "c.png",
                "--size", "160x90")
    assert r.returncode == 0, r.stderr
    visible = int(r.stdout.split(",")[1].split()[0])
    assert 0 < visible < 100


@pytest.mark.parametrize("args", [("--instances", "0"), ("--clip", "nope"), ("--shake", "nope"),
                                  ("--threads", "99"), ("--spacing", "-1")])
def test_bad_crowd_options_are_one_line(tmp_path, args):
    r = run_cli("crowd", BUNDLED, "--out", tmp_path / "x.png", "--size", "64x36", *args)
    assert r.returncode == 2 and r.stderr.startswith("error: ") and len(r.stderr.strip().splitlines()) == 1, \
        r.stderr


def test_crowd_render_bench_json():
    r = run_cli("bench", BUNDLED, "--render", "--instances", "20", "--frames", "3", "--warmup", "1", "--size",
                "160x90", "--json", "--clip", "walk", "--shake", "shiver")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["instances"] == 20 and out["visible"] == 20 and out["draw_ms_median"] > 0
    assert out["pose_ms_median"] > 0 and out["triangles_per_instance"] > 1000
    bad = run_cli("bench", BUNDLED, "--render", "--instances", "20", "--frames", "1", "--layer", "wave:spine")
    assert bad.returncode == 2 and bad.stderr.startswith("error: ")


@pytest.mark.window
@pytest.mark.skipif(not shutil.which("xvfb-run"), reason="xvfb-run not installed (make test installs Xvfb)")
def test_crowd_window_draws_the_crowd(tmp_path):
    snap = tmp_path / "window.png"
    r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 640x360x24", sys.executable, "-m", "viewer", "crowd",
                        str(BUNDLED), "--instances", "16", "--size", "640x360", "--frames", "12", "--snapshot",
                        str(snap), "--no-grid"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "16 of 16 visible" in r.stdout
    img = np.asarray(Image.open(snap))
    scene = img[:, 400:]  # right of the panel
    assert (np.abs(scene.astype(int) - scene[0, 0]).max(axis=-1) > 30).mean() > 0.01
