"""The viewer in process, without a window: a real `viewer.session.ViewerSession` (what the window shows
and does; its session file off and its recent files under the test's folder), and `viewer.app.App`
around one with the window itself left to the test (a stand-in with the few calls it needs)."""

from __future__ import annotations

import contextlib
from types import SimpleNamespace

import numpy as np


def windowless_session(monkeypatch, tmp_path, model, state=None, aspect=lambda _view: 16 / 9,
                       window_size=lambda: (1280, 720)):
    from viewer.session import SessionOptions, ViewerSession

    monkeypatch.setattr("viewer.ui.files.recent_path", lambda: tmp_path / "recent.json")
    return ViewerSession(model, state, SessionOptions(keep=False), aspect=aspect, window_size=window_size)


def windowless_app(monkeypatch, tmp_path, model, state=None):
    """App over a windowless session: the renderer a stand-in (tests that draw put a real one), the
    3D view's aspect from App.viewports once the test gives it a window."""
    from viewer.app import App
    from viewer.ui.file_browser import FileBrowser
    from viewer.ui.timeline import TimelineView

    app = App.__new__(App)
    app.args = SimpleNamespace(frames=0, fixed_frames=False, record=None)
    app.renderer = SimpleNamespace(release=lambda: None, bone_pairs=np.zeros((0, 2), int))
    app.window = SimpleNamespace(framebuffer_size=lambda: (1280, 720), size=lambda: (1280, 720),
                                 set_title=lambda title: None, close=lambda: setattr(app, "closed", True))
    app.closed, app.dialog = False, None
    app.ui_scale = 1.0
    app.browser, app.timeline = FileBrowser(), TimelineView()
    app.playblast, app._scene_key, app._still = None, None, 0  # as App.__init__ leaves them
    app.session = windowless_session(monkeypatch, tmp_path, model, state, aspect=app.view_aspect)
    app.session.closing.append(lambda: app._step_playblast(cancel=True))
    app.session.opened.append(lambda model: None)  # the window would make a renderer for it
    return app


class HeadlessUi:
    """The window's UI frame over a session, Dear ImGui in process (a `gui` fixture must be active): the
    session's tick, the input handling, the menu and the panel, then the requests carried out, as
    App.frame does them, without drawing the scene. What the panel displays is recorded (ui.layout).
    With ``app`` (a windowless_app over the session) all the window's UI (App.draw_ui: the timeline, the
    file browser, overlays, gizmo, HUD and help beside the menu and panel)."""

    def __init__(self, session, app=None):
        from viewer.ui import layout
        from viewer.ui.plots import CurveCache

        self.session, self.app, self.curves = session, app, CurveCache()
        self.stats = SimpleNamespace(fps=60.0, frame_ms=1.0, pose_ms=0.1, draw_ms=0.5, ui_ms=0.2)
        layout.enable(True)

    def frame(self, press: tuple[str, ...] = (), dt: float = 1 / 60, keys=(), open_trees: tuple[str, ...] = (),
              menus: tuple[str, ...] = (), mouse: tuple[float, float] | None = None, button: bool | None = None,
              wheel: float = 0.0, text: str = ""):
        """One frame. ``press``: the buttons, selectables and menu items clicked in it (by label, without
        its ##id); ``keys``: ImGui keys pressed and released in it (io.add_key_event, as the window's
        backend queues them); ``open_trees``: tree nodes opened (by the start of their label);
        ``menus``: the menus held open (File, View); ``mouse``: the pointer moved there before it;
        ``button``: the left button pressed (True) or released (False) before it; ``wheel``: the mouse
        wheel turned (negative: down, the panel scrolls on); ``text``: typed into the field with the
        keyboard. With an app, the window's part of the requests too (App._carry_out: quit, the file
        dialogs, the playblast). Returns its requests."""
        from imgui_bundle import imgui

        from viewer.ui import panel
        from viewer.ui.controls import editing, handle_input
        from viewer.ui.requests import Requests

        s, io = self.session, imgui.get_io()
        poses = s.tick(dt)
        if mouse is not None:
            io.add_mouse_pos_event(*mouse)
        if button is not None:
            io.add_mouse_button_event(0, button)
        if wheel:
            io.add_mouse_wheel_event(0.0, wheel)
        if text:
            io.add_input_characters_utf8(text)
        for key in keys:
            io.add_key_event(key, True)
        imgui.new_frame()
        requests = Requests()
        host = s.host(stats=self.stats, curves=self.curves, **({"ui_scale": self.app.ui_scale} if self.app else {}))
        handle_input(host, requests)
        with _clicking(press, open_trees, menus):
            if self.app is not None:
                self.app.draw_ui(host, requests, self.app.scene_views(poses))
            else:
                panel.draw_menu(host, requests)
                panel.draw_panel(host, requests, s.mem)
        still_editing = editing()
        imgui.render()
        for key in keys:
            io.add_key_event(key, False)
        s.carry_out(requests)
        if self.app is not None:
            self.app._carry_out(requests)
        s.after_frame(still_editing)
        return requests

    def drag(self, x0: float, y0: float, x1: float, y1: float, steps: int = 6):
        """Press at (x0, y0), move in steps (ImGui sees a drag over frames), release at (x1, y1)."""
        self.frame(mouse=(x0, y0))
        self.frame(button=True)
        for k in range(1, steps + 1):
            self.frame(mouse=(x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps))
        return self.frame(button=False)

    def reveal(self, name: str) -> list[float]:
        """Scroll the panel with the wheel, as a user would, until the widget ``name`` is in view; its rect."""
        from viewer.ui import layout

        for _ in range(60):
            panel, rect = layout._rects["panel"], layout._rects[name]
            if rect[1] < panel[1] + 4:
                wheel = 1.0
            elif rect[3] > panel[3] - 4:
                wheel = -1.0
            else:
                return rect
            self.frame(mouse=(panel[0] + 30, (panel[1] + panel[3]) / 2))
            self.frame(wheel=wheel)
        raise AssertionError(f"{name} never came into view")

    def click(self, x: float, y: float, **frame):
        """A left click at (x, y) as a hand makes it: the pointer there, the button down, then up."""
        self.frame(mouse=(x, y), **frame)
        self.frame(button=True)
        return self.frame(button=False)

    def shown(self) -> dict:
        from viewer.ui import layout

        return dict(layout._shown)

    def close(self):
        from viewer.ui import layout

        layout.enable(False)


@contextlib.contextmanager
def _clicking(press, open_trees, menus=()):
    """ImGui's button, selectable, menu item and tree_node as a click on the labels named would make them
    answer; the menus named as if open (their items drawn in the menu bar, the popup not opened)."""
    from imgui_bundle import imgui

    button, selectable, tree_node = imgui.button, imgui.selectable, imgui.tree_node
    menu_item, begin_menu, end_menu = imgui.menu_item, imgui.begin_menu, imgui.end_menu
    opened: list[bool] = []  # per begun menu: held open here (no ImGui popup to end)

    def begin(label, *a, **k):
        if label in menus:
            opened.append(True)
            return True
        shown = begin_menu(label, *a, **k)
        if shown:
            opened.append(False)
        return shown

    def end():
        if not opened.pop():
            end_menu()

    def named(label: str) -> bool:
        return label.split("##")[0] in press

    def open_tree(label, *args):
        if any(label.startswith(t) for t in open_trees):
            imgui.set_next_item_open(True)
        return tree_node(label, *args)

    imgui.button = lambda label, *a, **k: button(label, *a, **k) or named(label)
    imgui.selectable = lambda label, *a, **k: (lambda r: (r[0] or named(label), r[1]))(selectable(label, *a, **k))
    imgui.tree_node = open_tree
    imgui.menu_item = lambda label, *a, **k: (lambda r: (r[0] or named(label), r[1]))(menu_item(label, *a, **k))
    imgui.begin_menu, imgui.end_menu = begin, end
    try:
        yield
    finally:
        imgui.button, imgui.selectable, imgui.tree_node = button, selectable, tree_node
        imgui.menu_item, imgui.begin_menu, imgui.end_menu = menu_item, begin_menu, end_menu
