"""An in-window file browser: File > Open where no native dialog exists (no zenity / kdialog).

imgui-bundle ships ImFileDialog, but it needs texture callbacks that only its own
runners (hello_imgui / immapp) install, so under this app's glfw backend it fails
with bad_function_call (pthom/imgui_bundle#294); this is a small modal in plain
ImGui instead: a path field, Up, the recent folders, an extension filter, folders
then files, double-click (or Open) to load.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from imgui_bundle import imgui

from . import layout
from .controls import escape_for

TITLE = "Open a model"
# Every suffix viewer.io reads (ui may not import io: tests/ui/test_file_browser.py keeps them equal).
_KINDS = [("glTF", (".glb", ".gltf")), ("FBX", (".fbx",)), ("BVH motion", (".bvh",)), ("DirectX", (".x",))]
FILTERS = [(f"{label} ({' '.join(suffixes)})", suffixes)
           for label, suffixes in [("Models", tuple(s for _, group in _KINDS for s in group))] + _KINDS]
FILTERS.append(("All files", ()))


@dataclass
class Entry:
    name: str
    is_dir: bool
    size: int = 0


def list_folder(folder: Path, suffixes: tuple[str, ...], hidden: bool = False) -> list[Entry]:
    """Folders, then the files with one of ``suffixes`` (all when empty), each sorted by name."""
    dirs, files = [], []
    try:
        with os.scandir(folder) as it:
            for e in it:
                if not hidden and e.name.startswith("."):
                    continue
                try:
                    if e.is_dir():
                        dirs.append(Entry(e.name, True))
                    elif not suffixes or e.name.lower().endswith(suffixes):
                        files.append(Entry(e.name, False, e.stat().st_size))
                except OSError:
                    continue
    except OSError:
        return []
    key = lambda e: e.name.lower()  # noqa: E731
    return sorted(dirs, key=key) + sorted(files, key=key)


def recent_folders(recent_files: list[str]) -> list[str]:
    """The folders of the recent files, most recent first, each once."""
    seen: list[str] = []
    for f in recent_files:
        d = str(Path(f).parent)
        if d not in seen and Path(d).is_dir():
            seen.append(d)
    return seen


def _size(n: int) -> str:
    for unit in ("B", "KB", "MB", "GB"):
        if n < 1024 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return ""


@dataclass
class FileBrowser:
    folder: Path = field(default_factory=Path.cwd)
    filter: int = 0
    selected: str = ""
    path_text: str = ""
    error: str = ""
    want_open: bool = False
    _entries: list[Entry] | None = None

    def open(self, start: str | Path):
        self.go(Path(start))
        self.want_open = True

    def go(self, folder: Path):
        folder = folder.expanduser()
        if folder.is_dir():
            self.folder, self.selected, self.error = folder.resolve(), "", ""
            self.path_text = str(self.folder)
            self._entries = None
        else:
            self.error = f"{folder}: not a folder"

    def entries(self) -> list[Entry]:
        if self._entries is None:
            self._entries = list_folder(self.folder, FILTERS[self.filter][1])
        return self._entries

    def draw(self, recent_files: list[str], scale: float = 1.0) -> str | None:
        """Draw the modal when open; the chosen file's path once, else None."""
        if self.want_open:
            imgui.open_popup(TITLE)
            self.want_open = False
        display = imgui.get_io().display_size
        imgui.set_next_window_size((min(720 * scale, display.x - 40), min(520 * scale, display.y - 60)),
                                   imgui.Cond_.appearing)
        imgui.set_next_window_pos((display.x / 2, display.y / 2), imgui.Cond_.appearing, (0.5, 0.5))
        opened, _ = imgui.begin_popup_modal(TITLE, None)
        if not opened:
            return None
        chosen = self._toolbar(recent_files)
        chosen = self._list(scale) or chosen
        chosen = self._buttons() or chosen
        if chosen:
            imgui.close_current_popup()
        imgui.end_popup()
        return chosen

    def _toolbar(self, recent_files: list[str]) -> str | None:
        if imgui.button("Up"):
            self.go(self.folder.parent)
        layout.mark("browser Up")
        imgui.same_line()
        imgui.set_next_item_width(-1)
        entered, self.path_text = imgui.input_text("##path", self.path_text, imgui.InputTextFlags_.enter_returns_true)
        layout.mark("browser path")
        if entered:  # a folder goes there, a file opens
            p = Path(self.path_text).expanduser()
            if p.is_file():
                return str(p)
            self.go(p)
        folders = recent_folders(recent_files)
        imgui.align_text_to_frame_padding()
        imgui.text("recent folders")
        imgui.same_line()
        imgui.set_next_item_width(imgui.get_content_region_avail().x * 0.62)
        if imgui.begin_combo("##recent", folders[0] if folders else "(none yet)"):
            for d in folders:
                if imgui.selectable(d, False)[0]:
                    self.go(Path(d))
            imgui.end_combo()
        layout.mark("browser recent")
        imgui.same_line()
        imgui.set_next_item_width(-1)
        changed, self.filter = imgui.combo("##filter", self.filter, [f[0] for f in FILTERS])
        layout.mark("browser filter")
        if changed:
            self._entries = None
        if self.error:
            imgui.text_colored((1.0, 0.45, 0.4, 1.0), self.error)
        return None

    def _list(self, scale: float) -> str | None:
        chosen = None
        imgui.begin_child("files", (0, -imgui.get_frame_height_with_spacing() - 4 * scale), imgui.ChildFlags_.borders)
        entries = self.entries()
        if not entries:
            imgui.text_disabled("no folders or matching files here")
        for e in entries:
            label = e.name + ("/" if e.is_dir else "")
            if imgui.selectable(label, self.selected == e.name, imgui.SelectableFlags_.allow_double_click)[0]:
                self.selected = e.name
                if imgui.is_mouse_double_clicked(imgui.MouseButton_.left):
                    if e.is_dir:
                        self.go(self.folder / e.name)
                        break
                    chosen = str(self.folder / e.name)
            layout.mark(f"browser entry {label}")
            if not e.is_dir:
                imgui.same_line(imgui.get_window_width() - 100 * scale)
                imgui.text_disabled(_size(e.size))
        imgui.end_child()
        return chosen

    def _buttons(self) -> str | None:
        picked = self.folder / self.selected if self.selected else None
        is_file = picked is not None and picked.is_file()
        imgui.begin_disabled(not is_file)
        pressed = imgui.button("Open")
        imgui.end_disabled()
        layout.mark("browser Open")
        imgui.same_line()
        if imgui.button("Cancel") or escape_for("browser"):  # Esc in a dropdown is the dropdown's
            imgui.close_current_popup()
        layout.mark("browser Cancel")
        imgui.same_line()
        imgui.text_disabled(str(picked) if picked else str(self.folder))
        return str(picked) if pressed and is_file else None
