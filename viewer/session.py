"""The viewer session: what the window shows and does, without a window.

The model and its lifecycle (open, load a motion onto it, reload it turned, reset), the engine
with its clock and the compare engines, the camera and its framing, undo / redo, the session
saved on disk, and the panel's declared requests (ui.requests.Requests) carried out. The window
(viewer.app.App) keeps the GL context, the ImGui frame, drawing and capture, and listens to the
session for a new model (it makes the renderer). The split is the Khronos glTF-Sample-Viewer's
GltfState / GltfView and the three.js editor's Editor (+ commands) beside its Viewport: the tests
drive a session in process, and only what a window alone shows needs one.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ModelError
from .playback.controller import Clock
from .playback.engine import Engine, EngineError
from .playback.motion_layers import follow_camera
from .playback.schedule import play
from .playback.state import AnimState, MotionSettings, bind_preset_bone
from .render.camera import OrbitCamera
from .ui.notify import dismiss_errors, engine_warnings, model_warnings, notify
from .ui.requests import PanelMemory, Requests
from .ui.undo import History
from .view_state import ViewState

MAX_STEPS_PER_FRAME = 8  # after a stall, catch up at most this many animation steps
FRAME_POINTS = 4000  # vertices per primitive that F's pose bounds look at


@dataclass(frozen=True)
class SessionOptions:
    """What the command line asks of a session, read once (nothing writes the parsed arguments)."""

    up: str = "auto"  # --up: how models are loaded (the panel's combo reloads with another)
    units: str = "auto"
    keep: bool = True  # read and save the session file (off: --no-session)
    saved: dict | None = None  # the session read at start
    restore: bool = False  # restore its playback and camera too (no model was named)
    select: str | None = None  # --select JOINT

    @classmethod
    def from_args(cls, args) -> SessionOptions:
        return cls(up=getattr(args, "up", "auto") or "auto", units=getattr(args, "units", "auto") or "auto",
                   keep=not getattr(args, "no_session", False), saved=getattr(args, "session", None),
                   restore=bool(getattr(args, "restore_session", False)), select=getattr(args, "select", None))


class ViewerSession:
    """One model on show and everything done to it, as plain objects: ``model``, ``engine`` (its
    ``clock``, ``compare_engines``), ``view`` (ViewState), ``camera``, ``mem`` (panel memory),
    ``history`` (undo), ``bounds`` (the open clip's, framed at load).

    ``view`` is the ViewState to start from (default: a fresh one with the recent files), ``aspect(view)``
    the 3D view's width / height under that view's layout (the window's view right of the panel; a
    test's number) and ``window_size()`` the size saved with the session. ``closing`` callbacks run before
    a model is replaced, ``opened`` ones with the new model after.
    """

    def __init__(self, model, state: AnimState | None = None, options: SessionOptions = SessionOptions(),
                 view: ViewState | None = None, aspect: Callable[[ViewState], float] = lambda _view: 16 / 9,
                 window_size: Callable[[], tuple[int, int] | None] = lambda: None):
        from .ui.files import load_recent

        self.options, self.up = options, options.up
        self.aspect, self.window_size = aspect, window_size
        self.model = model
        self.view = view if view is not None else ViewState(recent_files=load_recent())
        self.remember(model.path)  # the model the command line named
        self.mem = PanelMemory()
        self.camera = OrbitCamera()
        self.history = History()
        self.shake_history: deque = deque(maxlen=600)
        self.closing: list[Callable[[], None]] = []
        self.opened: list[Callable[[object], None]] = []
        state = state if state is not None else AnimState()
        state.shake = bind_preset_bone(state.shake, model.skeleton)  # --shake PRESET: the rig's bone
        self._use(Engine(model, state))
        self.accumulator = 0.0
        self._warned: set[str] = set()  # the engine's warnings already shown as notices
        self._followed = None  # the hips where camera follow last saw them
        self._frame_model()
        if options.select:
            from .anim.masks import resolve_joint

            try:
                self.view.selected_joint = resolve_joint(model.skeleton, options.select)
            except KeyError as e:
                notify(self.view, "error", f"error: {e.args[0]}")

    def _use(self, engine: Engine) -> None:
        self.engine, self.clock, self.compare_engines = engine, Clock(engine), []

    def _frame_model(self) -> None:
        """A model just shown: its clip's bounds framed, nothing selected."""
        from .anim.bounds import animated_bounds

        self.bounds = animated_bounds(self.model, self.engine.current_clip())
        self.frame_camera()
        self.view.selected_joint = None

    # -- the session on disk (ui.session_file) ------------------------------------------------

    def restore(self, data: dict | None, full: bool) -> None:
        """Window preferences always; the model's playback, camera and selection when the
        session's model is the one open (`viewer` with no model named)."""
        from .ui import session_file as session
        from .ui.sections import restore as restore_sections

        if not data:
            return
        session.apply_view(self.view, data.get("view", {}))
        session.apply_memory(self.mem, data.get("panel", {}))
        restore_sections(data.get("sections"))
        if not full:
            return
        self._restore_motions(data.get("motions") or [])
        try:
            state = session.state_from_dict(data.get("state", {}))
            state.shake = bind_preset_bone(state.shake, self.model.skeleton)  # a session saved before binding
            engine = Engine(self.model, state)
            engine.validate()
        except (EngineError, ValueError, TypeError, KeyError) as e:
            print(f"warning: the saved session's animation does not fit {self.model.path.name} ({e})", flush=True)
        else:
            self._use(engine)
        self._restore_camera(data.get("camera") or {})
        names = list(self.model.skeleton.names)
        if data.get("selected") in names:
            self.view.selected_joint = names.index(data["selected"])

    def _restore_camera(self, cam: dict) -> None:
        c = self.camera
        try:
            c.yaw, c.pitch = float(cam["yaw"]), float(cam["pitch"])
            c.distance, c.target = float(cam["distance"]), np.array(cam["target"], float)[:3]
            c.near, c.far = c.distance * 0.01, c.distance * 20
        except (KeyError, TypeError, ValueError):
            pass

    def _restore_motions(self, specs: list) -> None:
        """The session's retargeted motions made again (playback.retarget_edit.replay) before its state plays them."""
        from .io import load
        from .playback.retarget_edit import replay

        for spec in specs:
            try:
                replay(self.model, load(Path(spec["path"])), spec)
            except (ModelError, EngineError, KeyError, TypeError, ValueError, StopIteration) as e:
                print(f"warning: the saved session's motion {spec.get('path') if isinstance(spec, dict) else spec} "
                      f"does not fit {self.model.path.name} ({e})", flush=True)

    def snapshot(self) -> dict:
        """The session as saved: model, state, view, camera, panel memory, window size, motions."""
        from .playback.retarget_edit import motion_specs
        from .ui import session_file as session

        c = self.camera
        camera = {"yaw": float(c.yaw), "pitch": float(c.pitch), "distance": float(c.distance),
                  "target": [float(x) for x in c.target]}
        return session.snapshot(str(self.model.path), self.engine.state, self.view, camera, self.mem,
                                self.model.skeleton.names, self.window_size(), motion_specs(self.model))

    def save(self) -> None:
        if self.options.keep:
            from .ui import session_file as session

            session.save(self.snapshot())

    def reset_defaults(self) -> None:
        """Everything back to how a fresh start shows this model (the recent files stay)."""
        self._use(Engine(self.model))
        self.view = ViewState(recent_files=self.view.recent_files)
        self.mem = PanelMemory()
        self.reset_camera()

    # -- the model -------------------------------------------------------------------------

    def open(self, path: str) -> bool:
        """Load a model in place of this one; a bad file leaves the current one with the error noticed."""
        from .io import load

        try:
            model = load(Path(path), up=self.up, units=self.options.units)
            if not model.meshes and not model.clips:
                raise ModelError(path, "nothing to show (no meshes, no animations)")
        except ModelError as e:
            notify(self.view, "error", f"error: {e}")
            print(f"error: {e}", flush=True)
            return False
        for hook in self.closing:
            hook()
        self._replace_model(model)
        dismiss_errors(self.view)
        model_warnings(self.view, model.path.name, model.warnings)
        self._warned = set()
        from .ui.motion_panel import forget_motion_path

        forget_motion_path()  # "load motion..." named a file for the last model
        self.remember(path)
        self.save()
        print(f"opened {path}", flush=True)
        return True

    def _replace_model(self, model) -> None:
        """The settings carry over; what names the old model's clips and joints does not."""
        # a graph names the old model's clips too
        state = dataclasses.replace(self.engine.state, actions=play(None), time=0.0, graph=None, params={})
        state.spring = dataclasses.replace(state.spring, chain=None, enabled=False)
        # root motion, foot lock and look-at were set for the last rig's motion: a fresh start here
        state.motion = dataclasses.replace(MotionSettings(), follow=state.motion.follow)
        state.shake = dataclasses.replace(state.shake, bone=None) if state.shake.type == "custom" \
            else bind_preset_bone(state.shake, model.skeleton)
        self.model = model
        engine = Engine(model, state)
        try:
            engine.validate()
        except EngineError:
            engine = Engine(model)
        self._use(engine)
        self._frame_model()
        self.history = History()  # the old model's steps name its clips and joints
        for hook in self.opened:
            hook(model)

    def reload_turned(self, up: str) -> None:
        """The panel's up axis: the model loaded again with this --up (and models opened after it)."""
        if up and up != self.up:
            self.up = up
            self.open(str(self.model.path))

    def remember(self, path) -> None:
        """File > Recent lists it, whether it came from the command line, the session or a dialog."""
        from .ui.files import remember

        self.view.recent_files = remember(self.view.recent_files, str(path))

    def load_motion(self, spec: str | None) -> None:
        """Retarget a clip of another file (FILE or FILE:CLIP) onto the model and play it; a bad file
        keeps the model as it was."""
        if not spec:
            return
        from .io import load
        from .playback.motion import add_motion

        path, _, clip = spec.rpartition(":") if ":" in spec and not Path(spec).exists() else (spec, "", "")
        try:
            source = load(Path(path))
            baked, bm = add_motion(self.model, source, clip or None)
        except (ModelError, EngineError) as e:
            notify(self.view, "error", f"error: {e}")
            print(f"error: {e}", flush=True)
            return
        self.model.source.setdefault("bone_maps", {})[baked.name] = (source, bm)
        self.engine.state.actions = play(baked.name)
        notify(self.view, "info", f"playing {baked.name} on {self.model.path.name}")

    # -- the camera --------------------------------------------------------------------------

    def frame_camera(self, bounds=None) -> None:
        """Aim at ``bounds`` (default: the whole clip's, as at load time) so that they fit the 3D view:
        the viewport between the panel, the menu bar and the timeline, not the whole window (a view
        narrower than the window's shape cut the figure off)."""
        self.camera.frame(*(self.bounds if bounds is None else bounds), aspect=self.aspect(self.view))

    def pose_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) of the drawn vertices (morphed, then skinned: anim.deform) in the pose now (F frames
        this: after a jump or root motion the character is where it is, not where the first clip was)."""
        from .anim.deform import Deformer

        pose = self.engine.evaluate(self.engine.state.time)  # the reference path: every node's world
        lo, hi = Deformer(self.model, pose).extents(FRAME_POINTS)
        return lo[0], hi[0]

    def reset_camera(self) -> None:
        self.camera.yaw, self.camera.pitch = 25.0, 12.0
        self.frame_camera()

    def look_from(self, side: str) -> None:
        """Front / back / right / left / top / bottom: the camera on that side, aimed as before."""
        from .ui.hud import VIEWS

        self.camera.yaw, self.camera.pitch = VIEWS[side]

    # -- playback ----------------------------------------------------------------------------

    def seek(self, t: float) -> None:
        """Jump the playback time; every view's springs restart."""
        self.clock.seek(t)
        for e in self.compare_engines:
            e.restart_springs()

    def step_key(self, direction: int) -> None:
        self.clock.step_key(direction)
        for e in self.compare_engines:
            e.restart_springs()

    def tick(self, frame_dt: float, one_step: bool = False) -> list:
        """The animation over one window frame in fixed steps (ViewState.fixed_dt; ``one_step``: exactly
        one, for deterministic runs), held in the loop range; the pose(s) to draw (three in compare mode).
        Then the engine's warnings as notices, the shake plot and the camera following the hips."""
        st, dt = self.engine.state, self.view.fixed_dt
        self.accumulator = min(self.accumulator + frame_dt, MAX_STEPS_PER_FRAME * dt)
        steps = 1 if one_step else int(self.accumulator / dt)
        self.accumulator -= 0.0 if one_step else steps * dt
        try:
            poses = self.advance(steps)
            if self.hold_loop_range():
                poses = self.advance(0)
        except EngineError as e:
            notify(self.view, "error", f"error: {e}")
            st.shake.bone = None
            try:
                poses = self.advance(0)
            except EngineError:  # not the shake's bone: the graph's (its own notice said why)
                st.graph, st.params = None, {}
                poses = self.advance(0)
        self._warned = engine_warnings(self.view, self.model.path.name, self.engine.warnings, self._warned)
        self._record_shake()
        self._followed = follow_camera(self.camera, self.engine, poses[0], self._followed)
        return poses

    def advance(self, steps: int) -> list:
        """Step the clock ``steps`` times; returns the pose(s) to draw (three in compare mode)."""
        engines = [self.engine]
        if self.view.compare:
            self.sync_compare_engines()
            engines = self.compare_engines
        poses = None
        for _ in range(max(steps, 0)):
            poses = self.clock.tick_all(self.view.fixed_dt, engines, draw_only=True)
        if poses is None:
            poses = self.clock.tick_all(0.0, engines, draw_only=True)
        return poses

    def sync_compare_engines(self) -> None:
        """Baked only | procedural only (over the rest pose) | both: same clock, same parameters.
        Each compare engine keeps its own springs (Engine.state is plain data: a new state keeps them)."""
        st = self.engine.state
        baked = dataclasses.replace(st, shake_enabled=False, triggers=[],
                                    noise=dataclasses.replace(st.noise, enabled=False),
                                    spring=dataclasses.replace(st.spring, enabled=False))
        procedural = dataclasses.replace(st, actions=[], graph=None)  # over the rest pose: no clips at all
        if len(self.compare_engines) != 3 or self.compare_engines[2] is not self.engine:
            self.compare_engines = [Engine(self.model, baked), Engine(self.model, procedural), self.engine]
        else:
            self.compare_engines[0].state, self.compare_engines[1].state = baked, procedural

    def hold_loop_range(self, edge: int = 0) -> bool:
        """Keep the clip time within the timeline's in / out (wrapping round it), or jump to its
        in (edge -1) / out (+1) edge; True when the time moved."""
        v, st = self.view, self.engine.state
        current = self.engine.mixer().current(st.time)
        if current is None:
            return False
        clip = current.clip
        lo, hi = v.loop_range if v.loop_range is not None and v.loop_clip == clip.name \
            else (clip.start, clip.duration)
        now = current.time_at(st.time)
        if edge:
            target = lo if edge < 0 else hi
        elif v.loop_range is None or v.loop_clip != clip.name or lo - 1e-6 <= now <= hi + 1e-6 or hi <= lo:
            return False
        else:
            target = lo + (now - lo) % (hi - lo)
        self.seek(st.time + (target - now) / (current.speed or 1.0))
        return True

    def _record_shake(self) -> None:
        from .anim.procedural import shake_factor

        st = self.engine.state
        sh = st.shake
        f = float(shake_factor(st.time, sh.speed, sh.amplitude)) * (1 - sh.fade) if st.shake_enabled else 0.0
        self.shake_history.append((st.time, f))

    # -- what the panel sees and asks ---------------------------------------------------------

    def host(self, **window):
        """What the panel and the input handling see (ui.host.Host); ``window`` adds the window's own
        parts (stats, curves, ui_scale, chords)."""
        from .ui.host import Host, inspect

        engine = self.engine
        return Host(model=self.model, view=self.view, state=engine.state,
                    current=lambda: engine.mixer().current(engine.state.time), seek=self.seek,
                    step_key=self.step_key, warnings=engine.warnings, route=engine.route, camera=self.camera,
                    shake_history=self.shake_history, up_axis=self.up, inspect=lambda joint: inspect(engine, joint),
                    graph=engine.graph, **window)

    def carry_out(self, requests: Requests) -> None:
        """The session's part of this frame's requests, in a fixed order (the window does the rest)."""
        if requests.reset_defaults:
            self.reset_defaults()
        if requests.range_edge:
            self.engine.state.playing = False
            self.hold_loop_range(requests.range_edge)
        if requests.frame_camera:
            self.frame_camera(self.pose_bounds())
        if requests.view_axis:
            self.look_from(requests.view_axis)
        if requests.undo or requests.redo:
            self.undo_redo(redo=requests.redo and not requests.undo)
        if requests.reset_camera:
            self.reset_camera()
        if requests.open_path:
            self.open(requests.open_path)
        self.load_motion(requests.load_motion)
        self.reload_turned(requests.up_axis)
        self._presets(requests)
        self._retarget_edits(requests)

    def after_frame(self, editing: bool) -> None:
        """Once the UI is done: an undo step if an edit ended; triggers long finished forgotten."""
        st = self.engine.state
        self.history.after_frame(st, self.view, editing)
        st.triggers = [x for x in st.triggers if x.start + x.duration > st.time - 1.0]

    def undo_redo(self, redo: bool = False) -> None:
        st = self.engine.state
        done = self.history.redo(st, self.view) if redo else self.history.undo(st, self.view)
        word = "redo" if redo else "undo"
        notify(self.view, "info", ("redone" if redo else "undone") if done else f"nothing to {word}")

    def _presets(self, requests: Requests) -> None:
        """Save / load the shake as JSON, rounded to 6 significant digits (0.3, not 0.30000001192092896)."""
        from .playback.state import load_shake, save_shake
        from .ui.presets import rounded_shake

        if requests.save_preset:
            path = Path(requests.save_preset).resolve()
            try:
                save_shake(rounded_shake(self.engine.state.shake), path)
                notify(self.view, "info", f"saved the shake preset to {path}")
            except OSError as e:
                notify(self.view, "error", f"error: cannot save {path}: {e.strerror or e}")
        if requests.load_preset:
            try:
                self.engine.state.shake = load_shake(requests.load_preset)
                self.engine.state.shake_enabled = True
                notify(self.view, "info", f"loaded the shake preset {Path(requests.load_preset).resolve()}")
            except ValueError as e:
                notify(self.view, "error", f"error: {e}")

    def _retarget_edits(self, requests: Requests) -> None:
        """The retarget workspace's Apply and Save map."""
        from .playback.retarget_edit import retarget_again, save_map

        if requests.retarget:
            name, overrides, offset, snap = requests.retarget
            try:
                retarget_again(self.model, name, overrides, offset, snap)
                self.engine.state.actions = play(name)
                notify(self.view, "info", f"retargeted {name} again")
            except (EngineError, KeyError, StopIteration) as e:
                notify(self.view, "error", f"error: retarget: {e}")
        if requests.save_bone_map:
            try:
                path = save_map(*requests.save_bone_map)
                notify(self.view, "info", f"saved the bone map to {path}")
            except OSError as e:
                notify(self.view, "error", f"error: cannot save the bone map: {e}")
