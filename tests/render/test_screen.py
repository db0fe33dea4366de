"""The window's scene is anti-aliased as `shot` is (render.screen: a multisampled target
resolved onto the window), seen in real screenshots of the window."""

from __future__ import annotations

import numpy as np

from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.app import default_msaa


def hard_steps(img: np.ndarray) -> int:
    """Pixels between two very different horizontal neighbours that take either side's colour
    exactly (a staircase edge); an anti-aliased edge blends them instead."""
    a = img.astype(int)
    left, mid, right = a[:, :-2], a[:, 1:-1], a[:, 2:]
    edge = np.abs(left - right).max(axis=2) > 90
    snapped = (np.abs(mid - left).max(axis=2) < 6) | (np.abs(mid - right).max(axis=2) < 6)
    return int((edge & snapped).sum()), int(edge.sum())


def test_software_rasterizers_default_to_no_msaa():
    assert default_msaa("llvmpipe (LLVM 15.0.6, 256 bits)") == 0 and default_msaa("NVIDIA GeForce RTX") == 4


@needs_x
def test_the_window_draws_with_msaa_as_shot_does(display, tmp_path):
    shots = {}
    for samples in ("0", "4"):
        v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--time", "0.3", "--paused", "--msaa", samples)
        try:
            shots[samples] = v.scene(v.screenshot())
            assert v.state()["view"]["msaa"] == int(samples)
            assert v.quit() == 0
        finally:
            v.kill()
    jagged, edges = hard_steps(shots["0"])
    smooth, edges4 = hard_steps(shots["4"])
    assert edges > 200 and edges4 > 200
    assert smooth / edges4 < 0.7 * jagged / edges, (jagged, edges, smooth, edges4)  # ~0.5 measured
    # the same picture otherwise: the mean colour barely moves
    assert np.abs(shots["0"].astype(float).mean((0, 1)) - shots["4"].astype(float).mean((0, 1))).max() < 2.0
