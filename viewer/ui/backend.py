"""Dear ImGui (+ ImPlot) on the window through imgui-bundle's own C++ glfw / opengl3 backends."""

from __future__ import annotations

from pathlib import Path

import imgui_bundle
from imgui_bundle import imgui, implot

from .files import ini_path

FONT = Path(imgui_bundle.__file__).parent / "assets" / "fonts" / "Roboto" / "Roboto-Regular.ttf"
FONT_PX = 15.0  # at scale 1: Roboto is readable where ImGui's 13 px bitmap font is not


def load_font(scale: float) -> bool:
    """imgui-bundle's Roboto at FONT_PX * scale; ImGui's own font where the file is missing."""
    if not FONT.is_file():
        return False
    imgui.get_io().fonts.add_font_from_file_ttf(str(FONT), FONT_PX * scale)
    return True


def style_for(content_scale: float) -> None:
    """The current context's look: dark, rounded, its sizes and font scaled (HiDPI: bigger widgets and text)."""
    imgui.style_colors_dark()
    style = imgui.get_style()
    style.window_rounding = 4.0
    style.frame_rounding = 3.0
    if content_scale != 1.0:
        style.scale_all_sizes(content_scale)
    if not load_font(content_scale) and content_scale != 1.0:
        imgui.get_io().font_global_scale = content_scale


class ImGuiLayer:
    def __init__(self, window_address: int, content_scale: float = 1.0):
        imgui.create_context()
        implot.create_context()
        io = imgui.get_io()
        io.set_ini_filename(ini_path())  # in ~/.config/viewer, never the working folder
        io.config_flags |= imgui.ConfigFlags_.nav_enable_keyboard
        style_for(content_scale)
        imgui.backends.glfw_init_for_opengl(window_address, True)
        imgui.backends.opengl3_init("#version 330")

    def new_frame(self):
        imgui.backends.opengl3_new_frame()
        imgui.backends.glfw_new_frame()
        imgui.new_frame()

    def render(self):
        imgui.render()
        imgui.backends.opengl3_render_draw_data(imgui.get_draw_data())

    def shutdown(self):
        imgui.backends.opengl3_shutdown()
        imgui.backends.glfw_shutdown()
        implot.destroy_context()
        imgui.destroy_context()
