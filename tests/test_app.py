"""The viewer in a real window: Xvfb, driven with xdotool like a user would.

The app writes where its named widgets are (--layout-dump), so the tests click
the actual amplitude slider instead of a guessed pixel. They skip only where
Xvfb or xdotool is truly absent (`make test` installs both).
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
PANEL = 390  # the panel's width in pixels at scale 1: the scene is right of it

pytestmark = pytest.mark.skipif(not (shutil.which("Xvfb") and shutil.which("xdotool")),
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
    def __init__(self, display: str, tmp: Path, *args: str):
        self.display, self.tmp = display, tmp
        self.layout_path = tmp / "layout.json"
        self.shots = tmp / "shots"
        self.env = dict(os.environ, DISPLAY=display, XDG_CONFIG_HOME=str(tmp / "config"))
        self.log = open(tmp / "viewer.log", "w+")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "viewer", *args, "--layout-dump", str(self.layout_path), "--screenshot-dir",
             str(self.shots), "--size", "1280x720"],
            env=self.env, stdout=self.log, stderr=subprocess.STDOUT, cwd=tmp)
        self.wait(lambda: self.layout_path.exists() and "amplitude" in self.layout(), 60, "the panel")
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

    def xdo(self, *args: str):
        subprocess.run(["xdotool", *args], env=self.env, check=True, timeout=20)
        time.sleep(0.35)  # let a few frames see the event

    def centre(self, name: str) -> tuple[int, int]:
        x0, y0, x1, y1 = self.layout()[name]
        return int((x0 + x1) / 2), int((y0 + y1) / 2)

    def type_into_slider(self, name: str, value: str):
        """Ctrl+click turns an ImGui slider into a text field: type the value, Enter."""
        x, y = self.centre(name)
        self.xdo("mousemove", str(x), str(y))
        self.xdo("keydown", "ctrl", "click", "1", "keyup", "ctrl")
        self.xdo("key", "ctrl+a")
        self.xdo("type", value)
        self.xdo("key", "Return")
        self.xdo("mousemove", "900", "400")

    def click(self, name: str):
        x, y = self.centre(name)
        self.xdo("mousemove", str(x), str(y))
        self.xdo("click", "1")
        self.xdo("mousemove", "900", "400")

    def open_path(self, path):
        """Type a path into the panel's "open path" field and press Enter."""
        self.click("open path")
        time.sleep(0.5)  # the field takes the keyboard on the frame after the click
        self.xdo("key", "ctrl+a")  # replace what an earlier open left in the field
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
        self.xdo("key", "Escape")
        try:
            return self.proc.wait(timeout=20)
        finally:
            self.log.close()

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def scene(img: np.ndarray) -> np.ndarray:
    return img[24:, PANEL:]


def test_shake_slider_changes_the_frame_and_zero_amplitude_equals_no_shake(display, tmp_path):
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "ride", "--time", "0.53", "--paused",
               "--shake", "arm-shake")
    try:
        v.type_into_slider("amplitude", "0")
        still = v.screenshot()
        v.type_into_slider("amplitude", "1.5")
        shaken = v.screenshot()
        v.click("shake")  # the shake off altogether
        plain = v.screenshot()
        assert still.shape == (720, 1280, 3)
        np.testing.assert_array_equal(scene(still), scene(plain))  # amplitude 0 is no shake at all
        changed = np.abs(scene(shaken).astype(int) - scene(plain).astype(int)).max(axis=2) > 16
        assert changed.mean() > 0.002, "raising the amplitude did not move the character"
        assert v.quit() == 0
    finally:
        v.kill()


def test_a_broken_file_leaves_the_window_and_the_model(display, tmp_path):
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00\xff\xff\x00\x00" + b"\x00" * 16)
    v = Viewer(display, tmp_path, str(BUNDLED), "--clip", "walk", "--time", "0.2", "--paused")
    try:
        before = v.screenshot()
        v.open_path(broken)
        v.wait(lambda: "error: broken.glb: truncated GLB" in v.output(), 20, "the error message")
        after = v.screenshot()
        np.testing.assert_array_equal(scene(before), scene(after))  # still the skater, same frame
        fifo = tmp_path / "pipe.x"  # hostile input (issue 9): reading it would block the window forever
        os.mkfifo(fifo)
        v.open_path(fifo)
        v.wait(lambda: "error: pipe.x: " in v.output() and "not a regular file" in v.output(), 20, "the FIFO's error")
        np.testing.assert_array_equal(scene(before), scene(v.screenshot()))
        assert v.proc.poll() is None
        assert v.quit() == 0
    finally:
        v.kill()
    assert "Traceback" not in v.output()


def test_opening_a_good_file_switches_the_model(display, tmp_path):
    from tests.render.models import twisted_pair

    other = tmp_path / "twist.glb"
    twisted_pair(other)
    v = Viewer(display, tmp_path, str(BUNDLED), "--paused")
    try:
        before = v.screenshot()
        v.open_path(other)
        v.wait(lambda: f"opened {other}" in v.output(), 20, "the new model")
        after = v.screenshot()
        assert (np.abs(scene(before).astype(int) - scene(after).astype(int)).max(axis=2) > 16).mean() > 0.01
        assert v.quit() == 0
    finally:
        v.kill()
