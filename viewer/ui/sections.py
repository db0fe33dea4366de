"""Which of the panel's collapsing sections are open: kept as they are drawn, for the session file,
and set once from it at the next start (ImGui's ini keeps windows, not the headers inside them)."""

from __future__ import annotations

from imgui_bundle import imgui

_open: dict[str, bool] = {}  # label -> open, as last drawn
_restored: dict[str, bool] = {}  # label -> open, from the session, applied on the header's next draw


def header(label: str, default_open: bool = False) -> bool:
    """imgui.collapsing_header, remembered by its label."""
    if label in _restored:
        imgui.set_next_item_open(_restored.pop(label), imgui.Cond_.always)
    opened = bool(imgui.collapsing_header(label, imgui.TreeNodeFlags_.default_open if default_open else 0))
    _open[label] = opened
    return opened


def open_sections() -> dict[str, bool]:
    return dict(_open)


def restore(saved) -> None:
    """The session's {label: open}; anything else is ignored."""
    _restored.clear()
    if isinstance(saved, dict):
        _restored.update({str(k): bool(v) for k, v in saved.items()})
