"""The window on the new formats: open a BVH (drawn as its bone figure) and an FBX through the
panel's "open path", and a broken FBX that leaves the current model on screen."""

from __future__ import annotations

import numpy as np

from tests.conftest import shared_model
from tests.test_app import BUNDLED, Viewer, display, pytestmark, scene  # noqa: F401  (fixture, skip mark)


def open_path(v: Viewer, path):
    """Type into "open path", replacing what an earlier open left there."""
    v.click("open path")
    v.xdo("key", "End")
    v.xdo("key", "shift+Home")
    v.xdo("key", "BackSpace")
    v.xdo("type", str(path))
    v.xdo("key", "Return")
    v.xdo("mousemove", "900", "400")


def test_open_bvh_then_a_broken_fbx_then_an_fbx(display, tmp_path):  # noqa: F811
    bvh, fbx = shared_model("bvh/01_01.bvh"), shared_model("fbx/mixamo.fbx")
    broken = tmp_path / "broken.fbx"
    broken.write_bytes(fbx.read_bytes()[:100_000])
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        skater = v.screenshot()
        open_path(v, bvh)
        v.wait(lambda: f"opened {bvh}" in v.output(), 30, "the BVH")
        figure = v.screenshot()
        assert (np.abs(scene(skater).astype(int) - scene(figure).astype(int)).max(axis=2) > 16).mean() > 0.005
        open_path(v, broken)
        v.wait(lambda: "error: broken.fbx: " in v.output(), 30, "the error message")
        np.testing.assert_array_equal(scene(figure), scene(v.screenshot()))  # still the bone figure
        open_path(v, fbx)
        v.wait(lambda: f"opened {fbx}" in v.output(), 30, "the FBX")
        dancer = v.screenshot()
        assert (np.abs(scene(dancer).astype(int) - scene(figure).astype(int)).max(axis=2) > 16).mean() > 0.005
        assert v.quit() == 0
    finally:
        v.kill()
    assert "Traceback" not in v.output()
