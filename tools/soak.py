"""Memory soaks in one process: the Python API, the window's open path, a crowd's frames.

    python tools/soak.py --cycles 1000            # the API: the six shared models, 160x120
    python tools/soak.py --cycles 200 assets/skater.glb some.fbx
    python tools/soak.py --window 200             # the window opens every shared model in turn, 200 opens
    python tools/soak.py --crowd-frames 10000     # `viewer crowd` (its window) runs 10,000 frames
    python tools/soak.py --crowd-frames 10000 --headless   # the same loop headless, nothing written

--window drops each file on the real App (tools/soak_window.py; a private Xvfb where $DISPLAY is
unset), warm-up: one round of the files. --crowd-frames runs 100 instances of CesiumMan (or the
first model named) at 320x180 (tools/soak_crowd.py), warm-up: 600 frames.

Each cycle loads the next model, poses it at a time that moves with the cycle, renders one frame
and closes the character (``Character.close``, where the API has it; else it is just dropped).
Prints the resident set size after the warm-up cycles and at the end, and their ratio; exit
status 1 when the end is more than ``--limit`` times the warm-up level (the suite's soak test,
tests/render/test_soak.py, holds a short run to 1.25).
"""

from __future__ import annotations

import argparse
import gc
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

SHARED = ROOT / ".." / "shared" / "models"
MODELS = ("gltf/khronos/CesiumMan.glb", "gltf/threejs/Xbot.glb", "x/tiny.x", "fbx/mixamo.fbx",
          "bvh/01_01.bvh", "gltf/threejs/Horse.glb")


def rss_mb() -> float:
    """This process's resident set size (VmRSS), in MB."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def cycle(path: Path, k: int, size: tuple[int, int]) -> None:
    import viewer

    character = viewer.load(path)
    try:
        pose = character.pose(time=0.1 * (k % 10))
        viewer.render(character, pose, size=size)
    finally:
        close = getattr(character, "close", None)
        if close is not None:
            close()


def soak(paths: list[Path], cycles: int, warmup: int, size: tuple[int, int], every: int) -> tuple[float, float]:
    """RSS (MB) after ``warmup`` cycles and after all ``cycles``, printing the level every ``every``."""
    start = time.perf_counter()
    after_warmup = float("nan")
    for k in range(cycles):
        cycle(paths[k % len(paths)], k, size)
        done = k + 1
        if done == warmup:
            gc.collect()
            after_warmup = rss_mb()
            print(f"after warm-up ({warmup} cycles): {after_warmup:.0f} MB", flush=True)
        elif every and done % every == 0:
            print(f"{done} cycles: {rss_mb():.0f} MB ({time.perf_counter() - start:.0f} s)", flush=True)
    gc.collect()
    return after_warmup, rss_mb()


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("models", nargs="*", help=f"default: the six shared models under {SHARED}")
    p.add_argument("--cycles", type=int, default=1000)
    p.add_argument("--window", type=int, default=0, metavar="OPENS",
                   help="soak the window's open path instead: OPENS files opened in turn (default models: "
                        "every model file under ../shared/models)")
    p.add_argument("--crowd-frames", type=int, default=0, metavar="FRAMES",
                   help="soak `viewer crowd` instead: FRAMES frames of one crowd")
    p.add_argument("--headless", action="store_true", help="--crowd-frames: headless, not in the window")
    p.add_argument("--instances", type=int, default=100, help="--crowd-frames: the crowd's size")
    p.add_argument("--warmup", type=int, default=None,
                   help="default: two rounds of the models; --window one round; --crowd-frames 600")
    p.add_argument("--size", default=None, help="default 160x120 (the API), 640x360 (window), 320x180 (crowd)")
    p.add_argument("--every", type=int, default=100, help="print the level every N cycles (0: never)")
    p.add_argument("--limit", type=float, default=1.25, help="fail above this ratio of end to warm-up")
    return p.parse_args(argv)


def model_paths(args) -> list[Path]:
    if args.models:
        return [Path(m) for m in args.models]
    if args.crowd_frames:
        return [SHARED / "gltf/khronos/CesiumMan.glb"]
    if args.window:  # every model file in the shared folder, bad ones included (they leave the last one up)
        return sorted(p for p in SHARED.rglob("*") if p.suffix.lower() in (".gltf", ".glb", ".x", ".fbx", ".bvh"))
    return [SHARED / m for m in MODELS]


def run_soak(args, paths: list[Path]) -> tuple[float, float, str]:
    """(warm-up level, end level, what ran) of the soak the arguments ask for."""
    if args.window:
        from tools.soak_window import display, window_soak

        warmup = args.warmup or len(paths)
        with display():
            base, end, failed = window_soak(paths, args.window, warmup, rss_mb, size=args.size or "640x360",
                                            every=args.every)
        return base, end, f"{args.window} opens of {len(paths)} files ({failed} refused)"
    if args.crowd_frames:
        from tools.soak_crowd import crowd_soak
        from tools.soak_window import display

        w, h = (int(v) for v in (args.size or "320x180").lower().split("x"))
        with display():
            base, end = crowd_soak(paths[0], args.crowd_frames, args.warmup or 600, rss_mb, not args.headless,
                                   args.instances, (w, h), every=args.every * 10)
        return base, end, f"{args.crowd_frames} frames of {args.instances} x {paths[0].name}" + \
            (" headless" if args.headless else " in the window")
    w, h = (int(v) for v in (args.size or "160x120").lower().split("x"))
    base, end = soak(paths, args.cycles, args.warmup or 2 * len(paths), (w, h), args.every)
    return base, end, f"{args.cycles} cycles of {len(paths)} models"


def main(argv=None) -> int:
    args = parse(argv)
    paths = model_paths(args)
    missing = [str(m) for m in paths if not m.exists()]
    if missing or not paths:
        print(f"error: missing {', '.join(missing) or 'models'}", file=sys.stderr)
        return 2
    total = args.window or args.crowd_frames or args.cycles
    if args.warmup is not None and not 0 < args.warmup < total:
        print("error: --warmup must be between 1 and the run's length - 1", file=sys.stderr)
        return 2
    start = time.perf_counter()
    base, end, what = run_soak(args, paths)
    ratio = end / base
    print(f"end ({what}, {time.perf_counter() - start:.0f} s): {end:.0f} MB, {ratio:.2f}x the warm-up level")
    return 0 if ratio <= args.limit else 1

if __name__ == "__main__":
    sys.exit(main())
