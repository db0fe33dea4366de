"""`viewer audit` throughput beside the peers a user would reach for, on the same files, in one run.

    .venv/bin/python tools/peer_bench/audit_bench.py [--copies N] [--rounds R]

The library is tools/make_audit_library.py's (the shared models' broken copies and N clean copies,
joints renamed) under $PEER_BENCH_DIR. Each round, interleaved so a noisy neighbour hits all alike:

- `viewer audit --thumbnails still --no-resume` with --jobs 1 and --jobs 2 (every file);
- f3d (PyPI `f3d`, its Python engine on EGL) making one 192x192 thumbnail per file in a process of
  its own, as desktop thumbnailers run it, one at a time and two at a time (the files f3d reads:
  glTF, FBX, .x; it has no BVH reader);
- the Khronos glTF-Validator (npm `gltf-validator`) on the glTF files, in one node process.

The peers are installed into $PEER_BENCH_DIR (default /tmp/viewer-peer-bench), never into the
project. Prints a table and one JSON line.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BENCH = Path(os.environ.get("PEER_BENCH_DIR", "/tmp/viewer-peer-bench"))
F3D_READS = (".glb", ".gltf", ".fbx", ".x")
F3D_SCRIPT = """import sys
import f3d
f3d.Engine.autoload_plugins()
engine = f3d.Engine.create_egl()
engine.window.size = 192, 192
engine.scene.add(sys.argv[1])
engine.window.render_to_image().save(sys.argv[2])
"""


def cpu() -> dict:
    text = Path("/proc/cpuinfo").read_text()
    model = next((ln.split(":", 1)[1].strip() for ln in text.splitlines() if ln.startswith("model name")), "?")
    flags = set(next((ln.split(":", 1)[1].split() for ln in text.splitlines() if ln.startswith("flags")), []))
    return {"model": model, "cores": os.cpu_count(),
            "vector": [f for f in ("sse2", "avx", "avx2", "avx512f") if f in flags]}


def install_peers() -> tuple[Path, Path]:
    venv = BENCH / "f3dvenv"
    if not (venv / "bin" / "python").exists():
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "f3d"], check=True)
    if not (BENCH / "gltfv" / "node_modules" / "gltf-validator").exists():
        subprocess.run(["npm", "install", "--silent", "--no-audit", "--no-fund", "--prefix", str(BENCH / "gltfv"),
                        "gltf-validator"], check=True)
    script = BENCH / "f3d_thumb.py"
    script.write_text(F3D_SCRIPT)
    return venv / "bin" / "python", script


def library(copies: int) -> list[Path]:
    folder = BENCH / f"audit_library_{copies}"
    if not (folder / "manifest.json").exists():
        sys.path.insert(0, str(ROOT / "tools"))
        from make_audit_library import build

        build(folder, ROOT.parent / "shared" / "models", copies=copies)
    return sorted(p for p in folder.rglob("*") if p.suffix.lower() in (".glb", ".gltf", ".fbx", ".x", ".bvh"))


def time_audit(folder: Path, jobs: int) -> float:
    out = Path(tempfile.mkdtemp(prefix="audit-bench-"))
    t0 = time.perf_counter()
    subprocess.run([str(ROOT / ".venv" / "bin" / "viewer"), "audit", str(folder), "--out", str(out), "--jobs",
                    str(jobs), "--thumbnails", "still", "--no-resume", "--quiet", "--fail-on", "never"],
                   check=True, stdout=subprocess.DEVNULL)
    seconds = time.perf_counter() - t0
    shutil.rmtree(out)
    return seconds


def time_f3d(python: Path, script: Path, files: list[Path], parallel: int) -> tuple[float, int]:
    out = Path(tempfile.mkdtemp(prefix="f3d-bench-"))

    def one(k_path):
        k, path = k_path
        done = subprocess.run([str(python), str(script), str(path), str(out / f"{k}.png")],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return done.returncode == 0

    t0 = time.perf_counter()
    with ThreadPoolExecutor(parallel) as pool:
        ok = sum(pool.map(one, enumerate(files)))
    seconds = time.perf_counter() - t0
    shutil.rmtree(out)
    return seconds, ok


def time_validator(files: list[Path]) -> float:
    t0 = time.perf_counter()
    subprocess.run(["node", str(ROOT / "tools" / "peer_bench" / "gltf_validate.mjs"), *map(str, files)], check=True,
                   stdout=subprocess.DEVNULL, env=dict(os.environ, PEER_BENCH_DIR=str(BENCH)))
    return time.perf_counter() - t0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--copies", type=int, default=4, help="clean copies of the shared set (default 4)")
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args()
    python, script = install_peers()
    files = library(args.copies)
    folder = BENCH / f"audit_library_{args.copies}"
    f3d_files = [f for f in files if f.suffix.lower() in F3D_READS]
    gltf_files = [f for f in files if f.suffix.lower() in (".glb", ".gltf")]
    times: dict[str, list[float]] = {k: [] for k in ("audit_1", "audit_2", "f3d_1", "f3d_2", "validator")}
    f3d_ok = 0
    for _ in range(args.rounds):
        times["audit_1"].append(time_audit(folder, 1))
        times["audit_2"].append(time_audit(folder, 2))
        seconds, f3d_ok = time_f3d(python, script, f3d_files, 1)
        times["f3d_1"].append(seconds)
        times["f3d_2"].append(time_f3d(python, script, f3d_files, 2)[0])
        times["validator"].append(time_validator(gltf_files))
    median = {k: statistics.median(v) for k, v in times.items()}
    counts = {"audit_1": len(files), "audit_2": len(files), "f3d_1": len(f3d_files), "f3d_2": len(f3d_files),
              "validator": len(gltf_files)}
    label = {"audit_1": "viewer audit --jobs 1 (checks + still)", "audit_2": "viewer audit --jobs 2 (checks + still)",
             "f3d_1": "f3d, a process per thumbnail, 1 at a time", "f3d_2": "f3d, a process per thumbnail, 2 at a time",
             "validator": "glTF-Validator (node), glTF files only"}
    info = cpu()
    print(f"CPU: {info['model']}, {info['cores']} cores, {'/'.join(info['vector'])}; {args.rounds} rounds, medians")
    print(f"{'program':48} {'files':>6} {'seconds':>8} {'files/s':>8}")
    for k in times:
        print(f"{label[k]:48} {counts[k]:6d} {median[k]:8.2f} {counts[k] / median[k]:8.2f}")
    print(f"f3d made {f3d_ok} of {len(f3d_files)} thumbnails")
    print(json.dumps({"cpu": info, "rounds": args.rounds, "files": counts, "median_s": median, "all_s": times}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
