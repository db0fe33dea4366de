"""Dear ImGui in process for the UI tests, without a window: a context (and ImPlot's), no ini file,
a 1280x720 display at 60 fps, the "renderer" taking care of textures so ImGui runs headless.

``bare_gui``: that and nothing more (what a section's real open / closed state needs); ``gui``: every
collapsing header forced open, so a panel test draws every section."""

from __future__ import annotations

import pytest
from imgui_bundle import imgui, implot


@pytest.fixture()
def bare_gui():
    from viewer.ui import sections

    imgui.create_context()
    implot.create_context()
    io = imgui.get_io()
    io.set_ini_filename("")
    io.display_size = (1280, 720)
    io.delta_time = 1 / 60
    io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
    sections._open.clear()  # what other tests' panels drew
    yield io
    sections.restore(None)
    implot.destroy_context()
    imgui.destroy_context()


@pytest.fixture()
def gui(bare_gui, monkeypatch):
    monkeypatch.setattr(imgui, "collapsing_header", lambda *a, **k: True)
    return bare_gui
