"""The notebook tests: the front end built once per run (tools/build_notebook_js.py: three.js and
esbuild from npm; the modules that need it ask for ``bundle``), skipped with the reason when it cannot
be built; a software-WebGL Chromium. Modules that make widgets skip without anywidget."""

from __future__ import annotations

import subprocess

import pytest

from tests.conftest import ROOT


@pytest.fixture(scope="session")
def bundle():
    """static/widget.js, built from js/widget.js and three.js when missing or stale."""
    import sys

    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import build_notebook_js
    finally:
        sys.path.pop(0)
    try:
        return build_notebook_js.build()
    except (SystemExit, subprocess.CalledProcessError, OSError) as e:
        pytest.skip(f"the notebook front end could not be built: {e}")


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    from tests.browser import chromium

    driver = chromium(tmp_path_factory.mktemp("chromium-profile"), webgl=True)
    yield driver
    driver.quit()
