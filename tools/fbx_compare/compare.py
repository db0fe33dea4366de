"""Compare FBX libraries on the same files: load time, what they expose, and how they fail.

Each candidate runs in its own child process per file (a crash is a result here, not the end of
the run). Install the candidates into scratch venvs first, one per package (pyufbx and ufbx both
install a module named ``ufbx``):
    for p in ufbx pyufbx pufbx; do python3 -m venv /tmp/fbx_$p; /tmp/fbx_$p/bin/pip install numpy $p; done
    python3 tools/fbx_compare/compare.py ../shared/models/fbx/*.fbx
"""

import json
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

PROBE = {
    "ufbx": """
import ufbx, time, sys, json
ts = []
for _ in range(5):
    t = time.perf_counter(); s = ufbx.load_file(sys.argv[1], target_axes=ufbx.axes_right_handed_y_up,
                                                target_unit_meters=1.0); ts.append(time.perf_counter() - t)
w = sum(len(c.weights) for d in s.skin_deformers for c in d.clusters)
print(json.dumps({"load_s": sorted(ts)[2], "nodes": len(s.nodes), "meshes": len(s.meshes),
      "stacks": len(s.anim_stacks), "skin_weights": w, "blend_shapes": len(s.blend_shapes)}), flush=True)
""",
    "pyufbx": """
import ufbx, time, sys, json
ts = []
for _ in range(5):
    t = time.perf_counter(); s = ufbx.load_file(sys.argv[1]); ts.append(time.perf_counter() - t)
w = sum(c.num_weights for d in s.skin_deformers for c in d.clusters)
print(json.dumps({"load_s": sorted(ts)[2], "nodes": len(s.nodes), "meshes": len(s.meshes),
      "stacks": len(s.anim_stacks), "skin_weights": w, "blend_shapes": len(s.blend_shapes),
      "note": "no per-cluster vertex/weight arrays, no animation evaluation, no load options"}), flush=True)
""",
    "pufbx": """
import pufbx, time, sys, json
ts = []
for _ in range(5):
    t = time.perf_counter(); s = pufbx.load_fbx(sys.argv[1]); ts.append(time.perf_counter() - t)
print(json.dumps({"load_s": sorted(ts)[2], "nodes": s.num_nodes, "meshes": s.num_meshes,
      "stacks": s.num_anim_stacks, "skin_clusters": s.num_skin_clusters, "blend_shapes": s.num_blend_shapes,
      "note": "load_fbx(filename) takes no options (no axis / unit conversion)"}), flush=True)
""",
}


def damaged(src: Path, folder: Path) -> list[Path]:
    data = src.read_bytes()
    rng = random.Random(7)
    out = []
    trunc = folder / f"{src.stem}.truncated.fbx"
    trunc.write_bytes(data[: len(data) // 2])
    corrupt = bytearray(data)
    for i in rng.sample(range(64, len(data)), max(1, len(data) // 500)):
        corrupt[i] = rng.randrange(256)
    bad = folder / f"{src.stem}.corrupted.fbx"
    bad.write_bytes(bytes(corrupt))
    out += [trunc, bad]
    return out


def run_probe(lib: str, path: Path) -> dict:
    py = f"/tmp/fbx_{lib}/bin/python"
    try:
        p = subprocess.run([py, "-c", PROBE[lib], str(path)], capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return {"result": "hang (120 s)"}
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    info = json.loads(lines[-1]) if lines else {}
    exc = p.stderr.strip().splitlines()[-1][:120] if p.stderr.strip() else ""
    info["exit"] = p.returncode if p.returncode >= 0 else f"signal {-p.returncode}"
    if exc and not lines:
        info["error"] = exc
    return info


def run_assimp(path: Path, folder: Path) -> dict:
    if shutil.which("assimp") is None:
        return {"result": "assimp not installed"}
    times = []
    for _ in range(3):
        import time
        t = time.perf_counter()
        p = subprocess.run(["assimp", "export", str(path), str(folder / "out.json"), "-fassjson"],
                           capture_output=True, text=True, timeout=120)
        times.append(time.perf_counter() - t)
    return {"export_s": statistics.median(times), "exit": p.returncode,
            "error": p.stderr.strip().splitlines()[-1][:120] if p.returncode and p.stderr.strip() else ""}


def main(paths: list[str]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        files = [Path(p) for p in paths]
        for f in list(files):
            files += damaged(f, folder)
        for f in files:
            row = {lib: run_probe(lib, f) for lib in PROBE if os.path.exists(f"/tmp/fbx_{lib}/bin/python")}
            row["assimp"] = run_assimp(f, folder)
            print(json.dumps({"file": f.name, **row}))


if __name__ == "__main__":
    main(sys.argv[1:])
