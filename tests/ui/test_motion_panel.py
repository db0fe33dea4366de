"""The panel's Motion section drawn by Dear ImGui: the bone map of a loaded motion, its widgets, and
"load motion..." handing the path to the app."""

from imgui_bundle import imgui

from tests.conftest import ROOT, shared_model
from tests.ui.test_panel import fake_app, frames, gui  # noqa: F401  (the fixture)
from viewer.api import attach_motion
from viewer.io import load
from viewer.playback.state import AnimState
from viewer.ui import motion_panel


def test_motion_section_lists_the_map_and_edits_the_state(gui, monkeypatch):  # noqa: F811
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
