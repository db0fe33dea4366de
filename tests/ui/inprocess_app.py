"""viewer.app.App without a window, for in-process tests of what App.open does to the state and the
notices: the renderer, the camera framing and the session file stubbed out."""

from __future__ import annotations

from types import SimpleNamespace


def windowless_app(monkeypatch, tmp_path, model, state=None):
    from viewer.app import App
    from viewer.playback.engine import Engine
    from viewer.ui.undo import History
    from viewer.view_state import ViewState

    monkeypatch.setattr("viewer.ui.files.recent_path", lambda: tmp_path / "recent.json")
    monkeypatch.setattr(App, "_setup_model", lambda self, model: None)
    monkeypatch.setattr(App, "save_session", lambda self: None)
    app = App.__new__(App)
    app.args, app.view, app.history = SimpleNamespace(up="auto", units="auto"), ViewState(), History()
    app.model, app.engine = model, Engine(model, state)
    app.renderer = SimpleNamespace(release=lambda: None)
    app.playblast, app._warned = None, set()  # as App.__init__ leaves them
    return app
