"""Notifications: errors, warnings and confirmations over the top right of the scene.

They never move the panel. Errors and warnings stay until dismissed (x) or until
the same message is replaced; confirmations ("saved ...") fade after a few seconds.
A model's warnings (level "file"), its reader's and what the engine finds playing it, name
their file and go when another model opens.
The list lives in ViewState.notices as plain (level, text, time) entries.
"""

from __future__ import annotations

import time

COLOURS = {"error": (1.0, 0.5, 0.45, 1.0), "warning": (1.0, 0.82, 0.45, 1.0), "info": (0.7, 0.92, 0.7, 1.0)}
COLOURS["file"] = COLOURS["warning"]  # a warning about the open model's file
INFO_SECONDS = 4.0
MAX_SHOWN = 5


def notify(view, level: str, text: str) -> None:
    """Add a notice (a repeated text moves to the top instead of stacking)."""
    view.notices[:] = [n for n in view.notices if n[1] != text]
    view.notices.append((level, text, time.monotonic()))
    del view.notices[:-20]


def dismiss_errors(view) -> None:
    """A later success clears the errors that it answers (a good file after a bad one)."""
    view.notices[:] = [n for n in view.notices if n[0] != "error"]


def model_warnings(view, name: str, warnings, limit: int = 5) -> None:
    """The open model's warnings (its first ``limit``), each naming its file, in place of the last
    model's: those spoke of a file no longer on screen."""
    view.notices[:] = [n for n in view.notices if n[0] != "file"]
    for w in list(warnings)[:limit]:
        w = w.removeprefix("warning:").strip()
        notify(view, "file", f"warning: {name}: {w}")


def engine_warnings(view, name: str, warnings, seen: set) -> set:
    """What the engine found while playing (foot lock without legs, a shake bone not in the rig) as
    the open model's notices, each once: a dismissed one stays dismissed. Returns ``seen`` with them."""
    for w in warnings:
        if w not in seen:
            seen.add(w)
            notify(view, "file", f"warning: {name}: {w.removeprefix('warning:').strip()}")
    return seen


def draw_notices(view, right: float, top: float, scale: float = 1.0) -> None:
    """Stacked from (right, top) downwards, newest first."""
    from imgui_bundle import imgui  # here: notify() is called where no UI is loaded

    from . import layout

    now = time.monotonic()
    view.notices[:] = [n for n in view.notices if n[0] != "info" or now - n[2] < INFO_SECONDS]
    shown = list(reversed(view.notices))[:MAX_SHOWN]
    layout.show("notices", [n[1] for n in shown])
    if not shown:
        return
    width = 440 * scale
    style = imgui.get_style()
    text_width = width - 2 * style.window_padding.x - imgui.calc_text_size("x").x - 2 * style.frame_padding.x \
        - style.item_spacing.x
    heights = [max(imgui.calc_text_size(n[1], False, text_width).y, imgui.get_frame_height()) for n in shown]
    height = sum(heights) + style.item_spacing.y * (len(shown) - 1) + 2 * style.window_padding.y
    imgui.set_next_window_pos((right - 10 * scale, top + 10 * scale), imgui.Cond_.always, (1.0, 0.0))
    imgui.set_next_window_size((width, height), imgui.Cond_.always)
    imgui.set_next_window_bg_alpha(0.9)
    flags = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.no_move
             | imgui.WindowFlags_.no_saved_settings | imgui.WindowFlags_.no_focus_on_appearing
             | imgui.WindowFlags_.no_nav)
    imgui.begin("##notices", None, flags)
    closed = None
    for k, (level, text, _) in enumerate(shown):
        imgui.push_id(k)
        if imgui.small_button("x"):
            closed = text
        layout.mark(f"notice {k} close")
        imgui.same_line()
        imgui.push_style_color(imgui.Col_.text, COLOURS.get(level, COLOURS["info"]))
        imgui.push_text_wrap_pos(imgui.get_cursor_pos_x() + text_width)
        imgui.text_unformatted(text)
        imgui.pop_text_wrap_pos()
        imgui.pop_style_color()
        imgui.pop_id()
    imgui.end()
    if closed is not None:
        view.notices[:] = [n for n in view.notices if n[1] != closed]
