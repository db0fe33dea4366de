"""Benchmarks: the batched CPU pipeline (default) or, with --render, headless frames.

CPU: every instance cross-fades two clips (the same clip at two offsets if the
model has one) at its own staggered time with the shake on every joint; the
time is the whole per-frame work from sampling to the float32 palettes of all
instances. --render: pose evaluation, palette upload and the draw at 1280x720.
"""

from __future__ import annotations

import json
import time

from . import UsageError
from .shot import add_view_arguments, prepare


def add_arguments(p):
    add_view_arguments(p)
    p.add_argument("--render", action="store_true", help="time headless rendering instead")
    p.add_argument("--parse", action="store_true", help="time loading the file instead (--frames repeats)")
    p.add_argument("--instances", type=int, default=1, help="characters per frame (CPU bench)")
    p.add_argument("--backend", default="auto", choices=["auto", "numpy", "numba"],
                   help="CPU bench: the compiled kernel (auto: when numba is present) or the numpy reference")
    p.add_argument("--threads", type=int, default=None,
                   help="CPU bench: threads of the compiled kernel (default: the cores this process may use)")
    p.add_argument("--no-shake", action="store_true", help="leave the shake out of the task")
    p.add_argument("--seed", type=int, default=0, help="--render --instances N: the crowd's seed")
    p.add_argument("--spacing", type=float, default=None, help="--render --instances N: grid step")
    p.add_argument("--scatter", action="store_true", help="--render --instances N: scattered, not a grid")
    from .crowd_options import add_lod_argument

    add_lod_argument(p)
    p.add_argument("--frames", type=int, default=200)
    p.add_argument("--warmup", type=int, default=10)
    p.add_argument("--fps", type=float, default=30.0, help="animation time step per frame")
    p.add_argument("--readback", action="store_true", help="also read the pixels back every frame")
    p.add_argument("--json", action="store_true")
    p.add_argument("--dump", metavar="FILE.npz", help="CPU bench: write the last frame's kernel inputs and palettes")
    p.set_defaults(msaa=0)


def run(args) -> int:
    if args.frames < 1:
        raise UsageError("--frames must be at least 1")
    if args.parse:
        return run_parse(args)
    if not args.render:
        return run_cpu(args)
    if args.instances > 1:
        return run_render_crowd(args)
    return run_render(args)


def run_render(args) -> int:
    """One character through the engine with every animation option, drawn headless each frame."""
    import numpy as np

    from ..options import engine_for
    from ..playback.controller import Clock
    from ..render.headless import HeadlessView

    model, clip, size, camera, options, ground = prepare(args)
    engine = engine_for(model, args, default_mode="loop")
    view = HeadlessView(model, size, samples=args.msaa, palette=args.palette)
    ctx = view.ctx
    times, pose_ms = [], []
    dt = 1.0 / args.fps
    clock = Clock(engine)
    clock.seek(args.time)  # springs settled from 0, as render-anim does
    for frame in range(args.warmup + args.frames):
        start = time.perf_counter()
        pose = clock.tick(dt)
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
        "clip": clip.name if clip is not None else None,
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


def run_render_crowd(args) -> int:
    """A crowd drawn headless per frame: cull, pose the visible, one texture upload, instanced passes."""
    import numpy as np

    from ..render.crowd_renderer import HeadlessCrowd
    from .bench_task import refuse_unsupported
    from .common import load_model
    from .crowd import camera_for, options_for, pose_visible
    from .crowd_options import build_crowd
    from .shot import parse_size

    refuse_unsupported(args, "bench --render --instances")
    for flag in ("blend", "crossfade"):
        if getattr(args, flag):
            raise UsageError(f"bench --render --instances: --{flag} is not part of the crowd (one clip each)")
    size = parse_size(args.size)
    crowd = build_crowd(args, load_model(args.model))
    camera, options = camera_for(args, crowd, size[0] / size[1]), options_for(args)
    view = HeadlessCrowd(crowd.model, size, crowd.count, args.msaa, lod=args.lod_pixels > 0)
    pose_s, draw_s, cpu_s, visible, near = [], [], [], 0, 0
    for frame in range(args.warmup + args.frames):
        now = args.time + frame * args.speed / args.fps
        start_cpu = time.process_time()
        index, palettes, near, posed = pose_visible(crowd, camera, size, now, args.lod_pixels)
        start = time.perf_counter()
        view.draw(palettes, camera, options, (crowd.lo, crowd.hi), near)
        if args.readback:
            view.read_rgb()
        view.ctx.finish()  # llvmpipe renders here: count the whole frame
        if frame >= args.warmup:
            pose_s.append(posed)
            draw_s.append(time.perf_counter() - start)
            cpu_s.append(time.process_time() - start_cpu)
            visible = len(index)
    total = (np.array(pose_s) + np.array(draw_s)) * 1e3
    prim = crowd.model.skins and view.renderer.prims
    result = {
        "model": crowd.model.path.name, "renderer": view.ctx.info.get("GL_RENDERER", "?"),
        "size": f"{size[0]}x{size[1]}", "msaa": view.target.samples, "readback": bool(args.readback),
        "instances": crowd.count, "visible": visible, "full_detail": near, "lod_pixels": args.lod_pixels,
        "backend": crowd.animation.backend,
        "vertices_per_instance": sum(p.gp.vertex_count for p in prim),
        "triangles_per_instance": sum(p.gp.index_count for p in prim) // 3, "frames": args.frames,
        "ms_per_frame_median": round(float(np.median(total)), 3),
        "ms_per_frame_p95": round(float(np.percentile(total, 95)), 3),
        "pose_ms_median": round(float(np.median(pose_s)) * 1e3, 3),
        "draw_ms_median": round(float(np.median(draw_s)) * 1e3, 3),
        # CPU time of all the process's threads (llvmpipe's too): the work, whatever the load
        "cpu_ms_per_frame_median": round(float(np.median(cpu_s)) * 1e3, 3),
    }
    view.release()
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{result['model']}: {crowd.count} instances ({visible} visible, {near} full detail), "
              f"{result['ms_per_frame_median']:.2f} "
              f"ms/frame median ({result['ms_per_frame_p95']:.2f} p95): pose {result['pose_ms_median']:.3f} ms, "
              f"draw {result['draw_ms_median']:.2f} ms, {result['size']} msaa {result['msaa']} on {result['renderer']}")
    return 0


def run_cpu(args) -> int:
    import numpy as np

    from ..anim.crowd import CrowdPipeline
    from .bench_task import CrowdTask, kernel_set_up, time_frames
    from .crowd_options import polite_thread_pool

    if getattr(args, "blend_space", None):  # a blend space per character: K clip slots
        from .crowd_blend import run_bench

        return run_bench(args)
    polite_thread_pool()
    if args.instances < 1:
        raise UsageError("--instances must be at least 1")
    task = CrowdTask.from_args(args)
    skel, skin = task.model.skeleton, task.skin
    with kernel_set_up():
        pipe = CrowdPipeline(skel, skin, task.clip_a, task.clip_b, task.modifiers, task.shake.trans,
                             task.shake.rot, task.unit, args.backend, threads=args.threads, interp=args.interp)
    n = args.instances
    call = pipe.prepare(n)  # made once: each frame writes its inputs in place and calls it
    fill = task.fill(call)

    def frame(k):
        fill(args.time + k * args.speed / args.fps)
        return call()

    times = time_frames(frame, args.warmup, args.frames)
    if args.dump:
        palettes = frame(args.frames - 1)
        np.savez(args.dump, time_a=call.times[:, 0], time_b=call.times[:, 1], weight_b=call.weights[:, 1],
                 shake=call.shake, palettes=palettes)
    return _report_cpu(args, task, pipe, times)


def _report_cpu(args, task, pipe, times) -> int:
    import numpy as np

    from .bench_machine import machine

    n, skel = args.instances, task.model.skeleton
    median = float(np.median(times))
    joints = len(task.skin.joints)
    result = {
        "model": task.model.path.name,
        "backend": pipe.backend,
        "threads": pipe.kernel.threads if pipe.kernel is not None else 1,
        "threading_layer": _threading_layer(pipe),
        "instances": n,
        "joints": joints,
        "nodes": skel.joint_count,
        **task.describe(),
        "interp": args.interp,
        "clip_bytes": _clip_bytes(task, args.interp),
        "frames": args.frames,
        "ms_per_frame_median": round(median * 1e3, 5),
        "ms_per_frame_min": round(float(times.min()) * 1e3, 5),
        "ns_per_joint": round(median * 1e9 / (n * joints), 2),
        "ns_per_joint_min": round(float(times.min()) * 1e9 / (n * joints), 2),
        "machine": machine(),
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{result['model']}: {n} instances x {joints} joints ({skel.joint_count} nodes), "
              f"{result['ms_per_frame_median']:.4f} ms/frame median, {result['ns_per_joint']:.1f} ns/joint "
              f"[{pipe.backend}, {result['threads']} thread(s), {result['clip_a']} + {result['clip_b']}, "
              f"interp {args.interp}, shake {result['shake']}] on {result['machine']['model']} "
              f"({', '.join(result['machine']['vector_extensions']) or 'no vector flags read'})")
    return 0


def _clip_bytes(task, interp: str) -> dict:
    """Memory per clip: as loaded (key times and values of every track) and as the kernel packs it."""
    from dataclasses import fields

    import numpy as np

    from ..anim.crowd import PackedClip

    out = {}
    for clip in (task.clip_a,) if task.clip_b is task.clip_a else (task.clip_a, task.clip_b):
        packed = PackedClip.pack(clip, task.model.skeleton.joint_count, interp)
        out[clip.name] = {
            "loaded": int(sum(t.times.nbytes + t.values.nbytes for t in clip.tracks)),
            "packed": int(sum(getattr(packed, f.name).nbytes for f in fields(packed)
                              if isinstance(getattr(packed, f.name), np.ndarray))),
        }
    return out


def _threading_layer(pipe) -> str | None:
    """numba's layer once a parallel frame has run (None for the serial kernel or numpy)."""
    if pipe.kernel is None or pipe.kernel.threads < 2:
        return None
    try:
        from ..anim.crowd_kernel import threading_layer

        return threading_layer()
    except ValueError:  # no parallel region ran (fewer instances than threads need)
        return None


def run_parse(args) -> int:
    """Whole loads (read, tokenize, build the model, decode textures) and the parse alone."""
    import numpy as np

    from .common import load_model

    model = load_model(args.model, args, report_warnings=False)  # warm the imports and the file cache
    totals = []
    for _ in range(args.frames):
        start = time.perf_counter()
        load_model(args.model, args, report_warnings=False)
        totals.append(time.perf_counter() - start)
    result = {"model": model.path.name, "bytes": model.path.stat().st_size, "repeats": args.frames,
              "load_s_median": round(float(np.median(totals)), 4)}
    if model.format == "x":
        from ..io.xfile_objects import parse_objects
        from ..io.xfile_tokens import tokenize

        data = model.path.read_bytes()
        parse = []
        for _ in range(args.frames):
            start = time.perf_counter()
            items, _info = tokenize(model.path, data)
            parse_objects(model.path, items)
            parse.append(time.perf_counter() - start)
        result["tokenize_and_parse_s_median"] = round(float(np.median(parse)), 4)
    if model.format == "fbx":  # the ufbx child process alone: start, parse, arrays back
        from ..io.fbx import parse_in_worker

        parse = []
        for _ in range(args.frames):
            start = time.perf_counter()
            parse_in_worker(model.path)
            parse.append(time.perf_counter() - start)
        result["worker_parse_s_median"] = round(float(np.median(parse)), 4)
    print(json.dumps(result) if args.json else
          ", ".join(f"{k} {v}" for k, v in result.items()))
    return 0
