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
_enabled = False


def enable(on: bool):
    global _enabled
    _enabled = on


def mark(name: str):
    """Record the last item's rect (in window pixels) under ``name``."""
    if _enabled:
        lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        _rects[name] = [lo.x, lo.y, hi.x, hi.y]


def dump(path: str | Path):
    """Write the rects atomically, so a reader never sees half a file."""
    if not _enabled:
        return
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_rects))
    os.replace(tmp, path)
