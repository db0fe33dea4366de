"""A playblast: the 3D view recorded frame by frame at the clip's rate into a PNG sequence, a GIF
or (where ffmpeg is on PATH) an MP4, what `viewer render-anim` writes from the command line.

One frame per window frame (``step``), so the window stays live and shows the progress; each is
drawn like the window's scene (4x, the view's camera and look) into an offscreen the size of the
3D view, without the panel. A GIF's frames are quantised as they come into a temporary folder of
PNGs (not kept in memory: 2.7 MB of RGB a frame at 1120x811) and streamed into the file at the end,
on a thread, so the window draws on while it encodes. GIF delays are whole 1/100 s: the caller
(ui.playblast.frame_times) records at most 50 fps of it.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import threading
from pathlib import Path

import numpy as np

from .offscreen import Offscreen
from .screen import draw_views

KINDS = ("png", "gif", "mp4")  # a folder of frame_0000.png ..., one .gif, one .mp4 (ui.playblast picks)


class FrameWriter:
    """Frames in, the files out: PNGs as they come, a GIF or a video (ffmpeg reads raw RGB) at the end."""

    def __init__(self, out: Path, kind: str, fps: float, size: tuple[int, int]):
        self.out, self.kind, self.fps, self.count = Path(out), kind, fps, 0
        self.spool = Path(tempfile.mkdtemp(prefix="viewer-playblast-")) if kind == "gif" else None
        self.proc = None
        (self.out if kind == "png" else self.out.parent).mkdir(parents=True, exist_ok=True)
        if kind == "mp4":
            if shutil.which("ffmpeg") is None:
                raise OSError("an MP4 needs ffmpeg on PATH (a .gif or a folder of PNGs does not)")
            w, h = size
            self.proc = subprocess.Popen(
                ["ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
                 "-r", f"{fps:g}", "-i", "-", "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                 str(self.out)], stdin=subprocess.PIPE)

    def add(self, rgb: np.ndarray) -> None:
        from PIL import Image

        if self.kind == "png":
            Image.fromarray(rgb).save(self.out / f"frame_{self.count:04d}.png", compress_level=1)
        elif self.kind == "gif":
            frame = Image.fromarray(rgb).convert("P", palette=Image.Palette.ADAPTIVE)
            frame.save(self.spool / f"{self.count:05d}.png", compress_level=1)
        else:
            self.proc.stdin.write(np.ascontiguousarray(rgb).tobytes())
        self.count += 1

    @property
    def delay_ms(self) -> int:
        """A GIF frame's delay: whole 1/100 s, at least 2 (browsers play 1/100 s or less as 1/10 s)."""
        return 10 * max(2, int(round(100.0 / self.fps)))

    def _spooled(self, first: int):
        from PIL import Image

        for k in range(first, self.count):
            with Image.open(self.spool / f"{k:05d}.png") as im:
                im.load()
                yield im

    def finish(self) -> None:
        try:
            if self.kind == "gif" and self.count:
                first = next(self._spooled(0))
                first.save(self.out, save_all=True, append_images=self._spooled(1), loop=0, optimize=False,
                           duration=self.delay_ms)
        finally:
            self._drop_spool()
        if self.proc is not None:
            self.proc.stdin.close()
            if self.proc.wait() != 0:
                raise OSError(f"ffmpeg could not write {self.out}")

    def cancel(self) -> None:
        self._drop_spool()
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()

    def _drop_spool(self) -> None:
        if self.spool is not None:
            shutil.rmtree(self.spool, ignore_errors=True)
            self.spool = None


class Playblast:
    """Records ``times`` (clip frames) of the view: ``pose_at(t)`` gives the poses to draw at t;
    ``scene`` is (renderer, camera, options, ground, background) as the window draws them."""

    def __init__(self, ctx, size: tuple[int, int], times, pose_at, scene, writer: FrameWriter, samples: int = 4):
        self.ctx, self.size, self.times, self.pose_at, self.scene = ctx, size, list(times), pose_at, scene
        self.writer, self.index = writer, 0
        self.target = Offscreen(ctx, size, samples)
        self.finishing: threading.Thread | None = None
        self.failure: BaseException | None = None

    @property
    def progress(self) -> float:
        return self.index / max(len(self.times), 1)

    def step(self) -> bool:
        """Draw and write the next frame, then finish the files on a thread; True once they are written."""
        if self.index >= len(self.times):
            return self._finished()
        renderer, camera, options, ground, background = self.scene
        poses = self.pose_at(self.times[self.index])
        w, h = self.size
        draw_views(self.ctx, renderer, self.size, poses, [(0, 0, w, h)], camera, options, ground, background,
                   screen=self.target.fbo)
        self.writer.add(self.target.read_rgb())
        if self.ctx.screen is not None:  # the window's scene and panel draw next
            self.ctx.screen.use()
        self.index += 1
        if self.index == len(self.times):
            self.release()
            self.finishing = threading.Thread(target=self._finish, name="playblast-finish", daemon=True)
            self.finishing.start()
        return False

    def _finish(self) -> None:
        try:
            self.writer.finish()
        except BaseException as e:  # noqa: BLE001  (handed to the window's thread by _finished)
            self.failure = e

    def _finished(self) -> bool:
        if self.finishing is not None and self.finishing.is_alive():
            return False
        if self.failure is not None:
            raise self.failure
        return True

    def advance(self, cancel: bool = False) -> str | None:
        """A frame (or the end, when ``cancel``); None while recording, then what became of it. Any error
        ends the recording (its target released, its files dropped) with a notice."""
        try:
            if cancel:
                self.cancel()
                return "playblast cancelled"
            if not self.step():
                return None
        except Exception as e:  # noqa: BLE001  (a recording's failure is a notice, not the window's end)
            self.cancel()
            return f"error: playblast: {e}"
        w = self.writer
        return f"playblast: {w.count} frames at {w.fps:g} fps to {w.out}"

    def cancel(self) -> None:
        self.release()
        if self.finishing is not None:
            self.finishing.join()
        self.writer.cancel()

    def release(self) -> None:
        if self.target is not None:
            self.target.release()
            self.target = None
