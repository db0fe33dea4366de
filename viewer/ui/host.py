"""What the panel, the plots and the input handling may use of the application: this, and no more.

The window (viewer.app, through viewer.session.ViewerSession.host) builds one per frame; the tests
build one around an Engine. Edits go to ``state`` / ``view`` (plain data) or through the three
callables. The crowd window's panel sees a `CrowdHost` the same way.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

from ..anim.mixer import ClipAction
from ..playback.controller import Clock
from ..playback.state import AnimState
from ..view_state import CrowdView, ViewState


@dataclass
class Host:
    """The application as the main window's panel sees it for one frame: the model (read only), the
    state and view to edit, what plays now, seeking, and the window's figures to show."""

    model: Any  # viewer.model.Model: read only
    view: ViewState
    state: AnimState
    current: Callable[[], ClipAction | None]  # what plays now (its clip, its clip time)
    seek: Callable[[float], None]  # jump the playback time (springs restart)
    step_key: Callable[[int], None]  # pause on the next (+1) / previous (-1) key
    warnings: list[str] = field(default_factory=list)
    route: str = "numpy"  # how the last frame was evaluated (kernel or numpy), with the reason
    camera: Any = None  # viewer.render.camera.OrbitCamera: the mouse orbits / pans / zooms it
    stats: Any = field(default_factory=lambda: SimpleNamespace(fps=0.0, frame_ms=0.0, pose_ms=0.0, draw_ms=0.0,
                                                               ui_ms=0.0))
    shake_history: deque = field(default_factory=deque)
    curves: Any = None  # plots.CurveCache, kept by the app across frames
    ui_scale: float = 1.0
    up_axis: str = "auto"  # the --up the open model was loaded with
    # joint -> (local 4x4, world 4x4, a note) of the pose now, for the bone inspector; None: no inspector
    inspect: Callable[[int], tuple[Any, Any, str]] | None = None
    # this frame's key presses as the window saw them, (key, ctrl, shift, alt) with the modifiers held at
    # each press; None (no window): ImGui's key state decides the Ctrl shortcuts
    chords: list[tuple[str, bool, bool, bool]] | None = None
    # the engine's animation graph as it plays (playback/graph_run.GraphPlayback; None without a graph):
    # the graph section (ui/blend_pad.py) reads it
    graph: Callable[[], Any] | None = None

    @classmethod
    def around(cls, engine, view: ViewState, **kw) -> Host:
        """A host over an engine and its clock (what the app does each frame)."""
        clock = Clock(engine)

        def current():
            return engine.mixer().current(engine.state.time)

        kw.setdefault("inspect", lambda joint: inspect(engine, joint))
        kw.setdefault("graph", engine.graph)
        return cls(model=engine.model, view=view, state=engine.state, current=current, seek=clock.seek,
                   step_key=clock.step_key, warnings=engine.warnings, route=engine.route, **kw)


def inspect(engine, joint: int) -> tuple[Any, Any, str]:
    """The joint's local and world matrices now, with the shake, triggers and noise (not the springs)."""
    from ..anim.hierarchy import local_to_world

    local = engine.local_matrices(engine.state.time)
    world = local_to_world(engine.model.skeleton, local)
    note = "world before the spring chain bends it" if engine.state.spring.enabled else ""
    return local[0, joint], world[0, joint], note


@dataclass
class CrowdHost:
    """What the crowd window's panel and input (ui.crowd_panel) may use of it: its settings to edit,
    the camera to orbit, the figures to show and one callable (quit)."""

    view: CrowdView
    camera: Any  # viewer.render.camera.OrbitCamera
    stats: Any  # per-frame times (app.Stats)
    history: deque  # (pose ms, draw ms) of the last frames
    quit: Callable[[], None]
    title: str = ""  # "MODEL: N instances, V visible, F full detail"
    kernel: str = ""  # "numba kernel, T thread(s)"
    ui_scale: float = 1.0
