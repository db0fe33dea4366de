"""OpenGL contexts: headless through EGL (Mesa llvmpipe where there is no GPU)."""

from __future__ import annotations

import moderngl


class ContextError(RuntimeError):
    pass


def headless_context() -> moderngl.Context:
    """A standalone OpenGL 3.3+ core context on EGL; no display needed."""
    try:
        return moderngl.create_context(standalone=True, backend="egl", require=330)
    except Exception as e:  # moderngl/glcontext raise plain Exceptions for a missing libEGL
        raise ContextError(
            f"cannot create a headless OpenGL context through EGL ({e}); "
            "install Mesa's EGL: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"
        ) from None
