"""A still scene is drawn once with 4x and then shown again, not redrawn (issue 25, item 6): App's
scene drawing on the headless context, a single-sampled offscreen standing in for the window."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from tests.ui.inprocess_app import windowless_app
from tests.xwindow import BUNDLED

SIZE = (160, 120)


def scene_app(monkeypatch, tmp_path, size=SIZE, path=BUNDLED):
    """App over a windowless session (the model at ``path``) drawing its scene on the headless context
    into a single-sampled offscreen of ``size`` (the window's framebuffer), the camera framed as at
    load; and its draws."""
    from viewer.anim.bounds import animated_bounds
    from viewer.io import load
    from viewer.render.camera import OrbitCamera
    from viewer.render.context import shared_context
    from viewer.render.offscreen import Offscreen
    from viewer.render.renderer import ModelRenderer

    ctx = shared_context()
    model = load(path)
    app = windowless_app(monkeypatch, tmp_path, model)
    screen = Offscreen(ctx, size, 0)
    monkeypatch.setattr(type(ctx), "screen", property(lambda self: screen.fbo))  # a surfaceless one has none
    app.ctx, app.renderer = ctx, ModelRenderer(ctx, model)
    app.window = SimpleNamespace(framebuffer_size=lambda: size, size=lambda: size)
    app.session.bounds = animated_bounds(model, app.session.engine.current_clip())
    app.session.camera = OrbitCamera().frame(*app.session.bounds, aspect=size[0] / size[1])
    app.scene_target, app._scene_key, app._still = None, None, 0
    app.session.view.msaa, app.session.view.still_msaa = 0, 4  # llvmpipe's default
    draws = []
    real = app.renderer.draw
    monkeypatch.setattr(app.renderer, "draw", lambda *a, **k: (draws.append(1), real(*a, **k))[1])
    return app, screen, draws


def test_a_still_scene_is_drawn_once_with_msaa_then_shown_again(monkeypatch, tmp_path):
    app, screen, draws = scene_app(monkeypatch, tmp_path)
    try:
        pose = app.session.engine.evaluate(0.3)
        images = []
        for _ in range(6):
            app._draw_scene(app.scene_views([pose]))
            images.append(screen.read_rgb().copy())
        assert len(draws) == 3, "a still frame was drawn again"  # two plain frames, then one 4x
        assert np.abs(images[2].astype(int) - images[0].astype(int)).max() > 8  # the 4x one is smoother
        for img in images[3:]:
            np.testing.assert_array_equal(img, images[2])  # the anti-aliased image, shown again
        app._draw_scene(app.scene_views([app.session.engine.evaluate(0.6)]))  # the pose moves: drawn, without 4x
        assert len(draws) == 4
        assert np.abs(screen.read_rgb().astype(int) - images[2].astype(int)).max() > 8
    finally:
        app.scene_target.release()
        app.renderer.release()
        screen.release()


def test_msaa_on_every_frame_also_shows_a_still_scene_again(monkeypatch, tmp_path):
    app, screen, draws = scene_app(monkeypatch, tmp_path)
    try:
        app.session.view.msaa = 4
        pose = app.session.engine.evaluate(0.3)
        for _ in range(4):
            app._draw_scene(app.scene_views([pose]))
        assert len(draws) == 1
        app.session.view.wireframe = True  # a view setting is part of the scene
        app._draw_scene(app.scene_views([pose]))
        assert len(draws) == 2
    finally:
        app.scene_target.release()
        app.renderer.release()
        screen.release()
