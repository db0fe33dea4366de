"""The Python-driven mode: the engine stays authoritative and each time becomes bytes for the front end
(bone palettes, morph weights); ``Player`` steps the time on a thread at a fixed rate."""

from __future__ import annotations

import threading
import time as clock
import weakref

import numpy as np


class PaletteStream:
    """Palettes and morph weights of the character at a playback time, as the widget sends them.

    ``palette``: float32, one column-major 4x4 (three.js's Matrix4 order) per skin joint, skin after
    skin in each skin's joint order; ``morph``: the flat morph weights (float32). One Engine per clip,
    built on first use with the widget's options (so a slider that changes an option rebuilds them).
    """

    def __init__(self, character, options: dict):
        self.character = character
        self.options = dict(options)
        self._engines: dict = {}
        self._lock = threading.Lock()

    def skins(self) -> list[list[int]]:
        """Each skin's joints (node indices of the baked glTF: node i is joint i)."""
        return [[int(j) for j in skin.joints] for skin in self.character.model.skins]

    def engine(self, clip: str | None):
        with self._lock:
            if clip not in self._engines:
                self._engines[clip] = self.character.engine(clip, 0.0, **self.options)
            return self._engines[clip]

    def frame(self, clip: str | None, t: float) -> tuple[bytes, bytes]:
        """(palette, morph) bytes of the pose at playback time ``t``."""
        pose = self.engine(clip).pose_at(float(t))
        parts = [p[0] for p in pose.palettes]
        palette = np.concatenate(parts) if parts else np.zeros((0, 4, 4))
        palette = np.ascontiguousarray(palette.transpose(0, 2, 1), np.float32)
        morph = b"" if pose.morph_weights is None else np.asarray(pose.morph_weights[0], np.float32).tobytes()
        return palette.tobytes(), morph


def wrapped(t: float, start: float, length: float, loop: str) -> float:
    """The playback time as the scrubber shows it: within the clip's span [start, start + length] (loop),
    or held at its ends (once); pingpong's time runs on (the engine folds it, the scrubber clamps).
    ``length`` is the span's (a clip's ``end - start``), not ``Clip.duration`` (its last key's time)."""
    if length <= 0:
        return start
    if loop == "loop":
        return start + (t - start) % length
    if loop == "pingpong":
        return t
    return min(max(t, start), start + length)


class Player:
    """Steps the widget's time by ``speed / rate`` every 1 / ``rate`` s on a daemon thread while the widget
    plays in the Python-driven mode; each step makes the widget send one frame.

    The thread holds the widget weakly and ends by itself once the widget is collected or its
    ``streaming()`` says no (closed, its comm closed, its last view gone), so a widget dropped without
    ``close()`` does not go on streaming."""

    def __init__(self, widget, rate: float = 30.0):
        self._widget = weakref.ref(widget)
        self.rate = float(rate)
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        if self.running:
            return
        self._stop = threading.Event()  # a thread still winding down keeps its own (set) event
        self._thread = threading.Thread(target=self._run, args=(self._stop,), name="viewer-notebook-player",
                                        daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2)
        self._thread = None

    def _tick(self, period: float) -> bool:
        """One step of the widget, if it is still there and streaming; the strong reference ends here."""
        widget = self._widget()
        if widget is None or not getattr(widget, "streaming", lambda: True)():
            return False
        widget.step(period * widget.speed)
        return True

    def _run(self, stop: threading.Event) -> None:
        period = 1.0 / self.rate
        due = clock.perf_counter()
        while not stop.is_set() and self._tick(period):
            due += period
            wait = due - clock.perf_counter()
            if wait < -period:  # fell behind (a busy kernel): drop the backlog, keep the rate from now
                due, wait = clock.perf_counter(), 0.0
            stop.wait(max(wait, 0.0))
