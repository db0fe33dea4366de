"""The viewer in a real window for the tests: Xvfb, driven with xdotool like a user would.

The app writes where its named widgets are and its session (--layout-dump), so
the tests click the actual amplitude slider instead of a guessed pixel and read
back what changed. Tests that use it skip only where Xvfb or xdotool is truly
absent (`make test` installs both).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.conftest import ROOT

BUNDLED = ROOT / "assets" / "skater.glb"

needs_x = pytest.mark.skipif(not (shutil.which("Xvfb") and shutil.which("xdotool")),
                             reason="Xvfb or xdotool not installed (make test installs them)")


@pytest.fixture(scope="module")
def display():
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x760x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    number = b""
    deadline = time.time() + 20
    while not number.endswith(b"\n") and time.time() < deadline:
        chunk = os.read(r, 16)
        if not chunk:
            break
        number += chunk
    os.close(r)
    if not number.strip():
        proc.kill()
        pytest.skip("Xvfb did not start")
    yield f":{number.decode().strip()}"
    proc.terminate()
    proc.wait(timeout=10)


class Viewer:
    def __init__(self, display: str, tmp: Path, *args: str, session: bool = False, still_msaa: bool = False,
                 size: str | None = "1280x720"):
        """``session``: let the app read and write its session (under tmp/config); off, --no-session.
        ``still_msaa``: keep the app's anti-aliasing of still frames, which otherwise is off so that
        a screenshot's pixels do not depend on how many frames it came after a change.
        ``size``: the --size given; None gives none (the session's, or the default)."""
        self.display, self.tmp = display, tmp
        self.layout_path = tmp / "layout.json"
        self.shots = tmp / "shots"
        self.env = dict(os.environ, DISPLAY=display, XDG_CONFIG_HOME=str(tmp / "config"))
        self.log = open(tmp / "viewer.log", "w+")
        self.layout_path.unlink(missing_ok=True)  # a second viewer in the same folder: not the first's rects
        # the pointer where the window will be, so the window has the keyboard from its first frame
        subprocess.run(["xdotool", "mousemove", "900", "400"], env=self.env, check=True, timeout=20)
        flags = ([] if session else ["--no-session"]) + ([] if still_msaa else ["--still-msaa", "0"])
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "viewer", *args, *flags, "--layout-dump", str(self.layout_path),
             "--screenshot-dir", str(self.shots), *(["--size", size] if size else [])],
            env=self.env, stdout=self.log, stderr=subprocess.STDOUT, cwd=tmp)
        self.wait(lambda: self.layout_path.exists() and "amplitude" in self.layout(), 60, "the panel")
        self.wait(lambda: self.layout()["__shown__"].get("frames drawn", 0) >= 5, 30, "the layout to settle")
        self.xdo("mousemove", "900", "400")  # the pointer over the window gives it the keyboard

    def wait(self, cond, timeout: float, what: str):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"viewer exited ({self.proc.returncode}) waiting for {what}:\n{self.output()}")
            try:
                if cond():
                    return
            except (OSError, ValueError):
                pass
            time.sleep(0.1)
        raise AssertionError(f"timed out waiting for {what}:\n{self.output()}")

    def output(self) -> str:
        if not self.log.closed:
            self.log.flush()
        return (self.tmp / "viewer.log").read_text()

    def layout(self) -> dict:
        return json.loads(self.layout_path.read_text())

    def state(self) -> dict:
        """The session the app would save now (model, state, camera, view, panel), as of its last frame."""
        self.settle(2)
        return self.layout()["__state__"]

    def scene_rect(self) -> tuple[int, int, int, int]:
        """The 3D view's rect (x0, y0, x1, y1) in window pixels."""
        return tuple(int(round(v)) for v in self.layout()["scene"])

    def scene(self, img: np.ndarray) -> np.ndarray:
        x0, y0, x1, y1 = self.scene_rect()
        return img[y0:y1, x0:x1]

    def frames_drawn(self) -> int:
        try:
            return int(self.layout()["__shown__"].get("frames drawn", 0))
        except (OSError, ValueError, KeyError):
            return 0

    def settle(self, frames: int = 3, timeout: float = 15.0):
        """Wait until the app has drawn ``frames`` more frames (on a loaded machine a frame can
        take a second: a fixed sleep would read the layout of a frame before the event)."""
        start, deadline = self.frames_drawn(), time.time() + timeout
        time.sleep(0.05)
        while self.frames_drawn() < start + frames and time.time() < deadline and self.proc.poll() is None:
            time.sleep(0.03)

    def xdo(self, *args: str):
        subprocess.run(["xdotool", *args], env=self.env, check=True, timeout=20)
        time.sleep(0.12)
        self.settle()  # let a few frames see the event

    def chord(self, modifier: str, key: str):
        """A modifier held the way a hand holds it (over a few frames), not xdotool's 12 ms burst."""
        self.xdo("keydown", modifier)
        self.xdo("key", key)
        self.xdo("keyup", modifier)

    def drag(self, x0: int, y0: int, x1: int, y1: int, button: str = "1", steps: int = 6):
        """Press, move in steps (ImGui needs frames between moves to see a drag), release."""
        self.xdo("mousemove", str(x0), str(y0))
        self.xdo("mousedown", button)
        for k in range(1, steps + 1):
            self.xdo("mousemove", str(x0 + (x1 - x0) * k // steps), str(y0 + (y1 - y0) * k // steps))
        self.xdo("mouseup", button)

    def centre(self, name: str) -> tuple[int, int]:
        self.reveal(name)
        x0, y0, x1, y1 = self.layout()[name]
        return int((x0 + x1) / 2), int((y0 + y1) / 2)

    def reveal(self, name: str):
        """Scroll the panel with the wheel, as a user would, until the widget is in view."""
        if name.split(" ")[0] in ("menu", "notice", "browser", "timeline", "scene", "panel"):
            return  # not the panel's
        for _ in range(40):
            rects = self.layout()
            panel, rect = rects.get("panel"), rects[name]
            if panel is None or rect[0] >= panel[2]:  # not in the panel
                return
            if rect[1] < panel[1] + 4:
                button = "4"  # wheel up
            elif rect[3] > panel[3] - 4:
                button = "5"
            else:
                return
            self.xdo("mousemove", str(int(panel[0] + 30)), str(int((panel[1] + panel[3]) / 2)))
            self.xdo("click", button)

    def type_into_slider(self, name: str, value: str):
        """Ctrl+click turns an ImGui slider into a text field: type the value, Enter."""
        x, y = self.centre(name)
        self.xdo("mousemove", str(x), str(y))
        self.xdo("keydown", "ctrl", "click", "1", "keyup", "ctrl")
        self.chord("ctrl", "a")
        self.xdo("type", value)
        self.xdo("key", "Return")
        self.xdo("mousemove", "900", "400")

    def click(self, name: str):
        x, y = self.centre(name)
        self.xdo("mousemove", str(x), str(y))
        self.xdo("click", "1")
        self.xdo("mousemove", "900", "400")

    def menu(self, *labels: str):
        """Open a menu and pick an item: File > Reset to defaults is menu("File", "Reset to defaults")."""
        for k, label in enumerate(labels):
            name = f"menu {label}"
            if k:
                self.wait(lambda name=name: name in self.layout(), 10, name)
            x, y = self.centre(name)
            self.xdo("mousemove", str(x), str(y))
            self.xdo("click", "1")
        self.xdo("mousemove", "900", "400")

    def open_path(self, path):
        """Type a path into the panel's "open path" field and press Enter."""
        self.click("open path")
        time.sleep(0.5)  # the field takes the keyboard on the frame after the click
        self.chord("ctrl", "a")  # replace what an earlier open left in the field (held, as a hand does)
        self.xdo("type", str(path))
        self.xdo("key", "Return")
        self.xdo("mousemove", "900", "400")

    def screenshot(self) -> np.ndarray:
        before = set(self.shots.glob("*.png")) if self.shots.exists() else set()
        self.xdo("key", "F12")
        self.wait(lambda: len(set(self.shots.glob("*.png")) - before) == 1, 20, "a screenshot")
        path = (set(self.shots.glob("*.png")) - before).pop()
        time.sleep(0.2)
        return np.asarray(Image.open(path).convert("RGB"))

    def quit(self) -> int:
        self.chord("ctrl", "q")
        try:
            return self.proc.wait(timeout=20)
        finally:
            self.log.close()

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


