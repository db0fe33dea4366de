"""The window's pose cost per frame: Engine.evaluate(t, spring_dt, draw_only=True), as the window's
Clock.tick asks it, over the states the window plays most, with the path each took.

    .venv/bin/python tools/window_pose_bench.py [MODEL] [--frames F] [--json]

MODEL defaults to ../shared/models/gltf/threejs/Xbot.glb. Each state plays F frames at 60 fps;
the figure is the median (and the minimum) of the per-frame times, in ms. The machine is named
as `viewer bench --json` names it. To measure an older tree, run this file with PYTHONPATH set to
that tree (a `git archive` of it): the script imports whatever `viewer` it finds.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
XBOT = ROOT.parent / "shared" / "models" / "gltf" / "threejs" / "Xbot.glb"


def states(model):
    """(name, AnimState) pairs: one clip, a cross-fade, three clips blended, a clip with the shake."""
    from viewer.playback import schedule
    from viewer.playback.state import AnimState, shake_from_preset

    names = [c.name for c in model.clips if c.duration - c.start > 0.2]  # long enough to play
    names = [n for n in ("idle", "walk", "run") if n in names] or names  # Xbot's locomotion, where it has it
    a, b, c = (names[:3] * 3)[:3]
    yield f"{a} alone", AnimState(actions=schedule.play(a))
    yield f"{a} -> {b} cross-fade (mid-fade)", AnimState(
        actions=schedule.crossfade(model, schedule.play(a), b, -3.0, 8.0))
    yield f"{a} + {b} + {c} blended", AnimState(
        actions=schedule.blend(schedule.blend(schedule.play(a), b, 0.35), c, 0.3))
    yield f"{a} with arm-shake", AnimState(actions=schedule.play(a), shake_enabled=True,
                                           shake=shake_from_preset("arm-shake"))


def measure(model, state, frames: int) -> dict:
    from viewer.playback.engine import Engine

    engine = Engine(model, state)
    dt = 1.0 / 60.0
    for k in range(5):  # the kernel's first call loads (or compiles) it
        engine.evaluate(k * dt, spring_dt=dt, draw_only=True)
    times = np.empty(frames)
    for k in range(frames):
        start = time.perf_counter()
        engine.evaluate(k * dt, spring_dt=dt, draw_only=True)
        times[k] = time.perf_counter() - start
    return {"route": engine.route, "ms_median": round(float(np.median(times)) * 1e3, 4),
            "ms_min": round(float(times.min()) * 1e3, 4)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", nargs="?", default=str(XBOT))
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    from viewer.io import load

    model = load(args.model)
    rows = {name: measure(model, state, args.frames) for name, state in states(model)}
    try:
        from viewer.cli.bench_machine import machine

        where = machine()
    except ImportError:  # an older tree
        where = None
    if args.json:
        print(json.dumps({"model": Path(args.model).name, "frames": args.frames, "states": rows, "machine": where}))
    else:
        for name, r in rows.items():
            print(f"{name:40s} {r['ms_median']:8.4f} ms median ({r['ms_min']:.4f} min)  [{r['path']}]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
