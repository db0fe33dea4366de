"""The widget's front end: static/widget.js, three.js and widget.js bundled at build time
(tools/build_notebook_js.py), shipped in the package beside three's licence (static/THREE_LICENSE)."""

from __future__ import annotations

from pathlib import Path

from ..errors import UsageError

STATIC = Path(__file__).with_name("static")
BUNDLE = STATIC / "widget.js"
LICENSE = STATIC / "THREE_LICENSE"


def bundle_text() -> str:
    """The bundled ES module; UsageError with the build command when it was never built."""
    if not BUNDLE.is_file():
        raise UsageError(f"the notebook front end is not built ({BUNDLE} is missing): run `make venv` "
                         "or `python tools/build_notebook_js.py` in the source tree")
    return BUNDLE.read_text(encoding="utf-8")
