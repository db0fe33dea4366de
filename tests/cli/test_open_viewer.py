"""`viewer MODEL` with no display renders headless with shot's own defaults."""

import numpy as np
from PIL import Image

from tests.conftest import ROOT, run_cli


def test_no_display_renders_a_shot_with_shots_defaults(tmp_path):
    out = tmp_path / "fallback.png"
    r = run_cli(ROOT / "assets" / "skater.glb", "--clip", "walk", "--time", "0.3", "--out", out)
    assert r.returncode == 0, r.stderr
    shot = tmp_path / "shot.png"
    r = run_cli("shot", ROOT / "assets" / "skater.glb", "--clip", "walk", "--time", "0.3", "--out", shot)
    assert r.returncode == 0, r.stderr
    np.testing.assert_array_equal(np.asarray(Image.open(out)), np.asarray(Image.open(shot)))
