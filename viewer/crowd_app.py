"""The crowd window: one frame loop for `viewer crowd MODEL --instances N`.

    input -> crowd clock -> cull (numpy) -> pose the visible (kernel) -> one palette texture,
          the instanced skinning pass and the draw -> the panel -> swap
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np

from .app import Stats


class CrowdApp:
    def __init__(self, crowd, args, size, camera, options):
        from .render.crowd_renderer import CrowdRenderer
        from .render.window import Window
        from .ui.backend import ImGuiLayer

        self.crowd, self.args, self.camera, self.options = crowd, args, camera, options
        self.window = Window(f"viewer crowd - {crowd.model.path.name} x {crowd.count}", size)
        fw, ww = self.window.framebuffer_size()[0], self.window.size()[0]
        self.ui_scale = max(1.0, fw / max(ww, 1))
        self.renderer = CrowdRenderer(self.window.ctx, crowd.model, crowd.count)
        self.ui = ImGuiLayer(self.window.address, self.ui_scale)
        self.stats = Stats()
        self.visible = 0
        self.history = deque(maxlen=240)
        self.clock, self.speed, self.playing, self.culling = args.time, 1.0, True, True
        self.show_panel, self.screenshot_requested = True, False
        pipes = crowd.animation.pipelines
        self.threads = pipes[0].kernel.threads if pipes[0].kernel is not None else 1
        self.frame_index = 0

    def run(self) -> int:
        last = time.perf_counter()
        times = []
        try:
            while not self.window.should_close():
                now = time.perf_counter()
                self.frame(now - last)
                last = now
                times.append(time.perf_counter() - now)
                if self.args.frames and self.frame_index >= self.args.frames:
                    break
        finally:
            self.shutdown()
        if self.args.frames and len(times) > 10:
            s = self.stats
            print(f"{len(times) - 10} frames: {np.median(times[10:]) * 1e3:.2f} ms median per frame (pose "
                  f"{s.pose_ms:.3f}, draw {s.draw_ms:.2f}, panel {s.ui_ms:.2f} ms), {self.visible} of "
                  f"{self.crowd.count} visible", flush=True)
        return 0

    def frame(self, frame_dt: float):
        from .ui.crowd_panel import draw_crowd_panel, handle_crowd_input

        self.window.poll()
        start = time.perf_counter()
        if self.playing:
            self.clock += (1.0 / 60 if self.args.frames else min(frame_dt, 0.1)) * self.speed
        w, h = self.window.framebuffer_size()
        aspect = w / max(h, 1)
        view_proj = self.camera.view_projection(aspect)
        visible = self.crowd.visible(view_proj) if self.culling else np.arange(self.crowd.count)
        palettes = self.crowd.animation.palettes(self.clock, visible)
        t1 = time.perf_counter()
        ctx = self.window.ctx
        ctx.screen.use()
        ctx.viewport = (0, 0, w, h)
        self.renderer.draw(palettes, self.camera, aspect, self.options, (self.crowd.lo, self.crowd.hi))
        ctx.finish()  # a software rasteriser does the work here: count it as the draw's
        t2 = time.perf_counter()
        self.ui.new_frame()
        handle_crowd_input(self)
        draw_crowd_panel(self)
        self.ui.render()
        t3 = time.perf_counter()
        if self.screenshot_requested:
            self._screenshot()
        last = bool(self.args.frames) and self.frame_index + 1 >= self.args.frames
        if last and self.args.snapshot:
            from .render.offscreen import save_png

            save_png(self.window.read_rgb(), self.args.snapshot)
        self.window.swap()
        self.frame_index += 1
        s = self.stats
        self.visible = len(visible)
        s.smooth("pose_ms", (t1 - start) * 1e3)
        s.smooth("draw_ms", (t2 - t1) * 1e3)
        s.smooth("ui_ms", (t3 - t2) * 1e3)
        s.smooth("frame_ms", (time.perf_counter() - start) * 1e3)
        self.history.append(((t1 - start) * 1e3, (t2 - t1) * 1e3))

    def _screenshot(self):
        from .render.offscreen import save_png

        self.screenshot_requested = False
        out = Path("out")
        out.mkdir(exist_ok=True)
        path = out / f"crowd_{time.strftime('%Y%m%d_%H%M%S')}.png"
        save_png(self.window.read_rgb(), path)
        print(path, flush=True)

    def shutdown(self):
        self.ui.shutdown()
        self.renderer.release()
        self.window.destroy()
