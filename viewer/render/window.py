"""A desktop window (glfw, GL 3.3 core, vsync) with a moderngl context on it.

imgui_bundle is imported before glfw so that both use the libglfw that ships
with imgui_bundle: its C++ glfw backend then drives the same window.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import glfw
import imgui_bundle  # noqa: F401  (sets glfw's library search path first)
import moderngl


class WindowError(RuntimeError):
    pass


class Window:
    def __init__(self, title: str, size: tuple[int, int] = (1280, 720), visible: bool = True):
        if not glfw.init():
            raise WindowError("cannot initialise glfw (is there a display? try xvfb-run)")
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.SCALE_TO_MONITOR, True)  # HiDPI: logical size, a larger framebuffer
        glfw.window_hint(glfw.VISIBLE, visible)
        self.handle = glfw.create_window(size[0], size[1], title, None, None)
        if not self.handle:
            glfw.terminate()
            raise WindowError("cannot create an OpenGL 3.3 core window")
        glfw.make_context_current(self.handle)
        glfw.swap_interval(1)
        self.ctx = moderngl.create_context(require=330)

    @property
    def address(self) -> int:
        import ctypes

        return ctypes.cast(self.handle, ctypes.c_void_p).value

    def on_drop(self, callback):
        """callback(list of paths) when files are dropped on the window."""
        glfw.set_drop_callback(self.handle, lambda _window, paths: callback(list(paths)))

    def on_key(self, callback):
        """callback(key, ctrl, shift, alt) at every key press, with the modifiers held at that press
        (key: the layout's name, "q", "7"; "" for keys without one). ImGui's input queue may apply
        a quick tap's Ctrl release in the frame that sees its Q press, losing the chord; this does
        not. Install it before ImGui's glfw backend, which then chains to it."""
        def press(_window, key, scancode, action, mods):
            if action == glfw.PRESS:
                name = glfw.get_key_name(key, scancode) or (chr(key) if 32 < key < 127 else "")
                callback(name.lower(), bool(mods & glfw.MOD_CONTROL), bool(mods & glfw.MOD_SHIFT),
                         bool(mods & glfw.MOD_ALT))

        self._key_callback = press  # glfw holds only the C pointer
        glfw.set_key_callback(self.handle, press)

    def on_input(self, callback):
        """callback() at every mouse move, button, scroll, typed character, resize, focus or expose
        (keys: on_key). Install it before ImGui's glfw backend, which then chains to it."""
        def any_event(*_args):
            callback()

        self._input_callback = any_event  # glfw holds only the C pointer
        for setter in (glfw.set_cursor_pos_callback, glfw.set_mouse_button_callback, glfw.set_scroll_callback,
                       glfw.set_char_callback, glfw.set_framebuffer_size_callback, glfw.set_window_focus_callback,
                       glfw.set_cursor_enter_callback, glfw.set_window_refresh_callback):
            setter(self.handle, any_event)

    def framebuffer_size(self) -> tuple[int, int]:
        return glfw.get_framebuffer_size(self.handle)

    def content_scale(self) -> float:
        """The desktop's scale for this window's monitor (1.0 at 96 dpi, 2.0 on a 2x HiDPI screen)."""
        return float(glfw.get_window_content_scale(self.handle)[0])

    def size(self) -> tuple[int, int]:
        return glfw.get_window_size(self.handle)

    def read_rgb(self):
        """The window's framebuffer as (H, W, 3) uint8, first row at the top."""
        import numpy as np

        w, h = self.framebuffer_size()
        data = self.ctx.screen.read(components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(h, w, 3)[::-1]

    def should_close(self) -> bool:
        return glfw.window_should_close(self.handle)

    def close(self):
        glfw.set_window_should_close(self.handle, True)

    def set_title(self, title: str):
        glfw.set_window_title(self.handle, title)

    def swap(self):
        glfw.swap_buffers(self.handle)

    @staticmethod
    def poll():
        glfw.poll_events()

    @staticmethod
    def wait(timeout_s: float):
        """Sleep until an event arrives or ``timeout_s`` passes (an idle window's frame)."""
        glfw.wait_events_timeout(timeout_s)

    def destroy(self):
        self.ctx.release()
        glfw.destroy_window(self.handle)
        glfw.terminate()


def run_frames(window, frame: Callable[[float], None], max_frames: int = 0,
               pace: Callable[[], float] = lambda: 0.0) -> list[float]:
    """The frame loop of every window (the viewer's and the crowd's): ``frame(dt)`` until the window
    closes or ``max_frames`` frames ran (0: no limit). dt is the wall time since the last frame less
    an idle wait (``pace`` waits when it may and returns the seconds it waited: not animation time).
    Returns each frame's own duration in seconds."""
    last = time.perf_counter()
    times: list[float] = []
    while not window.should_close():
        last += pace()
        now = time.perf_counter()
        frame(now - last)
        last = now
        times.append(time.perf_counter() - now)
        if max_frames and len(times) >= max_frames:
            break
    return times
