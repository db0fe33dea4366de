"""Motion paths and contact bars (issue 25's feature): the selected bone's path over the clip and the
skeleton's ghosts drawn in the view, each foot's detected contacts as bars on the timeline."""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from tests.conftest import ROOT, shared_model
from tests.ui.test_panel import fake_app
from tests.xwindow import BUNDLED, Viewer, needs_x
from viewer.anim.ik import foot_contacts
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.playback.schedule import play
from viewer.playback.state import AnimState
from viewer.render.camera import OrbitCamera
from viewer.ui import layout, motion_paths
from viewer.ui.timebase import clip_rate, frame_count
from viewer.ui.timeline import TimelineView, draw_timeline


def _frame(draw):
    layout.enable(True)
    try:
        imgui.new_frame()
        draw()
        imgui.render()
    finally:
        layout.enable(False)


def test_the_contacts_are_the_ankles_low_and_slow_frames():
    model = load(shared_model("bvh/01_01.bvh"))
    clip = model.clips[0]
    rows = motion_paths.contacts(model, clip)
    assert [side for side, _, _ in rows] == ["left", "right"]
    side, times, mask = rows[0]
    ankle = evaluate(model.skeleton, [], clip, times).world[:, model.skeleton.index("LeftFoot"), :3, 3]
    assert 0.3 < mask.mean() < 0.9  # a walk: planted most of the time, not always
    np.testing.assert_array_equal(mask, foot_contacts(ankle, times, motion_paths.analyse(model.skeleton).leg_length))
    assert motion_paths.contacts(load(shared_model("gltf/khronos/BoxAnimated.glb")),
                                 load(shared_model("gltf/khronos/BoxAnimated.glb")).clips[0]) == []


def test_the_timeline_draws_a_contact_row_per_foot(gui):
    model = load(shared_model("fbx/mixamo.fbx"))
    host = fake_app(model, AnimState(actions=play(model.clips[0].name)))
    _frame(lambda: draw_timeline(host, TimelineView(), (0.0, 0.0, 1280.0, 720.0), 1.0))
    runs = [layout._shown.get(f"timeline contacts {s}", 0) for s in ("left", "right")]
    assert all(r >= 3 for r in runs), runs  # steps: several contacts per foot
    host.view.contacts = False
    layout._shown.clear()
    _frame(lambda: draw_timeline(host, TimelineView(), (0.0, 0.0, 1280.0, 720.0), 1.0))
    assert "timeline contacts left" not in layout._shown


def test_the_path_and_the_ghosts_draw_in_the_view(gui):
    model = load(ROOT / "assets" / "skater.glb")
    clip = model.clip("walk")
    view = fake_app(model, AnimState()).view
    cam = OrbitCamera().frame(np.array([-1.0, 0, -1]), np.array([1.0, 2, 1]), aspect=1.5)
    layout._shown.clear()
    _frame(lambda: motion_paths.draw_in_view(model, clip, 0.3, view, cam.view_projection(1.5), (0, 0, 900, 600)))
    assert "motion path" not in layout._shown and "ghosts" not in layout._shown  # both off by default
    view.motion_path, view.selected_joint, view.ghost_step = True, model.skeleton.index("foot_l"), 5
    _frame(lambda: motion_paths.draw_in_view(model, clip, 0.3, view, cam.view_projection(1.5), (0, 0, 900, 600)))
    times, _ = motion_paths.clip_worlds(model, clip)
    frames = len(range(0, frame_count(clip), 5))  # every 5 real frames of the clip, not 5 samples
    assert layout._shown["motion path"] == len(times) and layout._shown["ghosts"] == min(frames, 30)


def test_ghosts_step_in_real_frames_and_are_capped(gui):
    model = load(shared_model("bvh/01_01.bvh"))  # 2752 frames at 120 fps
    clip = model.clips[0]
    times = motion_paths.ghost_times(clip, 5)
    frames = (times - clip.start) * clip_rate(clip)
    assert len(times) == 30 and np.allclose(frames, np.round(frames)) and (np.round(frames) % 5 == 0).all()
    assert frames[0] == 0
    assert frames[-1] >= frame_count(clip) - 6  # spread over the whole clip
    assert len(motion_paths.ghost_times(clip, 1)) == 30
    short = motion_paths.ghost_times(clip, 1000)
    np.testing.assert_allclose(short, clip.start + np.array([0, 1000, 2000]) / 120.0)


def test_ghosts_skip_links_to_non_skin_nodes_and_draw_chains(gui):
    model = load(shared_model("gltf/threejs/Xbot.glb"))
    chains = motion_paths.ghost_chains(model)
    joints = set(np.concatenate(chains).tolist())
    assert model.skeleton.index("Armature") not in joints  # no fan of lines to the origin
    assert model.skeleton.index("mixamorig:Hips") in joints
    assert len(chains) < 30  # polylines, not one line per bone
    view = fake_app(model, AnimState()).view
    view.ghost_step = 1
    cam = OrbitCamera().frame(np.array([-1.0, 0, -1]), np.array([1.0, 2, 1]), aspect=1.5)
    layout._shown.clear()
    _frame(lambda: motion_paths.draw_in_view(model, model.clips[0], 0.0, view, cam.view_projection(1.5),
                                             (0, 0, 900, 600)))
    assert layout._shown["ghosts"] <= 30
    assert layout._shown["ghost draw calls"] <= 30 * len(chains)


@needs_x
def test_the_path_shows_in_the_window(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused", "--clip", "walk", "--select", "foot_l")
    try:
        before = v.scene(v.screenshot()).astype(int)
        v.click("motion path")
        after = v.scene(v.screenshot()).astype(int)
        assert v.layout()["__shown__"]["motion path"] == 34
        assert (np.abs(after - before).max(axis=2) > 40).sum() > 50  # a line drawn over the scene
        assert v.quit() == 0
    finally:
        v.kill()
