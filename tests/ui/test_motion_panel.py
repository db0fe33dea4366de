"""The panel's Motion section drawn by Dear ImGui: the bone map of a loaded motion, its widgets, and
"load motion..." handing the path to the app."""

from imgui_bundle import imgui

from tests.conftest import ROOT, shared_model
from tests.ui.test_panel import fake_app, frames
from viewer.api import attach_motion
from viewer.io import load
from viewer.playback.state import AnimState
from viewer.ui import motion_panel


def test_motion_section_lists_the_map_and_edits_the_state(gui, monkeypatch):
    model = load(ROOT / "assets" / "skater.glb")
    name = attach_motion(model, str(shared_model("bvh/01_01.bvh")))
    app = fake_app(model, AnimState())
    app.state.motion.look_at = (0.0, 1.6, 2.0)
    monkeypatch.setattr(imgui, "tree_node", lambda *a, **k: True)
    monkeypatch.setattr(imgui, "tree_pop", lambda *a, **k: None)
    shown = []
    real_text = imgui.text
    monkeypatch.setattr(imgui, "text", lambda s, *a: (shown.append(s), real_text(s, *a))[1])
    frames(app, 2)
    assert any(s.startswith("lowerarm_l <- LeftForeArm") for s in shown)
    assert name in model.source["bone_maps"]

    real_input = imgui.input_text

    def typed(label, value, *a, **k):
        if label == "load motion...":
            return True, "walk.bvh"
        return real_input(label, value, *a, **k)

    monkeypatch.setattr(imgui, "input_text", typed)
    assert frames(app, 1).load_motion == "walk.bvh"
    assert motion_panel._MEMORY["path"] == "walk.bvh"


def test_screen_to_world_inverts_the_projection():
    import numpy as np

    from viewer.render.camera import OrbitCamera
    from viewer.ui.motion_panel import screen_to_world
    from viewer.ui.overlay import project

    cam = OrbitCamera(yaw=30.0, pitch=10.0).frame(np.array([-1.0, 0, -1]), np.array([1.0, 2, 1]), aspect=1.5)
    view_proj, viewport = cam.view_projection(1.5), (10.0, 20.0, 600.0, 400.0)
    p = np.array([0.3, 1.2, -0.4])
    x, y = project(view_proj, p[None], viewport)[0]
    assert np.allclose(screen_to_world(view_proj, viewport, x, y, p), p, atol=1e-6)
    q = screen_to_world(view_proj, viewport, x + 25.0, y, p)  # dragged sideways: same depth, moved
    assert np.linalg.norm(q - p) > 1e-3 and abs(project(view_proj, q[None], viewport)[0][0] - x - 25.0) < 1e-6


def test_look_target_handle_draws_in_a_frame(gui):
    import numpy as np

    from viewer.render.camera import OrbitCamera
    from viewer.ui.motion_panel import look_target_handle

    state = AnimState()
    state.motion.look_at = (0.0, 1.0, 0.0)
    cam = OrbitCamera().frame(np.array([-1.0, 0, -1]), np.array([1.0, 2, 1]), aspect=1.0)
    imgui.new_frame()
    look_target_handle(state, cam.view_projection(1.0), (0.0, 0.0, 640.0, 640.0))
    imgui.render()
    assert state.motion.look_at == (0.0, 1.0, 0.0)  # no drag, no change
