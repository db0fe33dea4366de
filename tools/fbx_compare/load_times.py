"""Whole FBX loads (parent + worker), timed: `python tools/fbx_compare/load_times.py FILE... [--repeats N]`.

Prints one JSON line per file: the median over N loads (after one warm-up load) of the wall time
and of the CPU time of this process and its children together (the ufbx worker is a child), and
the keys the worker added between the curves' own. CPU is the steadier figure on a shared machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from viewer.io import load  # noqa: E402


def cpu_s() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def time_loads(path: Path, repeats: int) -> dict:
    model = load(path)  # warm: imports, the file cache
    walls, cpus = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), cpu_s()
        load(path)
        cpus.append(cpu_s() - c)
        walls.append(time.perf_counter() - w)
    return {"file": path.name, "repeats": repeats, "cpu_s": round(statistics.median(cpus), 3),
            "wall_s": round(statistics.median(walls), 3), "keys_added": model.source.get("curve_keys_added"),
            "load_average": round(os.getloadavg()[0], 2)}


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("files", nargs="+", type=Path)
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args(argv)
    for path in args.files:
        print(json.dumps(time_loads(path, args.repeats)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
