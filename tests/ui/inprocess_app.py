"""The viewer in process, without a window: a real `viewer.session.ViewerSession` (what the window shows
and does; its session file off and its recent files under the test's folder), and `viewer.app.App`
around one with the window itself left to the test (a stand-in with the few calls it needs)."""

from __future__ import annotations

from types import SimpleNamespace


def windowless_session(monkeypatch, tmp_path, model, state=None, aspect=lambda _view: 16 / 9,
                       window_size=lambda: (1280, 720)):
    from viewer.session import SessionOptions, ViewerSession

    monkeypatch.setattr("viewer.ui.files.recent_path", lambda: tmp_path / "recent.json")
    return ViewerSession(model, state, SessionOptions(keep=False), aspect=aspect, window_size=window_size)


def windowless_app(monkeypatch, tmp_path, model, state=None):
    """App over a windowless session: the renderer a stand-in (tests that draw put a real one), the
    3D view's aspect from App.viewports once the test gives it a window."""
    from viewer.app import App

    app = App.__new__(App)
    app.args = SimpleNamespace(frames=0, fixed_frames=False, record=None)
    app.renderer = SimpleNamespace(release=lambda: None)
    app.window = SimpleNamespace(framebuffer_size=lambda: (1280, 720), size=lambda: (1280, 720),
                                 set_title=lambda title: None)
    app.playblast, app._scene_key, app._still = None, None, 0  # as App.__init__ leaves them
    app.session = windowless_session(monkeypatch, tmp_path, model, state, aspect=app.view_aspect)
    app.session.closing.append(lambda: app._step_playblast(cancel=True))
    app.session.opened.append(lambda model: None)  # the window would make a renderer for it
    return app


class HeadlessUi:
    """The window's UI frame over a session, Dear ImGui in process (a `gui` fixture must be active): the
    session's tick, the input handling, the menu and the panel, then the requests carried out, as
    App.frame does them, without drawing the scene. What the panel displays is recorded (ui.layout)."""

    def __init__(self, session):
        from viewer.ui import layout
        from viewer.ui.plots import CurveCache

        self.session, self.curves = session, CurveCache()
        self.stats = SimpleNamespace(fps=60.0, frame_ms=1.0, pose_ms=0.1, draw_ms=0.5, ui_ms=0.2)
        layout.enable(True)

    def frame(self, press: tuple[str, ...] = (), dt: float = 1 / 60, keys=()):
        """One frame; ``press``: the panel's buttons clicked in it (by label); ``keys``: ImGui keys pressed
        and released in it (io.add_key_event, as the window's backend queues them). Returns its requests."""
        from imgui_bundle import imgui

        from viewer.ui import panel
        from viewer.ui.controls import editing, handle_input
        from viewer.ui.requests import Requests

        s = self.session
        s.tick(dt)
        for key in keys:
            imgui.get_io().add_key_event(key, True)
        imgui.new_frame()
        requests = Requests()
        host = s.host(stats=self.stats, curves=self.curves)
        handle_input(host, requests)
        real = panel._button
        panel._button = lambda label: label in press or real(label)
        try:
            panel.draw_menu(host, requests)
            panel.draw_panel(host, requests, s.mem)
        finally:
            panel._button = real
        still_editing = editing()
        imgui.render()
        for key in keys:
            imgui.get_io().add_key_event(key, False)
        s.carry_out(requests)
        s.after_frame(still_editing)
        return requests

    def shown(self) -> dict:
        from viewer.ui import layout

        return dict(layout._shown)

    def close(self):
        from viewer.ui import layout

        layout.enable(False)
