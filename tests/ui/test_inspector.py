"""Bones in the window: the selected bone is highlighted in the view, the inspector shows its
local and world transform (checked against the Python API's pose), F frames the pose now."""

from __future__ import annotations

import numpy as np

import viewer
from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.anim.quat import to_matrix
from viewer.ui.inspector import euler_xyz, trs_rows


def test_euler_angles_rebuild_the_rotation():
    rng = np.random.default_rng(3)
    for q in rng.normal(size=(20, 4)):
        q /= np.linalg.norm(q)
        x, y, z = np.radians(euler_xyz(q))
        rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
        ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
        rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
        np.testing.assert_allclose(rz @ ry @ rx, to_matrix(q[None])[0][:3, :3], atol=1e-9)
    m = np.diag([2.0, 2.0, 2.0, 1.0])
    m[:3, 3] = (1, 2, 3)
    rows = trs_rows(m)
    assert rows["translation"] == [1, 2, 3] and np.allclose(rows["scale"], 2) and rows["quat xyzw"][3] == 1


@needs_x
def test_the_selected_bone_is_highlighted_and_inspected(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--time", "0.5", "--paused", "--select", "chest")
    try:
        shown = v.layout()["__shown__"]
        x, y = shown["highlight"]
        x0, y0, x1, y1 = v.scene_rect()
        assert x0 < x < x1 and y0 < y < y1
        img = v.screenshot()
        patch = img[int(y) - 9:int(y) + 10, int(x) - 9:int(x) + 10].reshape(-1, 3).astype(int)
        cyan = (patch[:, 0] < 120) & (patch[:, 1] > 200) & (patch[:, 2] > 200)
        assert cyan.sum() > 10, "no highlight ring at the selected joint"
        pose = viewer.load(BUNDLED).pose(clip="walk", time=0.5)
        j = list(pose.joint_names).index("chest")
        got = shown["inspector"]
        np.testing.assert_allclose(got["world"]["translation"], pose.world[j][:3, 3], atol=1e-4)
        np.testing.assert_allclose(got["local"]["translation"], pose.local_translation[j], atol=1e-4)
        q = np.asarray(pose.local_rotation[j]) * np.sign(pose.local_rotation[j][3] or 1)
        np.testing.assert_allclose(got["local"]["quat xyzw"], q, atol=1e-4)
        assert v.quit() == 0
    finally:
        v.kill()


def test_f_frames_the_pose_now(gui, monkeypatch, tmp_path):
    """F over a session in process (once a window test): the camera aims at the pose now."""
    from imgui_bundle import imgui

    from tests.ui.inprocess_app import HeadlessUi, windowless_session
    from viewer.io import load
    from viewer.playback.schedule import play
    from viewer.playback.state import AnimState

    state = AnimState(actions=play("jump"), time=0.75, playing=False)
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), state)
    ui = HeadlessUi(session)
    try:
        ui.frame()
        before = np.array(session.snapshot()["camera"]["target"])
        ui.frame(keys=(imgui.Key.f,))
        after = np.array(session.snapshot()["camera"]["target"])
        pts = viewer.load(BUNDLED).pose(clip="jump", time=0.75).positions
        centre = (pts.min(0) + pts.max(0)) / 2
        np.testing.assert_allclose(after, centre, atol=0.02 * np.ptp(pts, axis=0).max())
        assert np.abs(before - centre).max() > np.abs(after - centre).max()
    finally:
        ui.close()
