"""The interactive viewer's window: one frame loop, in ARCHITECTURE.md's order.

    input -> the session's tick (viewer.session: the clock in fixed steps -> engine.evaluate, the
          compiled kernel where it can) -> renderer (palettes to the GPU, draw) -> overlays and the
          ImGui panel -> the panel's requests carried out (session, then window) -> swap

The animation advances in fixed steps (ViewState.fixed_dt) however fast the
frames come, so what you see at a given time is what `viewer pose` computes.
Everything but the window, the GL context, ImGui, drawing and capture is the session's.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import time
from pathlib import Path

import numpy as np

from .session import SessionOptions, ViewerSession
from .ui.notify import notify
from .ui.pacing import Pacing
from .view_state import ViewState


def read_session(args) -> None:
    """args.session (the saved session or None), and args.model from it when none is named
    (then args.restore_session: the window restores its playback and camera too)."""
    import sys

    from .ui.session_file import last_model, load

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
    from .ui.session_file import window_size as session_size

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
    """Smoothed frame figures (ms) for the panel and the HUD."""

    fps: float = 0.0
    frame_ms: float = 0.0
    pose_ms: float = 0.0
    draw_ms: float = 0.0
    ui_ms: float = 0.0

    def smooth(self, name: str, value: float, k: float = 0.1):
        setattr(self, name, getattr(self, name) * (1 - k) + value * k)

    def frame(self, pose_s: float, draw_s: float, ui_s: float, frame_s: float, frame_dt: float) -> None:
        """One frame's parts (pose, scene, panel), its whole, and the time since the last frame."""
        self.smooth("pose_ms", pose_s * 1e3)
        self.smooth("draw_ms", draw_s * 1e3)
        self.smooth("ui_ms", ui_s * 1e3)
        self.smooth("frame_ms", frame_s * 1e3)
        if frame_dt > 0:
            self.smooth("fps", 1.0 / frame_dt)


def view_from_args(view, args) -> None:
    """What the command line asks for wins over the saved session."""
    if args.skinning:
        view.skinning = args.skinning
    for flag in ("skeleton", "compare", "heat_map"):
        if getattr(args, flag, False):
            setattr(view, flag, True)
    if getattr(args, "no_panel", False):
        view.show_panel = False
    for name in ("look", "tone_map", "exposure", "msaa", "still_msaa"):  # the render look, as in shot
        if getattr(args, name, None) is not None:
            setattr(view, name, getattr(args, name))


@dataclasses.dataclass(frozen=True)
class SceneView:
    """One 3D view of this frame: its GL viewport (x, y, w, h) in framebuffer pixels, the pose it
    draws and its view-projection; the overlays and picking use what the scene was drawn with."""

    viewport: tuple[int, int, int, int]
    pose: object
    view_proj: np.ndarray


class App:
    """The viewer's window over a `ViewerSession`: the glfw window and its GL context, the ImGui
    frame, the scene's drawing (renderer, anti-aliased target), overlays and picking, the playblast,
    screenshots and --record. It reads the parsed arguments and never writes them."""

    scene_target = None  # render.screen.SceneTarget, made on the first frame
    playblast = None  # render.playblast.Playblast while one records

    def __init__(self, model, state, args):
        from .render.renderer import ModelRenderer
        from .render.window import Window
        from .ui import layout
        from .ui.backend import ImGuiLayer
        from .ui.file_browser import FileBrowser
        from .ui.files import load_recent
        from .ui.plots import CurveCache
        from .ui.timeline import TimelineView

        self.args = args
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
        layout.enable(bool(args.layout_dump))
        self.renderer = ModelRenderer(self.ctx, model)
        view = ViewState(recent_files=load_recent())
        view.menu_height = 19.0 * self.ui_scale  # measured from the first frame on
        view.msaa = default_msaa(self.ctx.info.get("GL_RENDERER", ""))
        self.session = ViewerSession(model, state, SessionOptions.from_args(args), view, aspect=self.view_aspect,
                                     window_size=self.window.size)
        self.session.closing.append(lambda: self._step_playblast(cancel=True))  # it draws with the old renderer
        self.session.opened.append(self._model_opened)
        self.curves = CurveCache()
        self.stats = Stats()
        self.frame_index = 0
        self.screenshots = 0
        self.dialog = None
        self.browser = FileBrowser()
        self.timeline = TimelineView()
        self._scene_key, self._still = None, 0  # what the last frame drew, and for how many frames
        self.session.restore(self.session.options.saved, self.session.options.restore)
        view_from_args(self.session.view, args)

    def _model_opened(self, model) -> None:
        """The session opened another model: a renderer for it, the old one released."""
        from .render.renderer import ModelRenderer

        old, self.renderer = self.renderer, ModelRenderer(self.ctx, model)
        if self.scene_target is not None:  # its image is of the old model
            self.scene_target.forget()
        self.window.set_title(f"viewer - {model.path.name}")
        old.release()

    def view_aspect(self, view=None) -> float:
        """Width / height of the 3D view under ``view``'s layout (default: the session's): the view
        the session frames the camera for."""
        _, _, w, h = self.viewports(1, view)[0]
        return max(w, 1) / max(h, 1)

    # -- the loop ------------------------------------------------------------------

    def run(self) -> int:
        from .render.window import run_frames

        try:
            times = run_frames(self.window, self.frame, self.args.frames, self._pace)
        finally:
            self.shutdown()
        if self.args.frames and len(times) > 10:
            ms = np.array(times[10:]) * 1e3  # past the first frames' shader compiles
            s = self.stats
            print(f"{len(ms)} frames: {np.median(ms):.2f} ms median per frame "
                  f"(pose {s.pose_ms:.2f}, scene {s.draw_ms:.2f}, panel {s.ui_ms:.2f} ms), "
                  f"panel {'on' if self.session.view.show_panel else 'off'}", flush=True)
        return 0

    def frame(self, frame_dt: float):
        self.window.poll()
        start = time.perf_counter()
        for path in self._drops:
            self.session.open(path)
        self._drops.clear()
        t0 = time.perf_counter()
        poses = self.session.tick(frame_dt, one_step=bool(self.args.fixed_frames))
        t1 = time.perf_counter()
        self._step_playblast()  # before the scene: it draws into its own target
        views = self.scene_views(poses)
        self._draw_scene(views)
        t2 = time.perf_counter()
        requests, editing = self._panel(views)
        t3 = time.perf_counter()
        self.session.carry_out(requests)
        self._carry_out(requests)
        self.session.after_frame(editing)
        if requests.screenshot or self.args.record:
            self._capture(requests.screenshot)
        if self.args.layout_dump:
            from .ui import layout

            layout.show("frames drawn", self.frame_index)
            layout.dump(self.args.layout_dump, self.session.snapshot())
        self.window.swap()
        self.frame_index += 1
        self.pacing.after_frame(self._is_still())
        self.stats.frame(t1 - t0, t2 - t1, t3 - t2, time.perf_counter() - start, frame_dt)

    def _panel(self, views):
        """The ImGui frame: input, menu, timeline, panel, browser, overlays, gizmo, HUD, help; this
        frame's requests and whether a widget is being edited (an undo step waits for its end)."""
        from .ui.controls import editing, handle_input
        from .ui.requests import Requests

        self.ui.new_frame()
        requests = Requests()
        host = self.session.host(stats=self.stats, curves=self.curves, ui_scale=self.ui_scale,
                                 chords=list(self._chords))
        handle_input(host, requests)
        self._chords.clear()
        self.draw_ui(host, requests, views)
        still_editing = editing()
        self.ui.render()
        return requests, still_editing

    def draw_ui(self, host, requests, views):
        """Inside the ImGui frame, after the input: the menu, timeline, panel, browser, overlays, gizmo,
        HUD and help (what tests/ui's HeadlessUi draws in process, without a window)."""
        from .ui.panel import draw_menu, draw_panel

        draw_menu(host, requests)
        self._timeline(host)
        draw_panel(host, requests, self.session.mem)
        requests.open_path = self.browser.draw(self.session.view.recent_files, self.ui_scale) or requests.open_path
        self._overlays(views)
        self._extras(host, requests, views)

    def _is_still(self) -> bool:
        """This frame changed nothing: paused, the scene shown again (its 4x image drawn), nothing recording."""
        return not self.session.engine.state.playing and self.playblast is None and self._still > STILL_FRAMES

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

    def _extras(self, host, requests, views):
        """The view gizmo, the HUD (panel hidden) and the shortcut help."""
        from .ui.hud import draw_gizmo, draw_help, draw_hud

        view = self.session.view
        x0, y0, x1, y1 = self.scene_window_rect(views)
        r = 30.0 * self.ui_scale
        picked = draw_gizmo(self.session.camera.view(), (x1 - r * 1.6, y1 - r * 1.6), r)
        requests.view_axis = picked or requests.view_axis
        if not view.show_panel:
            draw_hud(host, x0, y0)
        if requests.help:
            view.show_help = not view.show_help
            requests.help = False
        view.show_help = draw_help(view.show_help)

    def _timeline(self, host):
        from .ui.timeline import draw_timeline

        view = self.session.view
        if not view.show_timeline:
            return
        w, h = self.window.size()
        top = view.menu_height
        view.timeline_height = draw_timeline(host, self.timeline, (0.0, top, float(w), h - top), self.ui_scale)

    # -- the scene -------------------------------------------------------------------

    def _options(self):
        from .render.renderer import RenderOptions

        v = self.session.view
        return RenderOptions(skinning=v.skinning, max_influences=v.max_influences, cpu_skinning=v.cpu_skinning,
                             skeleton=v.skeleton, grid=v.grid, background=v.background, wireframe=v.wireframe,
                             heat_joint=v.selected_joint if v.heat_map else None, look=v.look,
                             tone_map=v.tone_map, exposure=v.exposure)

    def viewports(self, n: int, view=None) -> list[tuple[int, int, int, int]]:
        """GL viewports (x, y, w, h) in framebuffer pixels: right of the panel, between the menu
        bar and the timeline (their sizes as ``view``, default the session's, last laid them out)."""
        fw, fh = self.window.framebuffer_size()
        k = fw / max(self.window.size()[0], 1)  # window -> framebuffer pixels
        v = self.session.view if view is None else view
        x0 = int(v.panel_width * k) if v.show_panel else 0
        bottom = int(v.timeline_height * k) if v.show_timeline else 0
        top = int(v.menu_height * k)
        width, height = max(fw - x0, 1), max(fh - top - bottom, 1)
        return [(x0 + (width * i) // n, bottom, width // n, height) for i in range(n)]

    def scene_camera(self, n: int):
        """The camera the scene's ``n`` views are drawn with: the session's, backed off so the model
        still fits a narrower (compare) viewport."""
        from .render.camera import OrbitCamera

        camera, bounds = self.session.camera, self.session.bounds
        if n == 1:
            return camera
        _, _, w, h = self.viewports(n)[0]
        wide = OrbitCamera(fov_y=camera.fov_y).frame(*bounds, aspect=self.view_aspect()).distance
        narrow = OrbitCamera(fov_y=camera.fov_y).frame(*bounds, aspect=max(w, 1) / max(h, 1)).distance
        cam = dataclasses.replace(camera, target=camera.target.copy())
        cam.distance *= narrow / wide
        cam.near, cam.far = cam.distance * 0.01, cam.distance * 20
        return cam

    def scene_views(self, poses) -> list[SceneView]:
        """This frame's views, one per pose (the bind pose in their place where View > bind pose is on)."""
        if self.session.view.bind_pose:
            poses = [self._bind_pose(p) for p in poses]
        camera = self.scene_camera(len(poses))
        return [SceneView(vp, pose, camera.view_projection(vp[2] / max(vp[3], 1)))
                for pose, vp in zip(poses, self.viewports(len(poses)), strict=True)]

    def _draw_scene(self, views: list[SceneView]):
        from .render.screen import SceneTarget, draw_views

        camera = self.scene_camera(len(views))
        poses, viewports = [v.pose for v in views], [v.viewport for v in views]
        if self.scene_target is None:
            self.scene_target = SceneTarget(self.ctx)
        size = self.window.framebuffer_size()
        options = self._options()
        background = self.session.view.background
        key = scene_key(poses, viewports, camera, options, size, background)
        self._still = self._still + 1 if key == self._scene_key else 0
        self._scene_key = key
        if self.scene_target.present(key):  # nothing changed: the last (anti-aliased) image again
            return
        samples = self._scene_samples()
        target = self.scene_target.get(size, samples) if samples is not None else None
        draw_views(self.ctx, self.renderer, size, poses, viewports, camera, options, self.session.bounds,
                   background, target, self.scene_target.screen)
        self.scene_target.shown = key if target is not None else None

    def _scene_samples(self) -> int | None:
        """MSAA samples for this frame, None to draw straight onto the window: the View setting, or,
        where it is off (the default on a software rasteriser, where 4x costs a moving frame 10-20
        ms), still_msaa once the scene has stayed the same for STILL_FRAMES frames. Frames drawn
        through the target are kept and shown again while the scene stays as it is."""
        v = self.session.view
        if v.msaa > 1:
            return v.msaa
        return max(v.still_msaa, 0) if self._still >= STILL_FRAMES else None

    def _bind_pose(self, pose):
        """The mesh as authored: identity palettes; the skeleton where the inverse binds put it."""
        from .anim.pose import Pose

        world = pose.world.copy()
        for s in self.session.model.skins:
            world[0, s.joints] = np.linalg.inv(s.inverse_bind)
        pal = [np.broadcast_to(np.eye(4, dtype=np.float32), p.shape).copy() for p in pose.palettes]
        return Pose(local=pose.local, world=world, palettes=pal)

    def scene_window_rect(self, views: list[SceneView]) -> tuple[float, float, float, float]:
        """The 3D views' rect (x0, y0, x1, y1) in window pixels, below the menu bar."""
        fh = self.window.framebuffer_size()[1]
        scale = self.window.size()[0] / max(self.window.framebuffer_size()[0], 1)
        (x0, y0, _, h0), (x1, _, w1, _) = views[0].viewport, views[-1].viewport
        return x0 * scale, (fh - y0 - h0) * scale, (x1 + w1) * scale, (fh - y0) * scale

    def _overlays(self, views: list[SceneView]):
        from .ui import layout, overlay
        from .ui.notify import draw_notices as notify_draw

        s, v = self.session, self.session.view
        fw, fh = self.window.framebuffer_size()
        scale = self.window.size()[0] / max(fw, 1)  # framebuffer -> window (imgui) pixels
        labels = ["baked animation", "procedural shake only", "both"] if v.compare else []
        sx0, sy0, sx1, sy1 = self.scene_window_rect(views)
        layout.put("scene", (sx0, sy0), (sx1, sy1))
        notify_draw(v, sx1, sy0, self.ui_scale)
        if v.heat_map and v.selected_joint is None:
            overlay.label("heat map: select a bone (click a joint, or under Bones)", sx0 + 10, sy0 + 8)
        elif v.heat_map:
            from .ui.heat_legend import draw_heat_legend

            draw_heat_legend(s.model.skeleton.names[v.selected_joint], sx0 + 10, sy0 + 8, self.ui_scale)
        for k, sv in enumerate(views):
            x, y, w, h = sv.viewport
            window_vp = (x * scale, (fh - y - h) * scale, w * scale, h * scale)
            if labels:
                overlay.label(labels[k], window_vp[0] + 10, window_vp[1] + 28)
            self._view_overlays(k, sv, window_vp)

    def _view_overlays(self, k: int, sv: SceneView, window_vp):
        """One view's handles: the look-at target and motion path (the first view), joint picking, the selection."""
        from .ui import layout, overlay
        from .ui.controls import clicked
        from .ui.motion_panel import look_target_handle

        s, v = self.session, self.session.view
        if k == 0:  # the look-at target, dragged in the first view; the motion path and ghosts
            look_target_handle(s.engine.state, sv.view_proj, window_vp)
            self._motion_path(sv.view_proj, window_vp, sv.pose.world[0])
        if v.skeleton and v.joint_names:
            joints = self.renderer.bone_pairs.reshape(-1) if len(self.renderer.bone_pairs) \
                else np.arange(s.model.skeleton.joint_count)
            hovered = overlay.joint_hover(s.model.skeleton.names, sv.pose.world[0], np.unique(joints),
                                          sv.view_proj, window_vp)
            if hovered is not None and clicked():
                v.selected_joint = hovered
        if v.selected_joint is not None:
            shown = overlay.highlight_joint(s.model.skeleton, sv.pose.world[0], v.selected_joint, sv.view_proj,
                                            window_vp)
            layout.show("highlight", shown)

    def _motion_path(self, view_proj, window_vp, world):
        """The motion path and ghosts; the retarget workspace's source beside the character."""
        from .ui.motion_paths import draw_in_view
        from .ui.retarget_workspace import draw_source, showing

        s = self.session
        current = s.engine.mixer().current(s.engine.state.time)
        if current is None:
            return
        now = current.time_at(s.engine.state.time)
        draw_in_view(s.model, current.clip, now, s.view, view_proj, window_vp)
        shown = showing(s.model)
        if shown is not None and shown[0] == current.clip.name:
            draw_source(s.model, now, world, view_proj, window_vp)

    # -- what only the window does ---------------------------------------------------------

    def _carry_out(self, requests):
        """The window's part of this frame's requests: quit, the file dialogs, the playblast."""
        if requests.quit:
            self.window.close()
        self._open_dialog(requests)
        if self.dialog is not None:
            done, path = self.dialog.poll()
            if done:
                self.dialog = None
                if path:
                    self.session.open(path)
        if requests.playblast:
            self._start_playblast(requests.playblast)
        if requests.stop_playblast:
            self._step_playblast(cancel=True)

    def _open_dialog(self, requests):
        """The desktop's own dialog where there is one, the in-window browser otherwise."""
        from .ui.files import OpenDialog, native_dialog_available

        folder = self.session.model.path.parent
        if requests.open_dialog and self.dialog is None and native_dialog_available():
            try:
                self.dialog = OpenDialog(str(folder))
                return
            except Exception as e:  # noqa: BLE001  (whatever the helper tool did: fall back)
                print(f"warning: the native file dialog failed ({e}); using the in-window browser", flush=True)
        if requests.open_dialog or requests.open_browser:
            self.browser.open(folder)

    def _start_playblast(self, path: str):
        """Record the view over the playing clip at its rate (ui.playblast, render.playblast)."""
        from .playback.engine import Engine
        from .render.playblast import FrameWriter, Playblast
        from .ui.playblast import frame_times, kind_of

        s = self.session
        st = s.engine.state
        timed = frame_times(st, s.view, s.engine.mixer().current(st.time), kind_of(path))
        if timed is None or self.playblast is not None:
            return
        (times, rate), (_, _, w, h) = timed, self.viewports(1)[0]
        # the camera and the state copied as they are now: orbiting, edits or camera follow mid-recording
        # change the window, not the frames
        scene = (self.renderer, copy.deepcopy(s.camera), self._options(), s.bounds, s.view.background)
        frozen = Engine(s.model, copy.deepcopy(st))
        try:
            writer = FrameWriter(Path(path), kind_of(path), rate, (w, h))
        except OSError as e:
            notify(s.view, "error", f"error: playblast: {e}")
            return
        self.playblast = Playblast(self.ctx, (w, h), times, lambda t: [frozen.evaluate(t)], scene, writer)
        self._playblast_resume, st.playing = (st.playing, st.time), False

    def _step_playblast(self, cancel: bool = False):
        """One frame of the playblast; when it ends (written, cancelled, failed) its notice and the clock back."""
        if self.playblast is None:
            return
        message = self.playblast.advance(cancel)
        s = self.session
        s.view.playblast_progress = None if message else self.playblast.progress
        if message:
            self.playblast = None
            s.engine.state.playing, s.engine.state.time = self._playblast_resume
            notify(s.view, "error" if message.startswith("error") else "info", message)
            print(message, flush=True)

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
        self.session.save()
        if self.scene_target is not None:
            self.scene_target.release()
        self.renderer.release()
        self.ui.shutdown()
        self.window.destroy()
