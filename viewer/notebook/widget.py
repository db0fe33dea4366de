"""ViewerWidget: the character playing in a notebook cell (anywidget: Jupyter, JupyterLab, VS Code, Colab,
marimo). The front end is js/widget.js, bundled with three.js into static/widget.js."""

from __future__ import annotations

import threading

import anywidget
import traitlets as t

from . import frontend
from .bake import bake
from .camera import camera_state
from .stream import PaletteStream, Player, wrapped

DRIVERS = ("browser", "python")


class _LockedFloat(t.Float):
    """A float trait set under its widget's lock: the player's read-step-write of the time and a time set
    from a cell or the front end never interleave (a user's ``w.time = t`` is not lost)."""

    def set(self, obj, value):
        with obj._lock:
            super().set(obj, value)


class ViewerWidget(anywidget.AnyWidget):
    """The widget ``viewer.show`` returns. Orbit / zoom with the mouse; play / pause, a scrubber, clip,
    speed and the skeleton overlay under the picture.

    ``driver="browser"``: every clip is baked with the widget's options into one glTF (``glb``), sent
    once and played by three.js's AnimationMixer at the display's rate, with no traffic back while it
    plays. ``driver="python"``: the engine evaluates each time in the kernel and the widget streams the
    bone palettes (``palette``) and morph weights (``morph``); ``play()`` steps the time at ``rate`` Hz,
    and setting ``time`` or an option (``set_options``) from a cell or a slider changes the motion live.
    The player's thread holds the widget weakly and stops when the widget is closed or collected, its
    comm closes, or the front end's last view of it goes (a re-run cell); it comes back with a view.

    ``time`` is two-way: set it from Python, read it back as the user scrubs (sent on scrub and pause).
    ``save_html(path)`` writes a standalone page that works offline (the browser driver).
    """

    glb = t.Bytes(b"").tag(sync=True)
    clips = t.List(t.Dict()).tag(sync=True)
    clip = t.Unicode("").tag(sync=True)
    time = _LockedFloat(0.0).tag(sync=True)
    playing = t.Bool(True).tag(sync=True)
    speed = t.Float(1.0).tag(sync=True)
    loop = t.Unicode("loop").tag(sync=True)
    skeleton = t.Bool(False).tag(sync=True)
    ground = t.Bool(True).tag(sync=True)
    background = t.Unicode("#26292f").tag(sync=True)
    width = t.Int(640).tag(sync=True)
    height = t.Int(480).tag(sync=True)
    camera = t.Dict().tag(sync=True)
    driver = t.Enum(DRIVERS, "browser").tag(sync=True)
    skins = t.List(t.List(t.Int())).tag(sync=True)
    palette = t.Bytes(b"").tag(sync=True)
    morph = t.Bytes(b"").tag(sync=True)

    def __init__(self, character, clip: str | None = None, options: dict | None = None, fps: float = 30.0,
                 rate: float = 30.0, view: dict | None = None, **traits):
        self._lock = threading.RLock()  # the player's step, _push and set_options, one at a time
        self._views: set[str] | None = None  # the front end's open views; None until one reports
        self._esm = frontend.bundle_text()
        self.character = character
        self.fps = float(fps)
        options = {"loop": "loop", **(options or {})}
        clip = character.with_motion(clip, options)
        baked = bake(character, clip, options, fps)
        self.stream = PaletteStream(character, options)
        self.player = Player(self, rate)
        view = dict(view or {})
        size = (traits.get("width", 640), traits.get("height", 480))
        first = baked.clips[0]["name"] if baked.clips else ""
        super().__init__(glb=baked.glb, clips=baked.clips, clip=first, loop=options["loop"],
                         camera=camera_state(character, first or None, size, **view),
                         skins=self.stream.skins(), **traits)
        self.on_msg(self._on_front_end)
        if self.driver == "python":
            self._push()
            self._follow_playing()

    # -- the Python-driven mode ------------------------------------------------------------------

    def clip_info(self) -> dict:
        return next((c for c in self.clips if c["name"] == self.clip), {"start": 0.0, "end": 0.0, "length": 0.0})

    def step(self, dt: float) -> None:
        """Advance the time by ``dt`` seconds (wrapped as the loop mode says) and send that frame."""
        with self._lock:
            info = self.clip_info()
            self.time = wrapped(self.time + dt, info["start"], info["length"], self.loop)

    def _push(self) -> None:
        with self._lock:
            palette, morph = self.stream.frame(self.clip or None, self.time)
            with self.hold_sync():
                self.palette, self.morph = palette, morph

    def streaming(self) -> bool:
        """Whether playing sends frames: the comm open and, once the front end has reported its views,
        at least one view showing the widget (a re-run cell's old output is gone: nothing to stream to)."""
        comm = self.comm
        if comm is None or getattr(comm, "_closed", False):
            return False
        return self._views is None or bool(self._views)

    def _on_front_end(self, _widget, content, _buffers) -> None:
        """A view of the front end opened or closed ({"event": "view", "id", "open"})."""
        if not isinstance(content, dict) or content.get("event") != "view":
            return
        views = set() if self._views is None else self._views
        (views.add if content.get("open") else views.discard)(str(content.get("id")))
        self._views = views
        self._follow_playing()

    @t.observe("time", "clip")
    def _on_time(self, _change) -> None:
        if self.driver == "python":
            self._push()

    @t.observe("driver", "playing")
    def _on_driver(self, _change) -> None:
        if self.driver == "python":
            self._push()
        self._follow_playing()

    def _follow_playing(self) -> None:
        if self.driver == "python" and self.playing and self.streaming():
            self.player.start()
        else:
            self.player.stop()

    def play(self) -> None:
        self.playing = True

    def pause(self) -> None:
        self.playing = False

    def set_options(self, **options) -> None:
        """Change the animation options (``shake={"amplitude": 0.3}``, ``speed=``, ...) live: the engines
        are rebuilt; in the browser driver the clips are baked again and re-sent."""
        with self._lock:
            merged = {**self.stream.options, **options}
            self.stream = PaletteStream(self.character, merged)
            if self.driver == "browser":
                baked = bake(self.character, self.clip or None, merged, self.fps)
                with self.hold_sync():
                    self.glb, self.clips = baked.glb, baked.clips
            else:
                self._push()

    def close(self) -> None:
        player = getattr(self, "player", None)  # None: __init__ failed (a bad option) before it was made
        if player is not None:
            player.stop()
        super().close()

    def save_html(self, path) -> None:
        """A standalone page of this widget (three.js inlined, the glTF embedded): opens offline."""
        from .page import write_page

        write_page(self, path)
