"""The interactive viewer: one frame loop, in ARCHITECTURE.md's order.

    input -> the clock (playback.controller.Clock, fixed steps) -> engine.evaluate
          (mixer, procedural, springs; the compiled kernel where it can)
          -> renderer (palettes to the GPU, draw) -> overlays and the ImGui panel -> swap

The animation advances in fixed steps (ViewState.fixed_dt) however fast the
frames come, so what you see at a given time is what `viewer pose` computes.
"""

from __future__ import annotations

import dataclasses
import time
from collections import deque
from pathlib import Path

import numpy as np

from .errors import ModelError
from .playback.controller import Clock
from .playback.engine import Engine, EngineError
from .playback.motion_layers import follow_camera
from .playback.schedule import play
from .view_state import ViewState

MAX_STEPS_PER_FRAME = 8  # after a stall, catch up at most this many animation steps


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
    def __init__(self, model, state, args):
        from .render.camera import OrbitCamera
        from .render.window import Window
        from .ui import layout
        from .ui.backend import ImGuiLayer
        from .ui.files import load_recent
        from .ui.panel import PanelMemory
        from .ui.plots import CurveCache

        self.args = args
        self.up_axis = getattr(args, "up", "auto")
        self.model = model
        self.view = ViewState(recent_files=load_recent())
        if args.skinning:
            self.view.skinning = args.skinning
        self.view.skeleton = bool(getattr(args, "skeleton", False))
        self.view.compare = bool(getattr(args, "compare", False))
        self.view.heat_map = bool(getattr(args, "heat_map", False))
        self.view.show_panel = not getattr(args, "no_panel", False)
        self.window = Window(f"viewer - {model.path.name}", args.window_size)
        self.ctx = self.window.ctx  # handed to the renderer; the app itself makes no GL calls
        fw, ww = self.window.framebuffer_size()[0], self.window.size()[0]
        self.ui_scale = max(1.0, fw / max(ww, 1))
        self._drops: list[str] = []
        self.window.on_drop(self._drops.extend)
        self.ui = ImGuiLayer(self.window.address, self.ui_scale)
        layout.enable(bool(args.layout_dump))
        self.mem = PanelMemory()
        self.curves = CurveCache()
        self.stats = Stats()
        self.shake_history: deque = deque(maxlen=600)
        self.camera = OrbitCamera()
        self.engine = Engine(model, state)
        self.clock = Clock(self.engine)
        self.compare_engines: list[Engine] = []
        self._setup_model(model)
        if getattr(args, "select", None):
            from .anim.masks import resolve_joint

            try:
                self.view.selected_joint = resolve_joint(model.skeleton, args.select)
            except KeyError as e:
                self.view.error = f"error: {e.args[0]}"
        self.frame_index = 0
        self.screenshots = 0
        self.dialog = None
        self.accumulator = 0.0

    # -- model ---------------------------------------------------------------------

    def _setup_model(self, model):
        from .anim.bounds import animated_bounds
        from .render.renderer import ModelRenderer

        self.renderer = ModelRenderer(self.ctx, model)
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
            self.view.error = f"error: {e}"
            print(self.view.error, flush=True)
            return
        old = self.renderer
        # the settings carry over; what names the old model's clips and joints does not
        state = dataclasses.replace(self.engine.state, actions=play(None), time=0.0)
        state.spring = dataclasses.replace(state.spring, chain=None, enabled=False)
        state.shake = dataclasses.replace(state.shake, bone=None) if state.shake.type == "custom" \
            else state.shake
        self.model = model
        self.engine = Engine(model, state)
        try:
            self.engine.validate()
        except EngineError:
            self.engine = Engine(model)
        self.clock = Clock(self.engine)
        self.compare_engines = []
        self._setup_model(model)
        old.release()
        self.view.error = None
        from .ui.files import remember

        self.view.recent_files = remember(self.view.recent_files, path)
        print(f"opened {path}", flush=True)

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
            self.view.error = str(e)
            return
        self.model.source.setdefault("bone_maps", {})[baked.name] = (source, bm)
        self.engine.state.actions = schedule.play(baked.name)
        self.view.error = None

    def frame_camera(self):
        w, h = self.window.framebuffer_size()
        self.camera.frame(*self.bounds, aspect=max(w, 1) / max(h, 1))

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
        from .ui.host import Host

        engine = self.engine
        return Host(model=self.model, view=self.view, state=engine.state,
                    current=lambda: engine.mixer().current(engine.state.time), seek=self.seek,
                    step_key=self.step_key, warnings=engine.warnings, path=engine.path, camera=self.camera,
                    stats=self.stats, shake_history=self.shake_history, curves=self.curves, ui_scale=self.ui_scale,
                    up_axis=self.up_axis)

    # -- the loop ------------------------------------------------------------------

    def run(self) -> int:
        last = time.perf_counter()
        times = []
        try:
            while not self.window.should_close():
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
        except EngineError as e:
            self.view.error = f"error: {e}"
            st.shake.bone = None
            poses = self._advance(0)
        t1 = time.perf_counter()
        self._record_shake()
        self._followed = follow_camera(self.camera, self.engine, poses[0], getattr(self, "_followed", None))
        self._draw_scene(poses)
        t2 = time.perf_counter()
        self.ui.new_frame()
        actions = Actions()
        host = self.host()
        handle_input(host, actions)
        draw_menu(host, actions)
        draw_panel(host, actions, self.mem)
        self._overlays()
        self.ui.render()
        t3 = time.perf_counter()
        self._handle(actions)
        if actions.screenshot or self.args.record:
            self._capture(actions.screenshot)
        if self.args.layout_dump:
            from .ui import layout

            layout.dump(self.args.layout_dump)
        self.window.swap()
        self.frame_index += 1
        s = self.stats
        s.smooth("pose_ms", (t1 - t0) * 1e3)
        s.smooth("draw_ms", (t2 - t1) * 1e3)
        s.smooth("ui_ms", (t3 - t2) * 1e3)
        s.smooth("frame_ms", (time.perf_counter() - start) * 1e3)
        if frame_dt > 0:
            s.smooth("fps", 1.0 / frame_dt)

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
                             heat_joint=v.selected_joint if v.heat_map else None)

    def viewports(self, n: int) -> list[tuple[int, int, int, int]]:
        """GL viewports (x, y, w, h) in framebuffer pixels, right of the panel."""
        fw, fh = self.window.framebuffer_size()
        x0 = int(self._panel_px()) if self.view.show_panel else 0
        width = max(fw - x0, 1)
        return [(x0 + (width * k) // n, 0, width // n, fh) for k in range(n)]

    def _panel_px(self) -> float:
        from .ui.panel import PANEL_WIDTH

        return PANEL_WIDTH * self.ui_scale

    def _draw_scene(self, poses):
        from .render.screen import draw_views

        viewports = self.viewports(len(poses))
        camera = self._camera_for(viewports[0][2] / max(viewports[0][3], 1)) if len(poses) > 1 else self.camera
        if self.view.bind_pose:
            poses = [self._bind_pose(p) for p in poses]
        draw_views(self.ctx, self.renderer, self.window.framebuffer_size(), poses, viewports, camera,
                   self._options(), self.bounds, self.view.background)
        self._view_proj = [(camera.view_projection(vp[2] / max(vp[3], 1)), vp, pose)
                           for pose, vp in zip(poses, viewports, strict=True)]

    def _camera_for(self, aspect: float):
        """The user's camera, backed off so the model still fits a narrower (compare) viewport."""
        from .render.camera import OrbitCamera

        w, h = self.window.framebuffer_size()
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

    def _overlays(self):
        from .ui import overlay
        from .ui.controls import clicked
        from .ui.motion_panel import look_target_handle

        fw, fh = self.window.framebuffer_size()
        scale = self.window.size()[0] / max(fw, 1)  # framebuffer -> window (imgui) pixels
        labels = ["baked animation", "procedural shake only", "both"] if self.view.compare else []
        for k, (view_proj, vp, pose) in enumerate(self._view_proj):
            x, y, w, h = vp
            window_vp = (x * scale, (fh - y - h) * scale, w * scale, h * scale)
            if labels:
                overlay.label(labels[k], window_vp[0] + 10, window_vp[1] + 28)
            if k == 0:  # the look-at target, dragged in the first view
                look_target_handle(self.engine.state, view_proj, window_vp)
            if self.view.skeleton and self.view.joint_names:
                joints = self.renderer.bone_pairs.reshape(-1) if len(self.renderer.bone_pairs) \
                    else np.arange(self.model.skeleton.joint_count)
                world = pose.world
                hovered = overlay.joint_hover(self.model.skeleton.names, world[0], np.unique(joints), view_proj,
                                              window_vp)
                if hovered is not None and clicked():
                    self.view.selected_joint = hovered

    # -- input and actions ---------------------------------------------------------------

    def _handle(self, actions):
        from .playback.state import load_shake, save_shake

        if actions.quit:
            self.window.close()
        if actions.frame_camera:
            self.frame_camera()
        if actions.reset_camera:
            self.reset_camera()
        if actions.open_path:
            self.open(actions.open_path)
        self.load_motion(getattr(actions, "load_motion", None))  # the panel's "load motion..."
        if actions.up_axis and actions.up_axis != self.up_axis:  # the panel's --up: reload turned
            self.args.up = self.up_axis = actions.up_axis
            self.open(str(self.model.path))
        if actions.open_dialog and self.dialog is None:
            try:
                from .ui.files import OpenDialog

                self.dialog = OpenDialog(str(self.model.path.parent))
            except Exception as e:  # no zenity / kdialog on this desktop: say so, use the path field
                self.view.error = f"no file dialog available ({e}); type a path in 'open path'"
        if self.dialog is not None:
            done, path = self.dialog.poll()
            if done:
                self.dialog = None
                if path:
                    self.open(path)
        if actions.save_preset:
            try:
                save_shake(self.engine.state.shake, actions.save_preset)
                self.view.error = None
            except OSError as e:
                self.view.error = f"error: cannot save {actions.save_preset}: {e.strerror or e}"
        if actions.load_preset:
            try:
                self.engine.state.shake = load_shake(actions.load_preset)
                self.engine.state.shake_enabled = True
                self.view.error = None
            except ValueError as e:
                self.view.error = f"error: {e}"
        # forget triggers long finished
        t = self.engine.state.time
        self.engine.state.triggers = [x for x in self.engine.state.triggers if x.start + x.duration > t - 1.0]

    def _capture(self, screenshot: bool):
        from PIL import Image

        img = Image.fromarray(self.window.read_rgb())
        if screenshot:
            folder = Path(self.args.screenshot_dir)
            folder.mkdir(parents=True, exist_ok=True)
            self.screenshots += 1
            path = folder / f"viewer_{time.strftime('%Y%m%d_%H%M%S')}_{self.screenshots:03d}.png"
            img.save(path)
            print(f"screenshot {path}", flush=True)
        if self.args.record:
            folder = Path(self.args.record)
            folder.mkdir(parents=True, exist_ok=True)
            img.save(folder / f"frame_{self.frame_index:05d}.png", compress_level=1)

    def shutdown(self):
        self.renderer.release()
        self.ui.shutdown()
        self.window.destroy()
