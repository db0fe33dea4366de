"""The benchmark table of the README in one run: the viewer's crowd kernel beside ozz-animation,
three.js and Panda3D on the same task, at 1 and 2 threads, and the crowd render beside Panda3D's.

    .venv/bin/python tools/peer_bench/table.py [MODEL] [--repeats R] [--skip-render] [--json]

Each figure is the median of R runs (default 5) of each program's own per-frame median, runs
interleaved so a noisy neighbour hits every program alike; the spread (min..max of the R run
medians) is printed beside it. Peers: ozz from ../shared/peers/ozz (its prebuilt bench_native,
never copied here), three.js and Panda3D installed by run.sh into $PEER_BENCH_DIR
(default /tmp/viewer-peer-bench); a missing peer is reported as such and skipped.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OZZ = ROOT.parent / "shared" / "peers" / "ozz"
WORK = Path(os.environ.get("PEER_BENCH_DIR", "/tmp/viewer-peer-bench"))
VIEWER = [str(ROOT / ".venv" / "bin" / "python"), "-m", "viewer"]


def run_json(cmd: list[str], cwd=None) -> dict | None:
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=900)
    lines = [x for x in r.stdout.splitlines() if x.startswith("{")]
    if r.returncode != 0 or not lines:
        print(f"  failed: {' '.join(cmd[:6])} ...: {r.stderr.strip().splitlines()[-1:] or r.returncode}",
              file=sys.stderr)
        return None
    return json.loads(lines[-1])


def cpu_programs(model: str) -> dict[str, tuple[list[str], str | None]]:
    """name -> (command, cwd) for the CPU task at 1000 and 1 instances."""
    progs = {}
    for n, frames in ((1000, 300), (1, 3000)):
        for t in (1, 2):
            progs[f"viewer kernel, {t} thread{'s' * (t > 1)}, {n}"] = (
                VIEWER + ["bench", model, "--instances", str(n), "--frames", str(frames), "--threads", str(t),
                          "--json"], None)
    progs["viewer numpy reference, 1000"] = (VIEWER + ["bench", model, "--instances", "1000", "--frames", "40",
                                                       "--backend", "numpy", "--json"], None)
    ozz_txt = WORK / "ozz_rig.txt"
    if (OZZ / "bench_native").exists():
        if not ozz_txt.exists():
            WORK.mkdir(parents=True, exist_ok=True)
            subprocess.run([sys.executable, str(OZZ / "dump.py"), model, str(ozz_txt)], check=True)
        for n, frames in ((1000, 300), (1, 3000)):
            for t in (1, 2):
                progs[f"ozz-animation 0.16 (-march=native), {t} thread{'s' * (t > 1)}, {n}"] = (
                    [str(OZZ / "bench_native"), "txt", str(ozz_txt), str(n), str(frames), str(t)], None)
    if (WORK / "node_modules" / "three").exists() and shutil.which("node"):
        subprocess.run(VIEWER[:1] + [str(ROOT / "tools/peer_bench/export_rig.py"), model, str(WORK / "rig.json")],
                       check=True, capture_output=True)
        shutil.copy(ROOT / "tools/peer_bench/three_bench.mjs", WORK)
        for n, frames in ((1000, 150), (1, 1500)):
            progs[f"three.js 0.170, {n}"] = (["node", "three_bench.mjs", "rig.json", str(n), str(frames)], str(WORK))
    panda = WORK / "venv" / "bin" / "python"
    if panda.exists():
        for n, frames in ((1000, 75), (1, 750)):
            progs[f"Panda3D 1.10 (no shake), {n}"] = (
                [str(panda), str(ROOT / "tools/peer_bench/panda3d_bench.py"), model, "--instances", str(n),
                 "--frames", str(frames)], None)
    return progs


def render_programs(model: str, instances: int) -> dict[str, tuple[list[str], str | None]]:
    progs = {f"viewer crowd render, {instances}": (
        VIEWER + ["bench", model, "--render", "--instances", str(instances), "--frames", "40", "--msaa", "0",
                  "--readback", "--json"], None)}
    panda = WORK / "venv" / "bin" / "python"
    if panda.exists():
        progs[f"Panda3D render (Actors, hardware skinning), {instances}"] = (
            [str(panda), str(ROOT / "tools/peer_bench/panda3d_render_bench.py"), model, "--instances",
             str(instances), "--frames", "40"], None)
    return progs


def measure(progs: dict, repeats: int, key: str) -> dict[str, list[float]]:
    results: dict[str, list[float]] = {name: [] for name in progs}
    for r in range(repeats):
        for name, (cmd, cwd) in progs.items():
            out = run_json(cmd, cwd)
            if out is not None and key in out:
                results[name].append(float(out[key]))
        print(f"  round {r + 1}/{repeats} done", file=sys.stderr)
    return results


def table(results: dict[str, list[float]], unit: str) -> list[str]:
    rows = [f"| program | median {unit} | spread over runs |", "|---|---:|---:|"]
    for name, vals in results.items():
        if vals:
            rows.append(f"| {name} | {np.median(vals):.2f} | {min(vals):.2f} .. {max(vals):.2f} (n={len(vals)}) |")
        else:
            rows.append(f"| {name} | not run | |")
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model", nargs="?", default=str(ROOT.parent / "shared/models/gltf/khronos/CesiumMan.glb"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--instances", type=int, default=100, help="crowd render instances")
    ap.add_argument("--skip-render", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cpu = measure(cpu_programs(args.model), args.repeats, "ns_per_joint")
    out = {"cpu_ns_per_joint": cpu}
    lines = ["CPU task (sample 2 clips, blend, shake, hierarchy, palettes), ns per joint per frame:",
             *table(cpu, "ns/joint")]
    if not args.skip_render:
        render = measure(render_programs(args.model, args.instances), args.repeats, "ms_per_frame_median")
        out["render_ms_per_frame"] = render
        lines += ["", "Crowd render, 1280x720, pixels read back, ms per frame:", *table(render, "ms/frame")]
    print(json.dumps(out) if args.json else "\n".join(lines))


if __name__ == "__main__":
    main()
