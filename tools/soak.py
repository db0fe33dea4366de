"""A memory soak of the Python API: load, pose and render a rotation of models in one process.

    python tools/soak.py --cycles 1000            # the six shared models, 160x120
    python tools/soak.py --cycles 200 assets/skater.glb some.fbx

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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("models", nargs="*", help=f"default: the six shared models under {SHARED}")
    p.add_argument("--cycles", type=int, default=1000)
    p.add_argument("--warmup", type=int, default=None, help="default: two rounds of the models")
    p.add_argument("--size", default="160x120")
    p.add_argument("--every", type=int, default=100, help="print the level every N cycles (0: never)")
    p.add_argument("--limit", type=float, default=1.25, help="fail above this ratio of end to warm-up")
    args = p.parse_args(argv)
    paths = [Path(m) for m in args.models] or [SHARED / m for m in MODELS]
    missing = [str(m) for m in paths if not m.exists()]
    if missing:
        print(f"error: missing {', '.join(missing)}", file=sys.stderr)
        return 2
    warmup = args.warmup if args.warmup is not None else 2 * len(paths)
    if not 0 < warmup < args.cycles:
        print("error: --warmup must be between 1 and --cycles - 1", file=sys.stderr)
        return 2
    w, h = (int(v) for v in args.size.lower().split("x"))
    start = time.perf_counter()
    base, end = soak(paths, args.cycles, warmup, (w, h), args.every)
    ratio = end / base
    print(f"end ({args.cycles} cycles of {len(paths)} models, {time.perf_counter() - start:.0f} s): "
          f"{end:.0f} MB, {ratio:.2f}x the warm-up level")
    return 0 if ratio <= args.limit else 1


if __name__ == "__main__":
    sys.exit(main())
