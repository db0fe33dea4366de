"""The morph targets section: drawn for real by Dear ImGui on morph models; a moved slider holds the
weight (AnimState.morph_overrides) and the engine's pose carries it; the box releases it; the face
drawn by App's scene changes with it."""

import numpy as np
from imgui_bundle import imgui

from tests.conftest import shared_model
from tests.ui.test_panel import fake_app, frames
from viewer.io import load
from viewer.playback.state import AnimState
from viewer.ui import morph_panel


def test_section_draws_on_horse_and_robot(gui):
    for rel in ("threejs/Horse.glb", "threejs/RobotExpressive.glb"):
        app = fake_app(load(shared_model(f"gltf/{rel}")), AnimState())
        frames(app, 3)
        assert not app.state.morph_overrides  # drawing alone changes nothing


def test_a_moved_slider_holds_the_weight_and_the_box_releases_it(gui, monkeypatch):
    model = load(shared_model("gltf/threejs/RobotExpressive.glb"))
    app = fake_app(model, AnimState())
    real_slider = imgui.slider_float

    def slider(label, value, lo, hi, fmt="%.3f"):
        if label.startswith("Surprised##"):
            return True, 0.8
        return real_slider(label, value, lo, hi, fmt)

    monkeypatch.setattr(imgui, "slider_float", slider)
    frames(app, 2)
    slot = model.morph_slot("Head", "Surprised")
    assert app.state.morph_overrides == {slot: 0.8}
    pose = app.engine.evaluate(0.3)
    assert pose.morph_weights[0, slot] == 0.8
    monkeypatch.setattr(imgui, "slider_float", real_slider)
    real_checkbox = imgui.checkbox
    monkeypatch.setattr(imgui, "checkbox", lambda label, v: (True, False) if label == "##hold1" and v
                        else real_checkbox(label, v))
    frames(app, 1)
    assert not app.state.morph_overrides
    assert app.engine.evaluate(0.3).morph_weights[0, slot] == model.skeleton.morph.rest[slot]


def test_curves_are_the_clips_weights():
    model = load(shared_model("gltf/threejs/Horse.glb"))
    clip = model.clips[0]
    t, w = morph_panel.MorphCurves().get(model.skeleton, clip, model.meshes[0].node, "auto")
    assert w.shape == (morph_panel.SAMPLES, 15)
    # LINEAR keys: each curve is the keys' piecewise-linear interpolation (np.interp, independently)
    track = clip.morph_tracks[0]
    assert track.interpolation == "LINEAR"
    for i in range(15):
        np.testing.assert_allclose(w[:, i], np.interp(t, track.times, track.values[:, i]), atol=1e-9)
    assert np.all(w.max(0) > 0.5)  # every target of the gallop is used


def test_an_fbx_blend_shape_is_a_slider(gui, monkeypatch, tmp_path):
    """FBX blend shapes are morph targets (io/fbx_morph.py): the section shows and holds them too."""
    from tests.io.fbx_ascii import fbx74_blend_shape

    path = tmp_path / "lift.fbx"
    path.write_text(fbx74_blend_shape((0.0, 1.0, 2.0), (0.0, 100.0, 25.0)))
    model = load(path)
    app = fake_app(model, AnimState())
    real_slider = imgui.slider_float
    monkeypatch.setattr(imgui, "slider_float", lambda label, value, lo, hi, fmt="%.3f": (True, 0.3)
                        if label.startswith("Lift##") else real_slider(label, value, lo, hi, fmt))
    frames(app, 2)
    slot = model.morph_slot("Tri", "Lift")
    assert app.state.morph_overrides == {slot: 0.3}
    assert app.engine.evaluate(1.0).morph_weights[0, slot] == 0.3  # over the clip's 1.0 at t = 1


def test_a_morph_slider_changes_the_face(bare_gui, monkeypatch, tmp_path):
    """The panel in process over App drawing its scene on the headless context (once tests/test_app_morph.py,
    a window start of its own): RobotExpressive's Surprised slider changes the face drawn, its release
    restores the frame. The Morph targets header clicked open, 1 typed into the slider (Ctrl+click,
    Ctrl+A, 1, Enter), its box clicked to release it."""
    from imgui_bundle import imgui

    from tests.ui.inprocess_app import HeadlessUi
    from tests.ui.test_still_frame import scene_app
    from viewer.playback.schedule import play
    from viewer.ui import layout

    path = shared_model("gltf/threejs/RobotExpressive.glb")
    app, screen, _ = scene_app(monkeypatch, tmp_path, (900, 580), path)
    app.session.engine.state.actions, app.session.engine.state.time = play("Wave"), 1.5
    app.session.engine.state.playing = False
    ui = HeadlessUi(app.session, app)
    key = imgui.Key
    io = imgui.get_io()

    def centre(name):
        x0, y0, x1, y1 = ui.reveal(name)
        return (x0 + x1) / 2, (y0 + y1) / 2

    def shot():
        for _ in range(4):  # past the still frames' 4x: the same image each time
            app._draw_scene(app.scene_views([app.session.engine.evaluate(app.session.engine.state.time)]))
        return screen.read_rgb().astype(int)

    try:
        ui.frame()
        ui.frame()
        ui.click(*centre("morph targets"))
        ui.frame()
        assert "morph Head/Surprised" in layout._rects, "the Head's sliders"
        plain = shot()
        x, y = centre("morph Head/Surprised")
        ui.frame(mouse=(x, y))
        for m in (key.left_ctrl, key.mod_ctrl):
            io.add_key_event(m, True)
        ui.frame(button=True)
        ui.frame(button=False)
        ui.frame(keys=(key.a,))
        for m in (key.left_ctrl, key.mod_ctrl):
            io.add_key_event(m, False)
        ui.frame(text="1")
        ui.frame(keys=(key.enter,))
        ui.frame(mouse=(700, 300))
        surprised = shot()
        ui.click(*centre("morph hold Head/Surprised"))  # released: the clip's weight again
        released = shot()
        changed = np.abs(surprised - plain).max(axis=2) > 16
        assert changed.mean() > 0.001, "the Surprised target did not move the face"
        np.testing.assert_array_equal(released, plain)
    finally:
        ui.close()
        app.scene_target and app.scene_target.release()
        app.renderer.release()
        screen.release()
