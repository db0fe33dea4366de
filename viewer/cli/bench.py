"""Benchmarks: `--render` times headless frames (pose evaluation, palette upload, draw)."""

from __future__ import annotations

import json
import time

from . import UsageError
from .shot import add_view_arguments, prepare


def add_arguments(p):
    add_view_arguments(p)
    p.add_argument("--render", action="store_true", help="time headless rendering (required for now)")
    p.add_argument("--frames", type=int, default=200)
    p.add_argument("--warmup", type=int, default=10)
    p.add_argument("--fps", type=float, default=30.0, help="animation time step per frame")
    p.add_argument("--readback", action="store_true", help="also read the pixels back every frame")
    p.add_argument("--json", action="store_true")
    p.set_defaults(msaa=0)


def run(args) -> int:
    if not args.render:
        raise UsageError("bench: pass --render to time headless rendering")
    if args.frames < 1:
        raise UsageError("--frames must be at least 1")
    import numpy as np

    from ..anim.pose import evaluate
    from ..render.headless import HeadlessView

    model, clip, size, camera, options, ground = prepare(args)
    view = HeadlessView(model, size, samples=args.msaa, palette=args.palette)
    ctx = view.ctx
    times = []
    pose_ms = []
    duration = clip.duration if clip is not None else 0.0
    for frame in range(args.warmup + args.frames):
        t = (args.time + frame / args.fps) % duration if duration > 0 else 0.0
        start = time.perf_counter()
        pose = evaluate(model.skeleton, model.skins, clip, [t], args.interp)
        posed = time.perf_counter()
        view.draw(pose, camera, options, ground)
        if args.readback:
            view.target.read_rgb()
        ctx.finish()  # llvmpipe renders here: count the whole frame
        end = time.perf_counter()
        if frame >= args.warmup:
            times.append(end - start)
            pose_ms.append(posed - start)
    ms = np.array(times) * 1e3
    result = {
        "model": str(model.path.name),
        "renderer": ctx.info.get("GL_RENDERER", "?"),
        "size": f"{size[0]}x{size[1]}",
        "msaa": view.target.samples,
        "readback": bool(args.readback),
        "skinning": options.skinning,
        "frames": args.frames,
        "vertices": sum(m.vertex_count for m in model.meshes if m.in_scene),
        "joints": model.skeleton.joint_count,
        "ms_per_frame_median": round(float(np.median(ms)), 3),
        "ms_per_frame_mean": round(float(ms.mean()), 3),
        "ms_per_frame_p95": round(float(np.percentile(ms, 95)), 3),
        "pose_ms_median": round(float(np.median(pose_ms) * 1e3), 3),
    }
    view.release()
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{result['model']}: {result['ms_per_frame_median']:.2f} ms/frame median "
              f"({result['ms_per_frame_p95']:.2f} p95), pose {result['pose_ms_median']:.3f} ms, "
              f"{result['size']} msaa {result['msaa']}{' + readback' if args.readback else ''} "
              f"on {result['renderer']}")
    return 0
