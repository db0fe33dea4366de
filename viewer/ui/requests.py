"""What the panel, the menus and the shortcuts may ask of the application, declared: one `Requests`
per frame, filled by the UI and carried out after it (the viewer session does what is about the
model, its animation and the camera; the window what only a window can: quit, dialogs, capture).
And `PanelMemory`, the widgets' own values that belong to no state but are kept in the session."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Requests:
    """This frame's requests; a field left at its default asks nothing."""

    # -- carried out by the session (viewer.session.ViewerSession.carry_out)
    open_path: str | None = None  # open this model in place of the current one
    load_motion: str | None = None  # FILE or FILE:CLIP retargeted onto the model ("load motion...")
    up_axis: str | None = None  # reload the model with this --up
    reset_defaults: bool = False
    undo: bool = False
    redo: bool = False
    frame_camera: bool = False  # fit the pose now (F)
    reset_camera: bool = False
    view_axis: str | None = None  # front | back | right | left | top | bottom
    range_edge: int = 0  # -1: jump to the loop range's start, +1: its end
    save_preset: str | None = None  # the shake as JSON to this path
    load_preset: str | None = None
    retarget: tuple | None = None  # (clip, bone map overrides, hip offset, snap): retarget again
    save_bone_map: tuple | None = None  # (path, bone map overrides)
    # -- carried out by the window (viewer.app.App)
    open_dialog: bool = False
    open_browser: bool = False  # the in-window browser even where a native dialog exists
    screenshot: bool = False
    quit: bool = False
    help: bool = False
    playblast: str | None = None  # record the view over the clip into this path (ui.playblast)
    stop_playblast: bool = False


@dataclass
class PanelMemory:
    """Widget-local values that are not part of any state (text fields, pending choices)."""

    open_text: str = ""
    preset_path: str = "shake.json"
    trigger_preset: int = 0  # 0: the shake being tuned, then the presets by name
    trigger_strength: float = 1.0
    trigger_duration: float = 0.8
    target_clip: int = 1
    fade_duration: float = 0.5
    blend_weight: float = 0.5
    layer_clip: int = 0
    layer_weight: float = 1.0
    layer_additive: bool = False
    warp: bool = False
