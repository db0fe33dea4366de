import pytest


@pytest.fixture(scope="session")
def gl():
    """One headless EGL context for the render tests; skip only where EGL is truly absent."""
    from viewer.render.context import ContextError, headless_context

    try:
        return headless_context()
    except ContextError as e:
        pytest.skip(f"no EGL OpenGL here: {e}")
