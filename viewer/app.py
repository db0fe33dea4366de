"""The interactive viewer: one frame loop, in ARCHITECTURE.md's order.

    input -> the clock (playback.controller.Clock, fixed steps) -> engine.evaluate
          (mixer, procedural, springs; the compiled kernel where it can)
          -> renderer (palettes to the GPU, draw) -> overlays and the ImGui panel -> swap

The animation advances in fixed steps (ViewState.fixed_dt) however fast the
frames come, so what you see at a given time is what `viewer pose` computes.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import time
from collections import deque
from pathlib import Path

import numpy as np

from .errors import ModelError
from .playback.controller import Clock
from .playback.engine import Engine, EngineError
from .playback.motion_layers import follow_camera
from .playback.schedule import play
from .playback.state import MotionSettings, bind_preset_bone
from .ui.notify import dismiss_errors, engine_warnings, model_warnings, notify
from .ui.pacing import Pacing
from .view_state import ViewState

MAX_STEPS_PER_FRAME = 8  # after a stall, catch up at most this many animation steps


def read_session(args) -> None:
    """args.session (the saved session or None), and args.model from it when none is named
    (then args.restore_session: the window restores its playback and camera too)."""
    import sys

    from .ui.session import last_model, load

    args.session, args.restore_session = None, False
    if getattr(args, "no_session", False):
        return
    args.session, warning = load()
    if warning:
        print(warning, file=sys.stderr)
    if args.model is None and last_model(args.session):
        args.model, args.restore_session = last_model(args.session), True


def window_size(args) -> str:
    """The window's --size, else the size the last session's window had, else 1280x720."""
    from .ui.session import window_size as session_size

    return args.size or session_size(getattr(args, "session", None)) or "1280x720"


def ui_scale(window) -> float:
    """How much bigger the panel draws: $VIEWER_UI_SCALE if set, else the monitor's content scale
    where window and framebuffer pixels are the same (X11, Windows); on macOS the backend scales."""
    import os

    try:
        forced = float(os.environ.get("VIEWER_UI_SCALE", "0"))
    except ValueError:
        forced = 0.0
    if forced > 0:
        return min(max(forced, 0.5), 4.0)
    same = window.framebuffer_size()[0] == window.size()[0]
    return max(1.0, window.content_scale()) if same else 1.0


SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "software")


STILL_FRAMES = 2  # frames the same as the one before them, then still_msaa draws the next, shown from then on


def scene_key(poses, viewports, camera, options, size, background) -> bytes:
    """A digest of everything the scene's pixels depend on: the poses (world matrices, palettes,
    morph weights), the views, the camera and the render options."""
    h = hashlib.blake2b(digest_size=16)
    for pose in poses:
        h.update(np.ascontiguousarray(pose.world).tobytes())
        for pal in pose.palettes:
            h.update(np.ascontiguousarray(pal).tobytes())
        if pose.morph_weights is not None:
            h.update(np.ascontiguousarray(pose.morph_weights).tobytes())
    h.update(repr((viewports, size, background, options)).encode())
    h.update(np.ascontiguousarray(camera.view_projection(1.0), np.float64).tobytes())
    return h.digest()


def default_msaa(renderer: str) -> int:
    """4x as `shot` on a GPU; off on a software rasterizer, where 4x costs a moving frame 10-20 ms
    at 1280x720 (still frames get ViewState.still_msaa; the View panel and --msaa turn it on for
    every frame)."""
    return 0 if any(s in renderer.lower() for s in SOFTWARE_RENDERERS) else 4


@dataclasses.dataclass
class Stats:
    fps: float = 0.0
    frame_ms: float = 0.0
    pose_ms: float = 0.0
    draw_ms: float = 0.0
    ui_ms: float = 0.0

    def smooth(self, name: str, value: float, k: float = 0.1):
        setattr(self, name, getattr(self, name) * (1 - k) + value * k)


class App:
    scene_target = None  # render.screen.SceneTarget, made on the first frame
    playblast = None  # render.playblast.Playblast while one records

    def __init__(self, model, state, args):
        from .render.camera import OrbitCamera
        from .render.window import Window
        from .ui import layout
        from .ui.backend import ImGuiLayer
        from .ui.file_browser import FileBrowser
        from .ui.files import load_recent
        from .ui.panel import PanelMemory
        from .ui.plots import CurveCache
        from .ui.timeline import TimelineView
        from .ui.undo import History

        self.args = args
        self.up_axis = getattr(args, "up", "auto")
        self.model = model
        self.view = ViewState(recent_files=load_recent())
        self._remember(model.path)  # the model the command line named
        self.window = Window(f"viewer - {model.path.name}", args.window_size)
        self.ctx = self.window.ctx  # handed to the renderer; the app itself makes no GL calls
        self.ui_scale = ui_scale(self.window)
        self._drops: list[str] = []
        self.window.on_drop(self._drops.extend)
        self._chords: list[tuple[str, bool, bool, bool]] = []  # this frame's key presses (ui.host.Host.chords)
        self.pacing = Pacing()  # paused and still: wait for events (ui.pacing)
        self.window.on_key(lambda *press: (self._chords.append(press), self.pacing.input()))  # before ImGui's
        self.window.on_input(self.pacing.input)  # backend: it chains to these
        self.ui = ImGuiLayer(self.window.address, self.ui_scale)
        self.view.menu_height = 19.0 * self.ui_scale  # measured from the first frame on
        self.view.msaa = default_msaa(self.ctx.info.get("GL_RENDERER", ""))
        layout.enable(bool(args.layout_dump))
        self.mem = PanelMemory()
        self.curves = CurveCache()
        self.stats = Stats()
        self.shake_history: deque = deque(maxlen=600)
        self.camera = OrbitCamera()
        state.shake = bind_preset_bone(state.shake, model.skeleton)  # --shake PRESET: the rig's bone
        self.engine = Engine(model, state)
        self.clock = Clock(self.engine)
        self.compare_engines: list[Engine] = []
        self._setup_model(model)
        if getattr(args, "select", None):
            from .anim.masks import resolve_joint

            try:
                self.view.selected_joint = resolve_joint(model.skeleton, args.select)
            except KeyError as e:
                notify(self.view, "error", f"error: {e.args[0]}")
        self.frame_index = 0
        self.screenshots = 0
        self.dialog = None
        self.browser = FileBrowser()
        self.timeline = TimelineView()
        self.history = History()
        self._scene_key, self._still = None, 0  # what the last frame drew, and for how many frames
        self._warned: set[str] = set()  # the engine's warnings already shown as notices
        self.accumulator = 0.0
        self._restore_session(getattr(args, "session", None), getattr(args, "restore_session", False))
        self._view_from_args(args)

    def _view_from_args(self, args):
        """What the command line asks for wins over the saved session."""
        if args.skinning:
            self.view.skinning = args.skinning
        for flag in ("skeleton", "compare", "heat_map"):
            if getattr(args, flag, False):
                setattr(self.view, flag, True)
        if getattr(args, "no_panel", False):
            self.view.show_panel = False
        for name in ("look", "tone_map", "exposure", "msaa", "still_msaa"):  # the render look, as in shot
            if getattr(args, name, None) is not None:
                setattr(self.view, name, getattr(args, name))

    # -- the session (ui.session) -------------------------------------------------------

    def _restore_session(self, data: dict | None, full: bool):
        """Window preferences always; the model's playback, camera and selection when the
        session's model is the one open (`viewer` with no model named)."""
        from .ui import session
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
            self.engine, self.clock = engine, Clock(engine)
        cam = data.get("camera") or {}
        try:
            self.camera.yaw, self.camera.pitch = float(cam["yaw"]), float(cam["pitch"])
            self.camera.distance, self.camera.target = float(cam["distance"]), np.array(cam["target"], float)[:3]
            self.camera.near, self.camera.far = self.camera.distance * 0.01, self.camera.distance * 20
        except (KeyError, TypeError, ValueError):
            pass
        names = list(self.model.skeleton.names)
        if data.get("selected") in names:
            self.view.selected_joint = names.index(data["selected"])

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

    def session(self) -> dict:
        from .playback.retarget_edit import motion_specs
        from .ui import session

        c = self.camera
        camera = {"yaw": float(c.yaw), "pitch": float(c.pitch), "distance": float(c.distance),
                  "target": [float(x) for x in c.target]}
        return session.snapshot(str(self.model.path), self.engine.state, self.view, camera, self.mem,
                                self.model.skeleton.names, self.window.size(), motion_specs(self.model))

    def save_session(self):
        if getattr(self.args, "no_session", False):
            return
        from .ui import session

        session.save(self.session())

    def reset_defaults(self):
        """Everything back to how a fresh start shows this model (the recent files stay)."""
        from .ui.panel import PanelMemory

        self.engine = Engine(self.model)
        self.clock = Clock(self.engine)
        self.compare_engines = []
        self.view = ViewState(recent_files=self.view.recent_files)
        self.mem = PanelMemory()
        self.reset_camera()

    # -- model ---------------------------------------------------------------------

    def _setup_model(self, model):
        from .anim.bounds import animated_bounds
        from .render.renderer import ModelRenderer

        self.renderer = ModelRenderer(self.ctx, model)
        if self.scene_target is not None:  # its image is of the old model
            self.scene_target.forget()
        self.bounds = animated_bounds(model, self.engine.current_clip())
        self.frame_camera()
        self.view.selected_joint = None
        self.window.set_title(f"viewer - {model.path.name}")

    def open(self, path: str):
        """Load a model; a bad file leaves the current one on screen with the error in the panel."""
        from .io import load

        try:
            model = load(Path(path), up=getattr(self.args, "up", "auto"), units=getattr(self.args, "units", "auto"))
            if not model.meshes and not model.clips:
                raise ModelError(path, "nothing to show (no meshes, no animations)")
        except ModelError as e:
            notify(self.view, "error", f"error: {e}")
            print(f"error: {e}", flush=True)
            return
        self._step_playblast(cancel=True)  # it draws the old model with the renderer released below
        old = self.renderer
        # the settings carry over; what names the old model's clips and joints does not
        state = dataclasses.replace(self.engine.state, actions=play(None), time=0.0)
        state.spring = dataclasses.replace(state.spring, chain=None, enabled=False)
        # root motion, foot lock and look-at were set for the last rig's motion: a fresh start here
        state.motion = dataclasses.replace(MotionSettings(), follow=state.motion.follow)
        state.shake = dataclasses.replace(state.shake, bone=None) if state.shake.type == "custom" \
            else bind_preset_bone(state.shake, model.skeleton)
        self.model = model
        self.engine = Engine(model, state)
        try:
            self.engine.validate()
        except EngineError:
            self.engine = Engine(model)
        self.clock = Clock(self.engine)
        self.compare_engines = []
        self._setup_model(model)
        self.history = type(self.history)()  # the old model's steps name its clips and joints
        old.release()
        dismiss_errors(self.view)
        model_warnings(self.view, model.path.name, model.warnings)
        self._warned = set()
        from .ui.motion_panel import forget_motion_path

        forget_motion_path()  # "load motion..." named a file for the last model
        self._remember(path)
        self.save_session()
        print(f"opened {path}", flush=True)

    def _remember(self, path) -> None:
        """File > Recent lists it, whether it came from the command line, the session or a dialog."""
        from .ui.files import remember

        self.view.recent_files = remember(self.view.recent_files, str(path))

    def load_motion(self, spec: str | None) -> None:
        """Retarget a clip of another file onto the open model and play it; a bad file keeps the model."""
        if not spec:
            return
        from .io import load
        from .playback import schedule
        from .playback.motion import add_motion
        from .playback.state import EngineError

        path, _, clip = spec.rpartition(":") if ":" in spec and not Path(spec).exists() else (spec, "", "")
        try:
            source = load(Path(path))
            baked, bm = add_motion(self.model, source, clip or None)
        except (ModelError, EngineError) as e:
            notify(self.view, "error", f"error: {e}")
            print(f"error: {e}", flush=True)
            return
        self.model.source.setdefault("bone_maps", {})[baked.name] = (source, bm)
        self.engine.state.actions = schedule.play(baked.name)
        notify(self.view, "info", f"playing {baked.name} on {self.model.path.name}")

    def frame_camera(self, bounds=None):
        """Aim at ``bounds`` (default: the whole clip's, as at load time) so that they fit the 3D view:
        the viewport between the panel, the menu bar and the timeline, not the whole window (a view
        narrower than the window's shape cut the figure off)."""
        _, _, w, h = self.viewports(1)[0]
        self.camera.frame(*(self.bounds if bounds is None else bounds), aspect=max(w, 1) / max(h, 1))

    def pose_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) of the drawn vertices (morphed, then skinned) in the pose now (F frames this: after a
        jump or root motion the character is where it is, not where the first clip was)."""
        from .anim.deform import Deformer

        pose = self.engine.evaluate(self.engine.state.time)  # the reference path: every node's world
        lo, hi = Deformer(self.model, pose).extents(4000)
        return lo[0], hi[0]

    def reset_camera(self):
        self.camera.yaw, self.camera.pitch = 25.0, 12.0
        self.frame_camera()

    def seek(self, t: float):
        """Jump the playback time; every view's springs restart."""
        self.clock.seek(t)
        for e in self.compare_engines:
            e.restart_springs()

    def step_key(self, direction: int):
        self.clock.step_key(direction)
        for e in self.compare_engines:
            e.restart_springs()

    def host(self):
        """What the panel and the input handling see of the app (ui.host.Host)."""
        from .ui.host import Host, inspect

        engine = self.engine
        return Host(model=self.model, view=self.view, state=engine.state,
                    current=lambda: engine.mixer().current(engine.state.time), seek=self.seek,
                    step_key=self.step_key, warnings=engine.warnings, path=engine.path, camera=self.camera,
                    stats=self.stats, shake_history=self.shake_history, curves=self.curves, ui_scale=self.ui_scale,
                    up_axis=self.up_axis, inspect=lambda joint: inspect(engine, joint), chords=list(self._chords))

    # -- the loop ------------------------------------------------------------------

    def run(self) -> int:
        last = time.perf_counter()
        times = []
        try:
            while not self.window.should_close():
                last += self._pace()  # an idle wait is not animation time
                now = time.perf_counter()
                frame_dt, last = now - last, now
                self.frame(frame_dt)
                times.append(time.perf_counter() - now)
                if self.args.frames and self.frame_index >= self.args.frames:
                    break
        finally:
            self.shutdown()
        if self.args.frames and len(times) > 10:
            ms = np.array(times[10:]) * 1e3  # past the first frames' shader compiles
            s = self.stats
            print(f"{len(ms)} frames: {np.median(ms):.2f} ms median per frame "
                  f"(pose {s.pose_ms:.2f}, scene {s.draw_ms:.2f}, panel {s.ui_ms:.2f} ms), "
                  f"panel {'on' if self.view.show_panel else 'off'}", flush=True)
        return 0

    def frame(self, frame_dt: float):
        from .ui.controls import handle_input
        from .ui.panel import Actions, draw_menu, draw_panel

        self.window.poll()
        start = time.perf_counter()
        for path in self._drops:
            self.open(path)
        self._drops.clear()
        # fixed-step animation clock
        st = self.engine.state
        self.accumulator = min(self.accumulator + frame_dt, MAX_STEPS_PER_FRAME * self.view.fixed_dt)
        steps = int(self.accumulator / self.view.fixed_dt) if not self.args.fixed_frames else 1
        self.accumulator -= steps * self.view.fixed_dt if not self.args.fixed_frames else 0.0
        t0 = time.perf_counter()
        try:
            poses = self._advance(steps)
            if self._hold_loop_range():
                poses = self._advance(0)
        except EngineError as e:
            notify(self.view, "error", f"error: {e}")
            st.shake.bone = None
            poses = self._advance(0)
        t1 = time.perf_counter()
        self._after_advance(poses)
        self._draw_scene(poses)
        t2 = time.perf_counter()
        self.ui.new_frame()
        actions = Actions()
        host = self.host()
        handle_input(host, actions)
        self._chords.clear()
        draw_menu(host, actions)
        self._timeline(host)
        draw_panel(host, actions, self.mem)
        actions.open_path = self.browser.draw(self.view.recent_files, self.ui_scale) or actions.open_path
        self._overlays()
        self._extras(host, actions)
        editing = self._editing()
        self.ui.render()
        t3 = time.perf_counter()
        self._handle(actions)
        self.history.after_frame(self.engine.state, self.view, editing)
        if actions.screenshot or self.args.record:
            self._capture(actions.screenshot)
        if self.args.layout_dump:
            from .ui import layout

            layout.show("frames drawn", self.frame_index)
            layout.dump(self.args.layout_dump, self.session())
        self.window.swap()
        self.frame_index += 1
        self.pacing.after_frame(self._is_still())
        s = self.stats
        s.smooth("pose_ms", (t1 - t0) * 1e3)
        s.smooth("draw_ms", (t2 - t1) * 1e3)
        s.smooth("ui_ms", (t3 - t2) * 1e3)
        s.smooth("frame_ms", (time.perf_counter() - start) * 1e3)
        if frame_dt > 0:
            s.smooth("fps", 1.0 / frame_dt)

    def _is_still(self) -> bool:
        """This frame changed nothing: paused, the scene shown again (its 4x image drawn), nothing recording."""
        return not self.engine.state.playing and self.playblast is None and self._still > STILL_FRAMES

    def _pace(self) -> float:
        """Wait for an event while still (ui.pacing), not in scripted runs (--frames, --record); the seconds waited."""
        args = self.args
        wait = 0.0 if getattr(args, "frames", 0) or getattr(args, "fixed_frames", False) or \
            getattr(args, "record", None) else self.pacing.wait_s()
        if wait <= 0:
            return 0.0
        start = time.perf_counter()
        self.window.wait(wait)
        return time.perf_counter() - start

    def _after_advance(self, poses):
        """What follows the pose: the engine's warnings as notices, the shake plot, the camera
        following the hips, a playblast's frame (before the scene: it draws into its own target)."""
        self._warned = engine_warnings(self.view, self.model.path.name, self.engine.warnings, self._warned)
        self._record_shake()
        self._followed = follow_camera(self.camera, self.engine, poses[0], getattr(self, "_followed", None))
        self._step_playblast()

    def _editing(self) -> bool:
        from .ui.controls import editing

        return editing()

    def _extras(self, host, actions):
        """The view gizmo, the HUD (panel hidden) and the shortcut help."""
        from .ui.hud import draw_gizmo, draw_help, draw_hud

        x0, y0, x1, y1 = self.scene_window_rect()
        r = 30.0 * self.ui_scale
        picked = draw_gizmo(self.camera.view(), (x1 - r * 1.6, y1 - r * 1.6), r)
        actions.view_axis = picked or actions.view_axis
        if not self.view.show_panel:
            draw_hud(host, x0, y0)
        if actions.help:
            self.view.show_help = not self.view.show_help
            actions.help = False
        self.view.show_help = draw_help(self.view.show_help)

    def look_from(self, side: str):
        """Front / back / right / left / top / bottom: the camera on that side, aimed as before."""
        from .ui.hud import VIEWS

        self.camera.yaw, self.camera.pitch = VIEWS[side]

    def _hold_loop_range(self, edge: int = 0) -> bool:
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

    def _timeline(self, host):
        from .ui.timeline import draw_timeline

        if not self.view.show_timeline:
            return
        w, h = self.window.size()
        top = self.view.menu_height
        self.view.timeline_height = draw_timeline(host, self.timeline, (0.0, top, float(w), h - top), self.ui_scale)

    def _advance(self, steps: int):
        """Step the clock `steps` times; returns the pose(s) to draw (three in compare mode)."""
        engines = [self.engine]
        if self.view.compare:
            self._sync_compare_engines()
            engines = self.compare_engines
        poses = None
        for _ in range(max(steps, 0)):
            poses = self.clock.tick_all(self.view.fixed_dt, engines, draw_only=True)
        if poses is None:
            poses = self.clock.tick_all(0.0, engines, draw_only=True)
        return poses

    def _sync_compare_engines(self):
        """Baked only | procedural only (over the rest pose) | both: same clock, same parameters."""
        st = self.engine.state
        baked = dataclasses.replace(st, shake_enabled=False, triggers=[],
                                    noise=dataclasses.replace(st.noise, enabled=False),
                                    spring=dataclasses.replace(st.spring, enabled=False))
        procedural = dataclasses.replace(st, actions=[])
        if len(self.compare_engines) != 3 or self.compare_engines[2] is not self.engine:
            self.compare_engines = [Engine(self.model, baked), Engine(self.model, procedural), self.engine]
        else:
            for e, s in zip(self.compare_engines[:2], (baked, procedural), strict=True):
                spring, chain_key = e._spring, e._spring_key
                e.state = s
                e._spring, e._spring_key = spring, chain_key

    def _record_shake(self):
        from .anim.procedural import shake_factor

        st = self.engine.state
        sh = st.shake
        f = float(shake_factor(st.time, sh.speed, sh.amplitude)) * (1 - sh.fade) if st.shake_enabled else 0.0
        self.shake_history.append((st.time, f))

    def _options(self):
        from .render.renderer import RenderOptions

        v = self.view
        return RenderOptions(skinning=v.skinning, max_influences=v.max_influences, cpu_skinning=v.cpu_skinning,
                             skeleton=v.skeleton, grid=v.grid, background=v.background, wireframe=v.wireframe,
                             heat_joint=v.selected_joint if v.heat_map else None, look=v.look,
                             tone_map=v.tone_map, exposure=v.exposure)

    def viewports(self, n: int) -> list[tuple[int, int, int, int]]:
        """GL viewports (x, y, w, h) in framebuffer pixels: right of the panel, between the menu
        bar and the timeline (their sizes as the last frame laid them out)."""
        fw, fh = self.window.framebuffer_size()
        k = fw / max(self.window.size()[0], 1)  # window -> framebuffer pixels
        v = self.view
        x0 = int(v.panel_width * k) if v.show_panel else 0
        bottom = int(v.timeline_height * k) if v.show_timeline else 0
        top = int(v.menu_height * k)
        width, height = max(fw - x0, 1), max(fh - top - bottom, 1)
        return [(x0 + (width * i) // n, bottom, width // n, height) for i in range(n)]

    def _draw_scene(self, poses):
        from .render.screen import SceneTarget, draw_views

        viewports = self.viewports(len(poses))
        camera = self._camera_for(viewports[0][2] / max(viewports[0][3], 1)) if len(poses) > 1 else self.camera
        if self.view.bind_pose:
            poses = [self._bind_pose(p) for p in poses]
        if self.scene_target is None:
            self.scene_target = SceneTarget(self.ctx)
        size = self.window.framebuffer_size()
        options = self._options()
        self._view_proj = [(camera.view_projection(vp[2] / max(vp[3], 1)), vp, pose)
                           for pose, vp in zip(poses, viewports, strict=True)]
        key = scene_key(poses, viewports, camera, options, size, self.view.background)
        self._still = self._still + 1 if key == self._scene_key else 0
        self._scene_key = key
        if self.scene_target.present(key):  # nothing changed: the last (anti-aliased) image again
            return
        samples = self._scene_samples()
        target = self.scene_target.get(size, samples) if samples is not None else None
        draw_views(self.ctx, self.renderer, size, poses, viewports, camera, options, self.bounds,
                   self.view.background, target, self.scene_target.screen)
        self.scene_target.shown = key if target is not None else None

    def _scene_samples(self) -> int | None:
        """MSAA samples for this frame, None to draw straight onto the window: the View setting, or,
        where it is off (the default on a software rasteriser, where 4x costs a moving frame 10-20
        ms), still_msaa once the scene has stayed the same for STILL_FRAMES frames. Frames drawn
        through the target are kept and shown again while the scene stays as it is."""
        v = self.view
        if v.msaa > 1:
            return v.msaa
        return max(v.still_msaa, 0) if self._still >= STILL_FRAMES else None

    def _camera_for(self, aspect: float):
        """The user's camera, backed off so the model still fits a narrower (compare) viewport."""
        from .render.camera import OrbitCamera

        _, _, w, h = self.viewports(1)[0]  # the one view frame_camera fits
        wide = OrbitCamera(fov_y=self.camera.fov_y).frame(*self.bounds, aspect=max(w, 1) / max(h, 1)).distance
        narrow = OrbitCamera(fov_y=self.camera.fov_y).frame(*self.bounds, aspect=aspect).distance
        cam = dataclasses.replace(self.camera, target=self.camera.target.copy())
        cam.distance *= narrow / wide
        cam.near, cam.far = cam.distance * 0.01, cam.distance * 20
        return cam

    def _bind_pose(self, pose):
        """The mesh as authored: identity palettes; the skeleton where the inverse binds put it."""
        from .anim.pose import Pose

        world = pose.world.copy()
        for s in self.model.skins:
            world[0, s.joints] = np.linalg.inv(s.inverse_bind)
        pal = [np.broadcast_to(np.eye(4, dtype=np.float32), p.shape).copy() for p in pose.palettes]
        return Pose(local=pose.local, world=world, palettes=pal)

    def scene_window_rect(self) -> tuple[float, float, float, float]:
        """The 3D view (x0, y0, x1, y1) in window pixels, below the menu bar."""
        fh = self.window.framebuffer_size()[1]
        scale = self.window.size()[0] / max(self.window.framebuffer_size()[0], 1)
        (x0, y0, _, h0), (x1, _, w1, _) = self._view_proj[0][1], self._view_proj[-1][1]
        return x0 * scale, (fh - y0 - h0) * scale, (x1 + w1) * scale, (fh - y0) * scale

    def _overlays(self):
        from .ui import layout, overlay
        from .ui.controls import clicked
        from .ui.motion_panel import look_target_handle
        from .ui.notify import draw_notices as notify_draw

        fw, fh = self.window.framebuffer_size()
        scale = self.window.size()[0] / max(fw, 1)  # framebuffer -> window (imgui) pixels
        labels = ["baked animation", "procedural shake only", "both"] if self.view.compare else []
        sx0, sy0, sx1, sy1 = self.scene_window_rect()
        layout.put("scene", (sx0, sy0), (sx1, sy1))
        notify_draw(self.view, sx1, sy0, self.ui_scale)
        if self.view.heat_map and self.view.selected_joint is None:
            overlay.label("heat map: select a bone (click a joint, or under Bones)", sx0 + 10, sy0 + 8)
        elif self.view.heat_map:
            from .ui.heat_legend import draw_heat_legend

            draw_heat_legend(self.model.skeleton.names[self.view.selected_joint], sx0 + 10, sy0 + 8, self.ui_scale)
        for k, (view_proj, vp, pose) in enumerate(self._view_proj):
            x, y, w, h = vp
            window_vp = (x * scale, (fh - y - h) * scale, w * scale, h * scale)
            if labels:
                overlay.label(labels[k], window_vp[0] + 10, window_vp[1] + 28)
            if k == 0:  # the look-at target, dragged in the first view; the motion path and ghosts
                look_target_handle(self.engine.state, view_proj, window_vp)
                self._motion_path(view_proj, window_vp, pose.world[0])
            if self.view.skeleton and self.view.joint_names:
                joints = self.renderer.bone_pairs.reshape(-1) if len(self.renderer.bone_pairs) \
                    else np.arange(self.model.skeleton.joint_count)
                world = pose.world
                hovered = overlay.joint_hover(self.model.skeleton.names, world[0], np.unique(joints), view_proj,
                                              window_vp)
                if hovered is not None and clicked():
                    self.view.selected_joint = hovered
            if self.view.selected_joint is not None:
                shown = overlay.highlight_joint(self.model.skeleton, pose.world[0], self.view.selected_joint,
                                                view_proj, window_vp)
                layout.show("highlight", shown)

    def _motion_path(self, view_proj, window_vp, world):
        """The motion path and ghosts; the retarget workspace's source beside the character."""
        from .ui.motion_paths import draw_in_view
        from .ui.retarget_workspace import draw_source, showing

        current = self.engine.mixer().current(self.engine.state.time)
        if current is None:
            return
        now = current.time_at(self.engine.state.time)
        draw_in_view(self.model, current.clip, now, self.view, view_proj, window_vp)
        shown = showing(self.model)
        if shown is not None and shown[0] == current.clip.name:
            draw_source(self.model, now, world, view_proj, window_vp)

    def _retarget_edits(self, actions):
        """The retarget workspace's Apply and Save map."""
        from .playback.retarget_edit import retarget_again, save_map

        if actions.retarget:
            name, overrides, offset, snap = actions.retarget
            try:
                retarget_again(self.model, name, overrides, offset, snap)
                self.engine.state.actions = play(name)
                notify(self.view, "info", f"retargeted {name} again")
            except (EngineError, KeyError, StopIteration) as e:
                notify(self.view, "error", f"error: retarget: {e}")
        if actions.save_bone_map:
            try:
                path = save_map(*actions.save_bone_map)
                notify(self.view, "info", f"saved the bone map to {path}")
            except OSError as e:
                notify(self.view, "error", f"error: cannot save the bone map: {e}")

    # -- input and actions ---------------------------------------------------------------

    def _handle(self, actions):
        if actions.quit:
            self.window.close()
        if actions.reset_defaults:
            self.reset_defaults()
        if actions.range_edge:
            self.engine.state.playing = False
            self._hold_loop_range(actions.range_edge)
        if actions.frame_camera:
            self.frame_camera(self.pose_bounds())
        if actions.view_axis:
            self.look_from(actions.view_axis)
        if actions.undo or actions.redo:
            st = self.engine.state
            done = self.history.undo(st, self.view) if actions.undo else self.history.redo(st, self.view)
            notify(self.view, "info", ("undone" if actions.undo else "redone") if done else "nothing to "
                   + ("undo" if actions.undo else "redo"))
        if actions.reset_camera:
            self.reset_camera()
        if actions.open_path:
            self.open(actions.open_path)
        self.load_motion(getattr(actions, "load_motion", None))  # the panel's "load motion..."
        if actions.up_axis and actions.up_axis != self.up_axis:  # the panel's --up: reload turned
            self.args.up = self.up_axis = actions.up_axis
            self.open(str(self.model.path))
        self._open_dialog(actions)
        if self.dialog is not None:
            done, path = self.dialog.poll()
            if done:
                self.dialog = None
                if path:
                    self.open(path)
        self._presets(actions)
        self._retarget_edits(actions)
        if actions.playblast:
            self._start_playblast(actions.playblast)
        if actions.stop_playblast:
            self._step_playblast(cancel=True)
        # forget triggers long finished
        t = self.engine.state.time
        self.engine.state.triggers = [x for x in self.engine.state.triggers if x.start + x.duration > t - 1.0]

    def _start_playblast(self, path: str):
        """Record the view over the playing clip at its rate (ui.playblast, render.playblast)."""
        from .render.playblast import FrameWriter, Playblast
        from .ui.playblast import frame_times, kind_of

        st = self.engine.state
        timed = frame_times(st, self.view, self.engine.mixer().current(st.time), kind_of(path))
        if timed is None or self.playblast is not None:
            return
        (times, rate), (_, _, w, h) = timed, self.viewports(1)[0]
        # the camera and the state copied as they are now: orbiting, edits or camera follow mid-recording
        # change the window, not the frames
        scene = (self.renderer, copy.deepcopy(self.camera), self._options(), self.bounds, self.view.background)
        frozen = Engine(self.model, copy.deepcopy(st))
        try:
            writer = FrameWriter(Path(path), kind_of(path), rate, (w, h))
        except OSError as e:
            notify(self.view, "error", f"error: playblast: {e}")
            return
        self.playblast = Playblast(self.ctx, (w, h), times, lambda t: [frozen.evaluate(t)], scene, writer)
        self._playblast_resume, st.playing = (st.playing, st.time), False

    def _step_playblast(self, cancel: bool = False):
        """One frame of the playblast; when it ends (written, cancelled, failed) its notice and the clock back."""
        if self.playblast is None:
            return
        message = self.playblast.advance(cancel)
        self.view.playblast_progress = None if message else self.playblast.progress
        if message:
            self.playblast = None
            self.engine.state.playing, self.engine.state.time = self._playblast_resume
            notify(self.view, "error" if message.startswith("error") else "info", message)
            print(message, flush=True)

    def _presets(self, actions):
        """Save / load the shake as JSON, rounded to 6 significant digits (0.3, not 0.30000001192092896)."""
        from .playback.state import load_shake, save_shake
        from .ui.presets import rounded_shake

        if actions.save_preset:
            path = Path(actions.save_preset).resolve()
            try:
                save_shake(rounded_shake(self.engine.state.shake), path)
                notify(self.view, "info", f"saved the shake preset to {path}")
            except OSError as e:
                notify(self.view, "error", f"error: cannot save {path}: {e.strerror or e}")
        if actions.load_preset:
            try:
                self.engine.state.shake = load_shake(actions.load_preset)
                self.engine.state.shake_enabled = True
                notify(self.view, "info", f"loaded the shake preset {Path(actions.load_preset).resolve()}")
            except ValueError as e:
                notify(self.view, "error", f"error: {e}")

    def _open_dialog(self, actions):
        """The desktop's own dialog where there is one, the in-window browser otherwise."""
        from .ui.files import OpenDialog, native_dialog_available

        if actions.open_dialog and self.dialog is None and native_dialog_available():
            try:
                self.dialog = OpenDialog(str(self.model.path.parent))
                return
            except Exception as e:  # noqa: BLE001  (whatever the helper tool did: fall back)
                print(f"warning: the native file dialog failed ({e}); using the in-window browser", flush=True)
        if actions.open_dialog or actions.open_browser:
            self.browser.open(self.model.path.parent)

    def _capture(self, screenshot: bool):
        from PIL import Image

        img = Image.fromarray(self.window.read_rgb())
        if screenshot:
            folder = Path(self.args.screenshot_dir)
            folder.mkdir(parents=True, exist_ok=True)
            self.screenshots += 1
            path = folder / f"viewer_{time.strftime('%Y%m%d_%H%M%S')}_{self.screenshots:03d}.png"
            tmp = path.with_name(path.name + ".part")
            img.save(tmp, format="PNG")
            tmp.replace(path)  # whole or not at all: a watcher never reads half a PNG
            print(f"screenshot {path}", flush=True)
        if self.args.record:
            folder = Path(self.args.record)
            folder.mkdir(parents=True, exist_ok=True)
            img.save(folder / f"frame_{self.frame_index:05d}.png", compress_level=1)

    def shutdown(self):
        self._step_playblast(cancel=True)  # closed mid-recording: its temporary frames and ffmpeg go
        self.save_session()
        if self.scene_target is not None:
            self.scene_target.release()
        self.renderer.release()
        self.ui.shutdown()
        self.window.destroy()
