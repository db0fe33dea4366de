"""Short runs of tools/soak.py's window and crowd soaks (the long ones give the README's figures):
the real window opening files in turn through its drop / open path, and `viewer crowd`'s window
running frame after frame, each under Xvfb and held to 1.25x of its warmed-up resident memory."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np

from tests.conftest import ROOT
from tests.render.models import chain_model, morph_chain_model
from tests.xwindow import needs_x

SOAK = ROOT / "tools" / "soak.py"


def run_soak(display: str, *args) -> tuple[float, str]:
    env = {"PATH": "/usr/bin:/bin", "DISPLAY": display, "HOME": "/tmp"}
    r = subprocess.run([sys.executable, str(SOAK), *map(str, args)], capture_output=True, text=True, timeout=300,
                       env=env, cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    return float(re.search(r"([\d.]+)x the warm-up level", r.stdout).group(1)), r.stdout


@needs_x
def test_the_window_opening_files_in_turn_stays_flat(display, tmp_path):
    chain_model(12, twist=1.0, path=tmp_path / "chain.glb")
    morph_chain_model(tmp_path / "morph.glb")
    (tmp_path / "bad.gltf").write_text("{")  # refused: the last model stays up
    rng = np.random.default_rng(0)
    (tmp_path / "noise.glb").write_bytes(rng.integers(0, 255, 300, dtype=np.uint8).tobytes())
    models = [ROOT / "assets" / "skater.glb", tmp_path / "chain.glb", tmp_path / "bad.gltf", tmp_path / "morph.glb",
              tmp_path / "noise.glb"]
    ratio, out = run_soak(display, "--window", 30, "--warmup", 10, "--size", "320x180", *models)
    assert "(12 refused)" in out  # two bad files of five, every round: 6 rounds
    assert ratio <= 1.25


@needs_x
def test_the_crowd_window_running_frames_stays_flat(display):
    ratio, out = run_soak(display, "--crowd-frames", 400, "--warmup", 150, "--instances", 12, "--size", "160x90",
                          ROOT / "assets" / "skater.glb")
    assert "400 frames of 12 x skater.glb in the window" in out
    assert ratio <= 1.25
