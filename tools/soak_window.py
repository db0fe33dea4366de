"""The window's open path in a soak: the real App (glfw window, ImGui panel) opening files in turn.

Each file is handed to the app as a drop (what a user dragging a file onto the window does) and
the next frame opens it through App.open, then draws a few more frames. A bad file leaves the
last model on screen, as it would for a user. Needs a display: a private Xvfb is started when
$DISPLAY is unset. The recent-files list and the session go to a throw-away config folder.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from tools.soak_milestones import Milestones


@contextlib.contextmanager
def display():
    """$DISPLAY as it is, or a private Xvfb for the length of the block."""
    if os.environ.get("DISPLAY") or not shutil.which("Xvfb"):
        yield os.environ.get("DISPLAY")
        return
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x760x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    number = b""
    while not number.endswith(b"\n"):
        chunk = os.read(r, 16)
        if not chunk:
            break
        number += chunk
    os.close(r)
    os.environ["DISPLAY"] = f":{number.decode().strip()}"
    try:
        yield os.environ["DISPLAY"]
    finally:
        del os.environ["DISPLAY"]
        proc.terminate()
        proc.wait(timeout=10)


def make_app(first: Path, size: str):
    """The viewer's App on ``first``, built as `viewer open FILE --no-session --size SIZE` builds it."""
    from viewer.app import App
    from viewer.cli import open_viewer
    from viewer.cli.anim_options import engine_for
    from viewer.cli.common import load_model
    from viewer.cli.shot import parse_size

    p = argparse.ArgumentParser()
    open_viewer.add_arguments(p)
    args = p.parse_args([str(first), "--no-session", "--size", size])
    args.window_size = parse_size(args.size)
    model = load_model(args.model, args, report_warnings=False)
    engine = engine_for(model, args, default_mode="loop")
    return App(model, engine.state, args)


def window_soak(paths: list[Path], opens: int, warmup: int, rss_mb, frames: int = 3, size: str = "640x360",
                every: int = 50) -> tuple[float, float, int]:
    """RSS (MB) after ``warmup`` opens and after all ``opens``, and how many opens failed."""
    os.environ["XDG_CONFIG_HOME"] = tempfile.mkdtemp(prefix="viewer-soak-")  # recent files, session
    app = make_app(paths[0], size)
    marks, failed = Milestones(rss_mb, warmup, every, "opens"), 0
    try:
        for k in range(opens):
            path = paths[(k + 1) % len(paths)]
            app._drops.append(str(path))  # the window's drop callback does this
            with contextlib.redirect_stdout(io.StringIO()):  # its "opened FILE" lines
                for _ in range(frames):
                    app.frame(1 / 60)
            failed += app.session.model.path != path
            marks.step(k)
    finally:
        app.shutdown()
    return marks.warm, marks.final(), failed
