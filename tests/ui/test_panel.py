"""Every panel section drawn for real by Dear ImGui (no window: ImGui runs headless when the
"renderer" takes care of textures), with all collapsing headers forced open, on a skinned
character, a node-animated model and an .x file, with and without a selected bone."""

from collections import deque
from types import SimpleNamespace

import pytest
from imgui_bundle import imgui

from tests.conftest import shared_model
from viewer import resources
from viewer.io import load
from viewer.playback.controller import Clock
from viewer.playback.engine import Engine
from viewer.playback.schedule import play
from viewer.playback.state import AnimState, shake_from_preset
from viewer.ui import panel, plots
from viewer.ui.host import Host
from viewer.ui.requests import Requests
from viewer.view_state import ViewState


def fake_app(model, state):
    """The panel's whole view of the application: a Host around an engine (no window, no App)."""
    engine = Engine(model, state)
    host = Host.around(engine, ViewState(), stats=SimpleNamespace(fps=60.0, frame_ms=1.0, pose_ms=0.1, draw_ms=0.5,
                                                                  ui_ms=0.2),
                       shake_history=deque([(0.1 * k, 0.01 * k) for k in range(50)]), curves=plots.CurveCache())
    host.engine = engine  # for the test's own clock only
    return host


def frames(app, n=3):
    """``n`` frames of the menu and the panel; the last frame's requests."""
    requests = None
    clock = Clock(app.engine)
    for _ in range(n):
        imgui.new_frame()
        requests = Requests()
        panel.draw_menu(app, requests)
        panel.draw_panel(app, requests, panel.PanelMemory())
        imgui.render()
        clock.tick(1 / 60)
    return requests


@pytest.mark.parametrize("select", [None, "chest"])
def test_every_section_on_the_bundled_character(gui, select):
    model = load(resources.bundled_character())
    state = AnimState(actions=play("walk"), shake_enabled=True, shake=shake_from_preset("arm-shake"))
    state.spring.enabled = True
    state.noise.enabled = True
    app = fake_app(model, state)
    app.view.selected_joint = None if select is None else model.skeleton.index(select)
    app.view.heat_map = True
    requests = frames(app)
    assert not requests.quit and state.spring.chain is not None  # the panel picked the ponytail


def test_every_section_on_models_without_skins_or_clips(gui, tmp_path):
    import numpy as np

    from tests.io.synthetic import two_joint_skin
    from viewer.io.gltf_writer import GltfWriter

    w = GltfWriter()
    pos = w.accessor(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32), min_max=True)
    w.scene([w.node("tri", mesh=w.mesh([{"attributes": {"POSITION": pos}}]))])
    w.save_glb(tmp_path / "static.glb")
    two_joint_skin().save_glb(tmp_path / "skin.glb")
    for path in (tmp_path / "static.glb", tmp_path / "skin.glb", shared_model("gltf/khronos/BoxAnimated.glb"),
                 shared_model("x/tiny.x")):
        model = load(path)
        app = fake_app(model, AnimState())
        app.view.selected_joint = 0
        frames(app, 2)


def shown_clips(monkeypatch) -> list[str]:
    """The clip the panel's "clip" combo shows, appended frame by frame."""
    shown = []
    combo = panel._combo

    def spy(label, current, items):
        if label == "clip":
            shown.append(items[current])
        return combo(label, current, items)

    monkeypatch.setattr(panel, "_combo", spy)
    return shown


def test_after_a_crossfade_the_panel_shows_the_new_clip(gui, monkeypatch):
    model = load(resources.bundled_character())
    app = fake_app(model, AnimState(actions=play("walk")))
    shown = shown_clips(monkeypatch)
    mem = panel.PanelMemory(target_clip=2, fade_duration=0.25)  # ride
    monkeypatch.setattr(panel, "_button", lambda label: label == "Cross-fade now")
    imgui.new_frame()
    panel.draw_panel(app, Requests(), mem)  # "Cross-fade now" pressed at t = 0
    imgui.render()
    monkeypatch.setattr(panel, "_button", lambda label: False)
    frames(app, 30)  # half a second: the fade is over
    assert shown[0] == "walk" and shown[-1] == "ride"
    assert [x.clip.name for x in app.engine.base_layers(app.state.time)] == ["ride"]


def test_after_play_after_clip_the_panel_shows_each_clip_in_turn(gui, monkeypatch):
    model = load(resources.bundled_character())
    app = fake_app(model, AnimState(actions=play("walk")))
    shown = shown_clips(monkeypatch)
    mem = panel.PanelMemory(target_clip=2, fade_duration=0.2)  # walk (1.1 s), then ride
    monkeypatch.setattr(panel, "_button", lambda label: label == "Play after clip")
    imgui.new_frame()
    panel.draw_panel(app, Requests(), mem)
    imgui.render()
    monkeypatch.setattr(panel, "_button", lambda label: False)
    frames(app, 90)  # 1.5 s: walk, the fade, then ride
    assert shown[1] == "walk" and shown[-1] == "ride"


def test_a_shake_preset_picked_in_the_panel_binds_the_rigs_bone(gui, monkeypatch, tmp_path):
    """head-bob on Xbot: the panel shows (and the state, so the session, holds) mixamorig:Neck, the
    bone the engine shakes, not "(whole skeleton)" over a stored "neck"; opening another rig binds
    that rig's neck."""
    import numpy as np

    from tests.ui.inprocess_app import windowless_session

    xbot = load(shared_model("gltf/threejs/Xbot.glb"))
    app = fake_app(xbot, AnimState(actions=play(xbot.clips[0].name)))
    shown, combo = [], panel._combo

    def pick_head_bob(label, current, items):
        if label == "type" and not shown:
            return True, items.index("head-bob")
        if label == "bone":
            shown.append(items[current])
        return combo(label, current, items)

    monkeypatch.setattr(panel, "_combo", pick_head_bob)
    frames(app, 2)
    neck = xbot.skeleton.index("mixamorig:Neck")
    assert app.state.shake.type == "head-bob" and app.state.shake.bone == "mixamorig:Neck"
    assert shown[-1] == "mixamorig:Neck"
    mods = app.engine.shake_modifiers(app.state.shake)
    assert mods[neck] > 0 and np.count_nonzero(mods) < xbot.skeleton.joint_count
    session = windowless_session(monkeypatch, tmp_path, xbot, app.state)
    session.open(str(resources.bundled_character()))
    assert session.engine.state.shake.type == "head-bob" and session.engine.state.shake.bone == "neck"
