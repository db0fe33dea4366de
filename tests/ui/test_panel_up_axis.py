"""The panel on FBX and BVH models, and its "up axis" combo asking the app to reload turned."""

from imgui_bundle import imgui

from tests.conftest import shared_model
from tests.ui.test_panel import fake_app, frames
from viewer.io import load
from viewer.playback.schedule import play
from viewer.playback.state import AnimState
from viewer.ui import panel


def test_every_section_on_a_bvh_and_an_fbx(gui):
    for rel in ("bvh/01_01.bvh", "fbx/mixamo.fbx"):
        model = load(shared_model(rel))
        app = fake_app(model, AnimState(actions=play(model.clips[0].name)))
        frames(app)


def test_choosing_an_up_axis_asks_for_a_reload(gui, monkeypatch):
    model = load(shared_model("bvh/01_01.bvh"))
    app = fake_app(model, AnimState())
    app.up_axis = "auto"  # Host.up_axis: what the open model was loaded with
    real_combo = imgui.combo
    monkeypatch.setattr(imgui, "combo", lambda label, cur, items: (True, 2) if label == "up axis"
                        else real_combo(label, cur, items))
    actions = frames(app, 1)
    assert actions.up_axis == panel.UP_AXES[2] == "z"
