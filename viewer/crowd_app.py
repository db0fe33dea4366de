"""The crowd window: `viewer crowd MODEL --instances N`, on the viewer's frame loop
(render.window.run_frames).

    input -> crowd clock -> cull (numpy) -> pose the visible (kernel) -> one palette texture,
          the instanced skinning pass and the draw -> the panel (ui.crowd_panel over a
          ui.host.CrowdHost) -> swap
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np

from .app import Stats
from .view_state import CrowdView


class CrowdApp:
    """The crowd's window: its renderer, camera and settings (a CrowdView), drawn each frame."""

    def __init__(self, crowd, args, size, camera, options):
        from .render.crowd_renderer import CrowdRenderer
        from .render.window import Window
        from .ui.backend import ImGuiLayer

        self.crowd, self.args, self.camera, self.options = crowd, args, camera, options
        self.window = Window(f"viewer crowd - {crowd.model.path.name} x {crowd.count}", size)
        fw, ww = self.window.framebuffer_size()[0], self.window.size()[0]
        self.ui_scale = max(1.0, fw / max(ww, 1))
        self.renderer = CrowdRenderer(self.window.ctx, crowd.model, crowd.count, lod=True)
        self.near = 0
        self.ui = ImGuiLayer(self.window.address, self.ui_scale)
        self.stats = Stats()
        self.visible = 0
        self.history = deque(maxlen=240)
        self.view = CrowdView(clock=args.time, lod_pixels=float(args.lod_pixels))
        pipes = crowd.animation.pipelines
        self.threads = pipes[0].kernel.threads if pipes[0].kernel is not None else 1
        self.frame_index = 0

    def run(self) -> int:
        from .render.window import run_frames

        try:
            times = run_frames(self.window, self.frame, self.args.frames)
        finally:
            self.shutdown()
        if self.args.frames and len(times) > 10:
            s = self.stats
            print(f"{len(times) - 10} frames: {np.median(times[10:]) * 1e3:.2f} ms median per frame (pose "
                  f"{s.pose_ms:.3f}, draw {s.draw_ms:.2f}, panel {s.ui_ms:.2f} ms), {self.visible} of "
                  f"{self.crowd.count} visible", flush=True)
        return 0

    def host(self):
        """What the crowd panel sees (ui.host.CrowdHost)."""
        from .ui.host import CrowdHost

        c = self.crowd
        title = f"{c.model.path.name}: {c.count} instances, {self.visible} visible, {self.near} full detail"
        return CrowdHost(view=self.view, camera=self.camera, stats=self.stats, history=self.history,
                         quit=self.window.close, ui_scale=self.ui_scale, title=title,
                         kernel=f"{c.animation.backend} kernel, {self.threads} thread(s)")

    def frame(self, frame_dt: float):
        from .ui.crowd_panel import draw_crowd_panel, handle_crowd_input

        self.window.poll()
        start = time.perf_counter()
        v = self.view
        if v.playing:
            v.clock += (1.0 / 60 if self.args.frames else min(frame_dt, 0.1)) * v.speed
        w, h = self.window.framebuffer_size()
        aspect = w / max(h, 1)
        view_proj = self.camera.view_projection(aspect)
        visible = self.crowd.visible(view_proj) if v.culling else np.arange(self.crowd.count)
        visible, self.near = self.crowd.by_detail(visible, self.camera, h, v.lod_pixels)
        palettes = self.crowd.animation.palettes(v.clock, visible)
        t1 = time.perf_counter()
        ctx = self.window.ctx
        ctx.screen.use()
        ctx.viewport = (0, 0, w, h)
        self.renderer.draw(palettes, self.camera, aspect, self.options, (self.crowd.lo, self.crowd.hi), self.near)
        ctx.finish()  # a software rasteriser does the work here: count it as the draw's
        t2 = time.perf_counter()
        self.visible = len(visible)
        self.ui.new_frame()
        host = self.host()
        handle_crowd_input(host)
        draw_crowd_panel(host)
        self.ui.render()
        t3 = time.perf_counter()
        if v.screenshot:
            self._screenshot()
        last = bool(self.args.frames) and self.frame_index + 1 >= self.args.frames
        if last and self.args.snapshot:
            from .render.offscreen import save_png

            save_png(self.window.read_rgb(), self.args.snapshot)
        self.window.swap()
        self.frame_index += 1
        s = self.stats
        s.smooth("pose_ms", (t1 - start) * 1e3)
        s.smooth("draw_ms", (t2 - t1) * 1e3)
        s.smooth("ui_ms", (t3 - t2) * 1e3)
        s.smooth("frame_ms", (time.perf_counter() - start) * 1e3)
        self.history.append(((t1 - start) * 1e3, (t2 - t1) * 1e3))

    def _screenshot(self):
        from .render.offscreen import save_png

        self.view.screenshot = False
        out = Path("out")
        out.mkdir(exist_ok=True)
        path = out / f"crowd_{time.strftime('%Y%m%d_%H%M%S')}.png"
        save_png(self.window.read_rgb(), path)
        print(path, flush=True)

    def shutdown(self):
        self.ui.shutdown()
        self.renderer.release()
        self.window.destroy()
