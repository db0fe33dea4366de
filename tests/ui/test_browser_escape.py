"""Esc in the Open dialog (issue 25, item 8): with a dropdown open it closes the dropdown only, as F1
says; with none open it closes the dialog. Dear ImGui in process, keyboard navigation on as the app has it."""

from __future__ import annotations

import pytest
from imgui_bundle import imgui

from viewer.ui import layout
from viewer.ui.file_browser import TITLE, FileBrowser


@pytest.fixture()
def gui(bare_gui):
    """ImGui with keyboard navigation on, as the app has it; the widgets' rects recorded."""
    bare_gui.config_flags |= imgui.ConfigFlags_.nav_enable_keyboard
    layout.enable(True)
    yield bare_gui
    layout.enable(False)


def frame(browser, events=()):
    for event in events:
        event()
    imgui.new_frame()
    browser.draw([])
    open_now = imgui.is_popup_open(TITLE)
    imgui.render()
    return open_now


def test_escape_closes_a_dropdown_then_the_dialog(gui, tmp_path):
    io = gui
    browser = FileBrowser()
    browser.open(tmp_path)
    for _ in range(3):
        assert frame(browser)
    x0, y0, x1, y1 = layout.rect("browser filter")
    centre = ((x0 + x1) / 2, (y0 + y1) / 2)
    frame(browser, [lambda: io.add_mouse_pos_event(*centre), lambda: io.add_mouse_button_event(0, True)])
    frame(browser, [lambda: io.add_mouse_button_event(0, False)])
    frame(browser)
    assert imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id | imgui.PopupFlags_.any_popup_level) \
        and frame(browser), "the filter dropdown did not open"
    frame(browser, [lambda: io.add_key_event(imgui.Key.escape, True)])
    assert frame(browser, [lambda: io.add_key_event(imgui.Key.escape, False)]), "Esc closed the whole dialog"
    for _ in range(2):
        assert frame(browser)
    frame(browser, [lambda: io.add_key_event(imgui.Key.escape, True)])
    assert not frame(browser, [lambda: io.add_key_event(imgui.Key.escape, False)]), "Esc left the dialog open"
