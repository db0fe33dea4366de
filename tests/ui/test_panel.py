"""Every panel section drawn for real by Dear ImGui (no window: ImGui runs headless when the
"renderer" takes care of textures), with all collapsing headers forced open, on a skinned
character, a node-animated model and an .x file, with and without a selected bone."""

from collections import deque
from types import SimpleNamespace

import pytest
from imgui_bundle import imgui, implot

from tests.conftest import shared_model
from viewer import resources
from viewer.io import load
from viewer.playback.engine import Engine
from viewer.playback.state import AnimState, shake_from_preset
from viewer.ui import panel, plots
from viewer.view_state import ViewState


@pytest.fixture()
def gui(monkeypatch):
    imgui.create_context()
    implot.create_context()
    io = imgui.get_io()
    io.set_ini_filename("")
    io.display_size = (1280, 720)
    io.delta_time = 1 / 60
    io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
    monkeypatch.setattr(imgui, "collapsing_header", lambda *a, **k: True)
    yield
    implot.destroy_context()
    imgui.destroy_context()


def fake_app(model, state):
    engine = Engine(model, state)
    app = SimpleNamespace(model=model, engine=engine, view=ViewState(), ui_scale=1.0,
                          stats=SimpleNamespace(fps=60.0, frame_ms=1.0, pose_ms=0.1, draw_ms=0.5, ui_ms=0.2),
                          shake_history=deque([(0.1 * k, 0.01 * k) for k in range(50)]), curves=plots.CurveCache())
    app.step_key = lambda d: None
    app.restart_springs = lambda: None
    return app


def frames(app, n=3):
    actions = None
    for _ in range(n):
        imgui.new_frame()
        actions = panel.Actions()
        panel.draw_menu(app, actions, panel.PanelMemory())
        panel.draw_panel(app, actions, panel.PanelMemory())
        imgui.render()
        app.engine.advance(1 / 60)
    return actions


@pytest.mark.parametrize("select", [None, "chest"])
def test_every_section_on_the_bundled_character(gui, select):
    model = load(resources.bundled_character())
    state = AnimState(clip="walk", shake_enabled=True, shake=shake_from_preset("arm-shake"))
    state.spring.enabled = True
    state.noise.enabled = True
    app = fake_app(model, state)
    app.view.selected_joint = None if select is None else model.skeleton.index(select)
    app.view.error = "error: x.glb: a message shown in the panel"
    actions = frames(app)
    assert not actions.quit and state.spring.chain is not None  # the panel picked the ponytail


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
