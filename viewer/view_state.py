"""What the window shows and how: plain data the panel edits, next to the AnimState."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class ViewState:
    skinning: str = "lbs"  # lbs | dqs
    max_influences: int = 8
    cpu_skinning: bool = False
    skeleton: bool = False
    joint_names: bool = True  # names of joints under the mouse when the skeleton is shown
    grid: bool = True
    wireframe: bool = False
    bind_pose: bool = False
    heat_map: bool = False  # colour by the selected joint's skin weights
    selected_joint: int | None = None
    compare: bool = False  # baked only | procedural only | both, side by side
    show_panel: bool = True
    show_timeline: bool = True
    show_help: bool = False  # the shortcut list (F1 or ?)
    panel_width: float = 0.0  # window pixels as the user last dragged it; 0: the default
    timeline_height: float = 0.0  # window pixels, measured each frame
    menu_height: float = 0.0  # window pixels, measured each frame
    loop_range: tuple[float, float] | None = None  # the timeline's in / out, in clip seconds
    loop_clip: str | None = None  # the clip the range belongs to
    background: tuple[float, float, float] = (0.15, 0.16, 0.19)
    look: str = "pbr"  # pbr | fast (render.renderer.LOOKS)
    tone_map: str = "neutral"  # neutral | aces (pbr look)
    exposure: float = 0.0  # EV (pbr look)
    msaa: int = 4  # samples per pixel of the window's scene (0: off)
    still_msaa: int = 4  # samples for a frame the same as the last one, where msaa is off (0: never)
    fixed_dt: float = 1.0 / 60.0  # the animation clock's step, whatever the frame rate
    recent_files: list[str] = field(default_factory=list)
    motion_path: bool = False  # the selected bone's path over the clip (ui.motion_paths)
    ghost_step: int = 0  # onion skin: the skeleton every N clip frames (0: none)
    contacts: bool = True  # each foot's contacts as bars on the timeline
    playblast_progress: float | None = None  # 0..1 while a playblast records (ui.playblast), else None
    notices: list = field(default_factory=list)  # (level, text, time): ui.notify shows them over the scene


@dataclass
class CrowdView:
    """The crowd window's live settings (`viewer crowd`), edited by its panel (ui.crowd_panel)."""

    playing: bool = True
    speed: float = 1.0
    clock: float = 0.0  # the crowd's playback time (s)
    culling: bool = True  # draw only the characters in the view frustum
    lod_pixels: float = 0.0  # characters smaller than this on screen get the coarse mesh
    show_panel: bool = True
    screenshot: bool = False  # a request: write the next frame to a PNG
