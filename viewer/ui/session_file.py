"""The window's session: what was open and how, kept in ~/.config/viewer/session.json.

Written when the window closes (and when a model opens), read at the next start:
the model, its playback state (clips, mixer, shake, noise, springs), the motions retargeted onto it
(their files, bone-map edits, hip offset and snap: retargeted again on restore), the camera,
the view settings, the panel's own values and open sections, and the window's size. Plain JSON, versioned; a file that
does not parse or no longer fits is ignored with a warning, never an error.
`viewer --no-session` neither reads nor writes it.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

from ..playback.state import Action, AnimState, MotionSettings, NoiseParams, SpringSettings, Trigger, shake_from_dict
from ..view_state import ViewState
from .files import config_dir

VERSION = 1
# the view settings a session keeps (not the error, the recent files or the selection by index)
VIEW_KEYS = ("skinning", "max_influences", "cpu_skinning", "skeleton", "joint_names", "grid", "wireframe",
             "bind_pose", "heat_map", "compare", "show_panel", "background", "msaa", "still_msaa", "panel_width",
             "show_timeline", "loop_range", "loop_clip", "motion_path", "ghost_step", "contacts")


def session_path() -> Path:
    return config_dir() / "session.json"


def snapshot(model_path: str, state: AnimState, view: ViewState, camera: dict, memory, joint_names,
             window_size: tuple[int, int] | None = None, motions: list[dict] | None = None) -> dict:
    """``motions``: the retargeted motions' recipes (playback.retarget_edit.motion_specs), made again
    on restore before the state that plays them."""
    from .sections import open_sections

    selected = view.selected_joint
    return {
        "window": None if window_size is None else [int(window_size[0]), int(window_size[1])],
        "sections": open_sections(),
        "version": VERSION,
        "model": str(Path(model_path).resolve()),
        "state": dataclasses.asdict(state),
        "camera": camera,
        "view": {k: getattr(view, k) for k in VIEW_KEYS if hasattr(view, k)},
        "selected": None if selected is None else str(joint_names[selected]),
        "panel": dataclasses.asdict(memory),
        "motions": list(motions or []),
    }


def save(data: dict, path: Path | None = None) -> None:
    """Atomically (a temp file renamed over it); a read-only home keeps no session, silently."""
    path = path or session_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(data, indent=1))
        os.replace(tmp, path)
    except OSError:
        pass


def load(path: Path | None = None) -> tuple[dict | None, str | None]:
    """(the session, None) or (None, a warning line) or (None, None) when there is none."""
    path = path or session_path()
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        return None, None
    except (OSError, ValueError) as e:
        return None, f"warning: {path}: ignoring the saved session ({e})"
    if not isinstance(data, dict) or data.get("version") != VERSION:
        return None, f"warning: {path}: ignoring a saved session of another version"
    return data, None


def last_model(data: dict | None) -> str | None:
    """The session's model, if it still exists."""
    model = data.get("model") if data else None
    return model if isinstance(model, str) and Path(model).is_file() else None


def window_size(data: dict | None) -> str | None:
    """The session's window size as `--size` writes it ("1280x720"), None when it has none that fits."""
    size = data.get("window") if data else None
    try:
        w, h = (int(v) for v in size)
    except (TypeError, ValueError):
        return None
    return f"{w}x{h}" if 64 <= w <= 16384 and 64 <= h <= 16384 else None


def _known(cls, d: dict) -> dict:
    names = {f.name for f in dataclasses.fields(cls)}
    return {k: v for k, v in d.items() if k in names}


def _tuple(v):
    return None if v is None else tuple(v)


def action_from_dict(d: dict) -> Action:
    d = _known(Action, d)
    d["fade_in"], d["fade_out"] = _tuple(d.get("fade_in")), _tuple(d.get("fade_out"))
    if d.get("sync") is not None:
        d["sync"] = action_from_dict(d["sync"])
    return Action(**d)


def _trigger(d: dict) -> Trigger:
    d = _known(Trigger, d)
    if d.get("shake") is not None:
        d["shake"] = shake_from_dict(d["shake"], "session")
    return Trigger(**d)


def state_from_dict(d: dict) -> AnimState:
    """An AnimState from its JSON (dataclasses.asdict) form; ValueError / TypeError when unusable."""
    d = _known(AnimState, d)
    d["actions"] = [action_from_dict(a) for a in d.get("actions", [])]
    d["shake"] = shake_from_dict(d.get("shake", {}), "session")
    d["triggers"] = [_trigger(t) for t in d.get("triggers", [])]
    d["noise"] = NoiseParams(**_known(NoiseParams, d.get("noise", {})))
    d["spring"] = SpringSettings(**_known(SpringSettings, d.get("spring", {})))
    motion = _known(MotionSettings, d.get("motion", {}))
    motion["look_at"] = _tuple(motion.get("look_at"))
    d["motion"] = MotionSettings(**motion)
    # JSON object keys are strings: the morph slots are integers
    d["morph_overrides"] = {int(k): float(v) for k, v in d.get("morph_overrides", {}).items()}
    return AnimState(**d)


def apply_view(view: ViewState, d: dict) -> None:
    for k in VIEW_KEYS:
        if k in d and hasattr(view, k):
            v = d[k]
            setattr(view, k, tuple(v) if isinstance(v, list) else v)


def apply_memory(memory, d: dict) -> None:
    for k, v in _known(type(memory), d).items():
        setattr(memory, k, v)
