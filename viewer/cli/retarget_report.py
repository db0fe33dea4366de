"""Measure a retarget: mapping coverage, foot skate before / after locking, limb-direction agreement,
the floor offset (the target's lowest point against the source's, as shares of their heights)."""

from __future__ import annotations

import json
import time

import numpy as np

from .common import add_load_arguments, load_model


def add_arguments(p):
    p.add_argument("source", help="the motion file (BVH, FBX, glTF, .x)")
    p.add_argument("target", help="the character")
    p.add_argument("--clip", default=None, help="the source's clip (default: its first)")
    p.add_argument("--bone-map", default=None, metavar="FILE.json")
    p.add_argument("--frames", type=int, default=600, help="frames measured, evenly over the clip (default 600)")
    p.add_argument("--shots", metavar="DIR", default=None, help="write side-by-side PNGs (source | target)")
    p.add_argument("--json", action="store_true")
    add_load_arguments(p)


def measure(source, target, clip_name: str, frames: int) -> dict:
    """Every measure of the issue for the motion clip ``clip_name`` already on ``target``."""
    from ..anim.ik import foot_contacts
    from ..anim.pose import evaluate
    from ..anim.retarget import _yaw
    from ..anim.retarget_measures import floor_offset, foot_skate, limb_angles, lowest_and_height
    from ..options import AnimationOptions, MotionOptions, engine_for
    from ..playback.motion import motion_name

    _, bm = target.source["bone_maps"][clip_name]
    clip = target.clip(clip_name)
    src_clip = next(c for c in source.clips if clip_name in (f"{source.path.stem}/{c.name}", motion_name(source, c)))
    times = np.linspace(0.0, clip.duration, max(frames, 2))
    src = evaluate(source.skeleton, [], src_clip, times + src_clip.start).world
    worlds, frame_ms = {}, {}
    for lock in (0.0, 1.0):
        engine = engine_for(target, AnimationOptions(clip=clip_name, motion=MotionOptions(foot_lock=lock)))
        poses, spent = [], []
        for t in times:
            t0 = time.perf_counter()
            poses.append(engine.pose_at(float(t)).world)
            spent.append(time.perf_counter() - t0)
        worlds[lock], frame_ms[lock] = np.concatenate(poses), 1e3 * float(np.median(spent))
    facing = _yaw(bm.source.forward, bm.target.forward)
    angles = limb_angles(src, worlds[0.0], bm.source.joints, bm.target.joints, facing)
    skate = {}
    for side in ("left", "right"):
        foot = bm.target.joints.get(f"{side}_foot")
        if foot is None:
            continue
        raw, locked = worlds[0.0][:, foot, :3, 3], worlds[1.0][:, foot, :3, 3]
        contact = foot_contacts(raw, times, bm.target.leg_length)
        skate[side] = {"contact_share": float(contact.mean()), "raw_cm_s": foot_skate(raw, times, contact),
                       "locked_cm_s": foot_skate(locked, times, contact)}
    return {"source": source.path.name, "target": target.path.name, "clip": clip_name,
            "coverage": bm.coverage(), "mapped_joints": len(bm.pairs), "frames": len(times),
            "foot_skate": skate, "limb_angle_deg": angles,
            "floor": floor_offset(lowest_and_height(source, src_clip, times + src_clip.start),
                                  lowest_and_height(target, clip, times)),
            "mean_limb_angle_deg": float(np.mean(list(angles.values()))) if angles else float("nan"),
            "frame_ms": {"raw": frame_ms[0.0], "foot_locked": frame_ms[1.0]}}


def run(args) -> int:
    from ..api import attach_motion

    source = load_model(args.source, args)
    target = load_model(args.target, args)
    spec = args.source if args.clip is None else f"{args.source}:{args.clip}"
    t0 = time.perf_counter()
    name = attach_motion(target, spec, args.bone_map)
    bake_s = time.perf_counter() - t0
    result = measure(source, target, name, args.frames)
    result["bake_s"] = bake_s
    if args.shots:
        result["shots"] = side_by_side(source, target, name, args.shots)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"{result['source']} -> {result['target']} ({name}): coverage {result['coverage']:.0%} "
          f"({result['mapped_joints']} joints mapped), {result['frames']} frames")
    for side, s in result["foot_skate"].items():
        print(f"  {side} foot: contact {s['contact_share']:.0%} of frames, skate {s['raw_cm_s']:.2f} cm/s raw, "
              f"{s['locked_cm_s']:.2f} cm/s locked")
    print(f"  limb directions: mean {result['mean_limb_angle_deg']:.2f} deg "
          + ", ".join(f"{k} {v:.2f}" for k, v in result["limb_angle_deg"].items()))
    f = result["floor"]
    print(f"  floor: lowest point {f['target_share']:+.1%} of its height on the target ({f['target_points']}, "
          f"{f['target_lowest_m']:+.3f} m), {f['source_share']:+.1%} on the source ({f['source_points']}, "
          f"{f['source_lowest_m']:+.3f} m): offset {f['offset_share']:+.1%} ({f['offset_m']:+.3f} m)")
    print(f"  retarget (map + bake) {result['bake_s']:.2f} s; a frame (numpy reference, median) "
          f"{result['frame_ms']['raw']:.2f} ms raw, {result['frame_ms']['foot_locked']:.2f} ms with foot locking")
    for path in result.get("shots", []):
        print(f"  wrote {path}")
    return 0


def side_by_side(source, target, clip_name: str, folder: str, count: int = 4, size=(480, 480)) -> list[str]:
    """PNGs of the source (its skeleton drawn over it) and the target at ``count`` times of the clip,
    side by side, each framed on its own pose (the camera follows the character)."""
    from pathlib import Path

    from PIL import Image

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    clip = target.clip(clip_name)
    src_clip = source.clips[0] if source.clips else None
    times = [clip.duration * (k + 0.5) / count for k in range(count)]
    offset = src_clip.start if src_clip is not None else 0.0
    right = _frames(target, clip_name, times, size, skeleton=False)
    left = _frames(source, 0, [t + offset for t in times], size, skeleton=True)
    paths = []
    for k in range(count):
        path = out / f"{source.path.stem}_on_{target.path.stem}_{k}.png"
        Image.fromarray(np.hstack([left[k], right[k]])).save(path)
        paths.append(str(path))
    return paths


def _frames(model, clip, times, size, skeleton: bool) -> list[np.ndarray]:
    """One headless view per character (released after), a camera framed on each pose."""
    from ..api import Character
    from ..render.camera import OrbitCamera
    from ..render.headless import HeadlessView
    from ..render.renderer import RenderOptions

    char = Character(model)
    view = HeadlessView(model, size, samples=4, max_texture_size=512)
    images = []
    try:
        for t in times:
            pr = char.pose(clip, t)
            pts = pr.positions if len(pr.positions) else pr.world[:, :3, 3]
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            camera = OrbitCamera(yaw=25.0, pitch=12.0).frame(lo, hi, aspect=size[0] / size[1])
            images.append(view.render(pr.raw, camera, RenderOptions(skeleton=skeleton), ground=(lo, hi)))
    finally:
        view.release()
    return images
