"""The window on the new formats: a BVH (drawn as its bone figure) opened from the command line,
a broken FBX typed into "open path" that leaves it on screen, and an FBX opened over the skater (one
window for the module)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.xwindow import BUNDLED, Viewer, needs_x

pytestmark = needs_x  # the `display` fixture comes from tests/xwindow.py (a private Xvfb)


def changed(v: Viewer, a: np.ndarray, b: np.ndarray) -> float:
    return float((np.abs(v.scene(a).astype(int) - v.scene(b).astype(int)).max(axis=2) > 16).mean())


@pytest.fixture(scope="module")
def bvh_window(display, tmp_path_factory):
    """One window for the module, in order: the BVH from the command line, then the files opened over it."""
    v = Viewer(display, tmp_path_factory.mktemp("fbx_bvh"), str(shared_model("bvh/01_01.bvh")), "--paused",
               "--time", "3")
    try:
        yield v
        assert v.quit() == 0
    finally:
        v.kill()
    assert "Traceback" not in v.output()


def test_a_bvh_then_a_broken_fbx(bvh_window, tmp_path):
    v = bvh_window
    broken = tmp_path / "broken.fbx"
    broken.write_bytes(shared_model("fbx/mixamo.fbx").read_bytes()[:100_000])
    figure = v.screenshot()
    background = np.array([0.15, 0.16, 0.19]) * 255
    assert (np.abs(v.scene(figure) - background).max(axis=2) > 40).mean() > 0.002  # the bones are drawn
    v.open_path(broken)
    v.wait(lambda: "error: broken.fbx: cannot read FBX" in v.output(), 60, "the error message")
    v.wait(lambda: v.layout()["__shown__"]["notices"], 10, "the notice")
    v.click("notice 0 close")  # the notice sits over the scene until dismissed
    np.testing.assert_array_equal(v.scene(figure), v.scene(v.screenshot()))  # still the bone figure


def test_an_fbx_opened_over_the_skater(bvh_window):
    v = bvh_window
    fbx = shared_model("fbx/mixamo.fbx")
    v.open_path(BUNDLED)  # the skater first (once named on the command line: a window start of its own)
    v.wait(lambda: f"opened {BUNDLED}" in v.output(), 60, "the skater")
    skater = v.screenshot()
    v.open_path(fbx)
    v.wait(lambda: f"opened {fbx}" in v.output(), 60, "the FBX")
    assert changed(v, skater, v.screenshot()) > 0.005
