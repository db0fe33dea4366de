"""The morph targets section in a real window (Xvfb + xdotool, as tests/test_app.py): setting
RobotExpressive's Surprised slider changes the face on screen; releasing it restores the frame."""

import numpy as np

from tests.conftest import shared_model
from tests.xwindow import Viewer, needs_x

pytestmark = needs_x  # the `display` fixture comes from tests/xwindow.py (a private Xvfb)


def test_a_morph_slider_changes_the_face(display, tmp_path):
    path = shared_model("gltf/threejs/RobotExpressive.glb")
    v = Viewer(display, tmp_path, str(path), "--clip", "Wave", "--time", "1.5", "--paused")
    try:
        v.click("morph targets")
        v.wait(lambda: "morph Head/Surprised" in v.layout(), 20, "the Head's sliders")
        plain = v.screenshot()
        v.type_into_slider("morph Head/Surprised", "1")
        surprised = v.screenshot()
        v.click("morph hold Head/Surprised")  # released: the clip's weight again
        released = v.screenshot()
        changed = np.abs(v.scene(surprised).astype(int) - v.scene(plain).astype(int)).max(axis=2) > 16
        assert changed.mean() > 0.001, "the Surprised target did not move the face"
        np.testing.assert_array_equal(v.scene(released), v.scene(plain))
        assert v.quit() == 0
    finally:
        v.kill()
