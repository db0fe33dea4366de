"""The crowd kernel beside ozz-animation's SSE2 and AVX2 builds, in interleaved rounds.

    .venv/bin/python tools/peer_bench/crowd_rounds.py [--rounds R] [--instances N] [--frames F] [--json]

Per round, for 1 and 2 threads: `viewer bench MODEL --instances N --frames F --threads T --json`,
then `../shared/peers/ozz/bench` and `bench_x86-64-v3` on the same task (1000 CesiumMan, 300
frames by default; the rig dumped once with the peers' dump.py), so a noisy neighbour hits every
program alike; then one character (`--instances 1 --frames 3000`) of each. Prints the min and the
median over rounds of each program's per-frame median (ns per joint; ms per frame for one
character) and the machine (`viewer bench --json`'s "machine"). A build that cannot run here (an
illegal instruction) is reported and left out.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OZZ = ROOT.parent / "shared" / "peers" / "ozz"
MODEL = ROOT.parent / "shared" / "models" / "gltf" / "khronos" / "CesiumMan.glb"
VIEWER = [str(ROOT / ".venv" / "bin" / "python"), "-m", "viewer", "bench"]
OZZ_BUILDS = {"ozz 0.16 SSE2 (bench)": "bench", "ozz 0.16 AVX2 (bench_x86-64-v3)": "bench_x86-64-v3"}


def run_json(cmd: list[str]) -> dict | None:
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    lines = [x for x in r.stdout.splitlines() if x.startswith("{")]
    if r.returncode != 0 or not lines:
        print(f"  failed ({r.returncode}): {' '.join(cmd)}", file=sys.stderr)
        return None
    return json.loads(lines[-1])


def commands(model: Path, rig: Path, n: int, frames: int) -> dict[str, list[str]]:
    progs = {}
    for t in (1, 2):
        progs[f"viewer, {t} thread(s), {n}"] = VIEWER + [str(model), "--instances", str(n), "--frames", str(frames),
                                                        "--threads", str(t), "--json"]
        for name, exe in OZZ_BUILDS.items():
            progs[f"{name}, {t} thread(s), {n}"] = [str(OZZ / exe), "txt", str(rig), str(n), str(frames), str(t)]
    progs["viewer, one character"] = VIEWER + [str(model), "--instances", "1", "--frames", "3000", "--json"]
    for name, exe in OZZ_BUILDS.items():
        progs[f"{name}, one character"] = [str(OZZ / exe), "txt", str(rig), "1", "3000", "1"]
    return progs


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", default=str(MODEL))
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--instances", type=int, default=1000)
    p.add_argument("--frames", type=int, default=300)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    rig = Path(tempfile.gettempdir()) / f"ozz_rig_{Path(args.model).stem}.txt"
    if not rig.exists():
        subprocess.run([sys.executable, str(OZZ / "dump.py"), args.model, str(rig)], check=True, capture_output=True)
    progs = commands(Path(args.model), rig, args.instances, args.frames)
    got: dict[str, list[float]] = {name: [] for name in progs}
    machine = None
    for _ in range(args.rounds):
        for name, cmd in progs.items():
            out = run_json(cmd)
            if out is None:
                continue
            machine = out.get("machine", machine)
            got[name].append(out["ms_per_frame_median"] if name.endswith("one character") else out["ns_per_joint"])
    table = {name: {"min": min(v), "median": statistics.median(v), "rounds": v} for name, v in got.items() if v}
    if args.json:
        print(json.dumps({"machine": machine, "table": table, "commands": {k: " ".join(v) for k, v in progs.items()}}))
        return 0
    print(f"machine: {json.dumps(machine)}")
    for name, r in table.items():
        unit = "ms/frame" if name.endswith("one character") else "ns/joint"
        print(f"{name:52s} min {r['min']:9.4f}  median {r['median']:9.4f} {unit}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
