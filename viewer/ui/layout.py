"""Where named widgets sit on screen, written to a JSON file when asked (--layout-dump).

Tests drive the real window with xdotool and need to know where, say, the
amplitude slider is; recording the rects ImGui laid out is exact where a
hard-coded pixel position would rot.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from imgui_bundle import imgui

_rects: dict[str, list[float]] = {}
_shown: dict[str, object] = {}  # what the panel displays (a clip name, a time), for the tests to read
_enabled = False


def enable(on: bool):
    global _enabled
    _enabled = on


def mark(name: str):
    """Record the last item's rect (in window pixels) under ``name``."""
    if _enabled:
        lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        _rects[name] = [lo.x, lo.y, hi.x, hi.y]


def rect(name: str) -> list[float] | None:
    return _rects.get(name)


def put(name: str, lo, hi):
    """Record a rect that is not an ImGui item (the scene viewport, a timeline's track)."""
    if _enabled:
        _rects[name] = [float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])]


def show(name: str, value):
    """Record what a widget displays now (dumped under "__shown__")."""
    if _enabled:
        _shown[name] = value


def dump(path: str | Path, extra: dict | None = None):
    """Write the rects (and ``extra`` under "__state__") atomically, so a reader never sees half a file."""
    if not _enabled:
        return
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps({**_rects, "__state__": extra or {}, "__shown__": _shown}, default=str))
    os.replace(tmp, path)
