"""OpenGL contexts: headless through EGL (Mesa llvmpipe where there is no GPU).

A process has one headless context (``shared_context``), made once and kept: every headless view,
crowd and test draws on it and releases its own objects, so a thousand models rendered cost no
more GL memory than one. Separate contexts would also fight over which one is current: moderngl
never makes a standalone context current again after creating it, so objects of the older one
would be read and written through the newest one's names. EGL makes it current on the thread that
created it: headless rendering belongs to that thread.
"""

from __future__ import annotations

import moderngl


class ContextError(RuntimeError):
    pass


_shared: moderngl.Context | None = None


def headless_context() -> moderngl.Context:
    """A new standalone OpenGL 3.3+ core context on EGL; no display needed. Most callers want
    ``shared_context`` (one per process); a new one is current from here on."""
    try:
        return moderngl.create_context(standalone=True, backend="egl", require=330)
    except Exception as e:  # moderngl/glcontext raise plain Exceptions for a missing libEGL
        raise ContextError(
            f"cannot create a headless OpenGL context through EGL ({e}); "
            "install Mesa's EGL: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"
        ) from None


def shared_context() -> moderngl.Context:
    """The process's headless context, created on first use (ContextError where EGL is missing).
    Its objects belong to whoever made them: each view releases its own (render.headless)."""
    global _shared
    if _shared is None:
        _shared = headless_context()
    return _shared
