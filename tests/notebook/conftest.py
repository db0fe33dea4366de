"""The notebook tests: the front end built once per run (tools/build_notebook_js.py: three.js and
esbuild from npm), skipped with the reason when it cannot be built; a software-WebGL Chromium."""

from __future__ import annotations

import subprocess

import pytest

pytest.importorskip("anywidget", reason="the notebook extra is not installed (pip install -e '.[test]')")

from tests.conftest import ROOT  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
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
