import pytest


@pytest.fixture(scope="session")
def gl():
    """The process's headless EGL context (the one the API renders on: two would fight over which
    is current); skip only where EGL is truly absent."""
    from viewer.render.context import ContextError, shared_context

    try:
        return shared_context()
    except ContextError as e:
        pytest.skip(f"no EGL OpenGL here: {e}")
