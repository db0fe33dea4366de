"""Opening files: imgui-bundle's portable file dialogs where the desktop has one, and a
recent-files list on disk (ui.file_browser is the in-window fallback)."""

from __future__ import annotations

import json
import os
from pathlib import Path

RECENT_MAX = 10
FILTERS = ["Models", "*.glb *.gltf *.x *.fbx *.bvh", "All files", "*"]


def config_dir() -> Path:
    """$XDG_CONFIG_HOME/viewer (~/.config/viewer): the recent files and ImGui's window settings."""
    return Path(os.environ.get("XDG_CONFIG_HOME", Path.home() / ".config")) / "viewer"


def recent_path() -> Path:
    return config_dir() / "recent.json"


def ini_path() -> str:
    """Where ImGui keeps its settings; "" (none kept) when the folder cannot be made."""
    try:
        config_dir().mkdir(parents=True, exist_ok=True)
    except OSError:
        return ""
    return str(config_dir() / "imgui.ini")


def load_recent() -> list[str]:
    try:
        data = json.loads(recent_path().read_text())
        return [str(p) for p in data if isinstance(p, str)][:RECENT_MAX]
    except (OSError, ValueError):
        return []


def remember(recent: list[str], path: str) -> list[str]:
    path = str(Path(path).resolve())
    recent = [path] + [p for p in recent if p != path]
    recent = recent[:RECENT_MAX]
    try:
        target = recent_path()
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(".tmp")
        tmp.write_text(json.dumps(recent))
        os.replace(tmp, target)
    except OSError:
        pass  # a read-only home: the list lives for this session only
    return recent


NATIVE_TOOLS = ("zenity", "kdialog", "qarma", "matedialog")  # what portable-file-dialogs runs on Linux / BSD


def native_dialog_available() -> bool:
    """Whether portable-file-dialogs can show a dialog here (it fails silently where it cannot)."""
    import shutil
    import sys

    if sys.platform in ("win32", "darwin"):
        return True
    return any(shutil.which(t) for t in NATIVE_TOOLS)


class OpenDialog:
    """A non-blocking native open dialog; ``poll`` returns the chosen path once, or None."""

    def __init__(self, start: str = "."):
        from imgui_bundle import portable_file_dialogs as pfd

        self.dialog = pfd.open_file("Open a model", start, FILTERS)

    def poll(self) -> tuple[bool, str | None]:
        if not self.dialog.ready(0):
            return False, None
        result = self.dialog.result()
        return True, (result[0] if result else None)
