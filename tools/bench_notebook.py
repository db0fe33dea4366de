"""How fast the notebook widget's Python-driven mode streams bone palettes from a real kernel.

    .venv/bin/python tools/bench_notebook.py [MODEL] [--seconds 5] [--rate 30] [--motion FILE] [--json]

Starts an IPython kernel (jupyter_client), makes ``viewer.show(MODEL, driver="python")`` there and counts,
on this side of the kernel's IOPub socket, the widget's update messages that carry a palette: first while
the widget plays at ``--rate`` Hz (its Player thread: does the kernel keep the rate?), then as fast as a
loop in a cell can set ``widget.time`` (the headroom). MODEL defaults to ../shared/models/gltf/threejs/
Xbot.glb (67 joints) where it exists, else the bundled character.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
XBOT = ROOT.parent / "shared" / "models" / "gltf" / "threejs" / "Xbot.glb"

SETUP = """
import time, viewer
w = viewer.show({model!r}, driver="python", playing=False, rate={rate}{motion})
joints = sum(len(s) for s in w.skins)
t0 = time.perf_counter(); [w.stream.frame(w.clip, 0.01 * i) for i in range(50)]
eval_ms = (time.perf_counter() - t0) / 50 * 1000
print(joints, len(w.palette), eval_ms)
"""
PLAY = "w.play(); time.sleep({seconds}); w.pause()"
LOOP = """
t0 = time.perf_counter()
for i in range({frames}):
    w.time = i / {frames}
print(time.perf_counter() - t0)
"""


def palette_updates(msg) -> bool:
    if msg["header"]["msg_type"] != "comm_msg":
        return False
    data = msg["content"].get("data", {})
    return data.get("method") == "update" and ["palette"] in data.get("buffer_paths", [])


def run(client, code: str, timeout: float = 120.0) -> tuple[str, list[float]]:
    """Execute ``code``; its stdout and the arrival times of palette updates while it ran."""
    msg_id = client.execute(code)
    out, stamps, end = [], [], time.monotonic() + timeout
    while time.monotonic() < end:
        msg = client.get_iopub_msg(timeout=timeout)
        kind = msg["header"]["msg_type"]
        if palette_updates(msg):
            stamps.append(time.perf_counter())
        elif kind == "stream":
            out.append(msg["content"]["text"])
        elif kind == "error":
            raise RuntimeError("\n".join(msg["content"]["traceback"]))
        elif kind == "status" and msg["parent_header"].get("msg_id") == msg_id \
                and msg["content"]["execution_state"] == "idle":
            return "".join(out), stamps
    raise TimeoutError(code)


def rate_of(stamps: list[float]) -> dict:
    if len(stamps) < 2:
        return {"frames": len(stamps), "hz": 0.0, "max_gap_ms": None}
    gaps = [b - a for a, b in zip(stamps, stamps[1:], strict=False)]
    return {"frames": len(stamps), "hz": (len(stamps) - 1) / (stamps[-1] - stamps[0]),
            "max_gap_ms": max(gaps) * 1000}


def bench(model: str, seconds: float, rate: float, motion: str | None) -> dict:
    from jupyter_client.manager import start_new_kernel

    manager, client = start_new_kernel(kernel_name="python3", cwd=str(ROOT))
    try:
        extra = f", motion={motion!r}" if motion else ""
        out, _ = run(client, SETUP.format(model=model, rate=rate, motion=extra))
        joints, nbytes, eval_ms = out.split()
        _, played = run(client, PLAY.format(seconds=seconds))
        frames = int(rate * seconds * 2)
        out, looped = run(client, LOOP.format(frames=frames))
        return {"model": Path(model).name, "motion": motion, "joints": int(joints), "palette_bytes": int(nbytes),
                "engine_ms_per_frame": float(eval_ms), "target_hz": rate, "playing": rate_of(played),
                "cell_loop": {**rate_of(looped), "kernel_hz": frames / float(out)}}
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", nargs="?", default=str(XBOT if XBOT.exists() else ROOT / "assets" / "skater.glb"))
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--rate", type=float, default=30.0, help="the Player's frames per second (default 30)")
    p.add_argument("--motion", default=None, help="retarget this motion file onto the model (motion=)")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    result = bench(args.model, args.seconds, args.rate, args.motion)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    played, looped = result["playing"], result["cell_loop"]
    print(f"{result['model']}: {result['joints']} joints, {result['palette_bytes']} bytes a palette, "
          f"engine {result['engine_ms_per_frame']:.2f} ms a frame")
    print(f"playing at {args.rate:g} Hz: {played['frames']} frames received, {played['hz']:.1f} Hz, "
          f"longest gap {played['max_gap_ms']:.1f} ms")
    print(f"a loop in a cell: {looped['kernel_hz']:.0f} frames/s sent, {looped['hz']:.0f} frames/s received")
    return 0


if __name__ == "__main__":
    sys.exit(main())
