"""Evaluate a pose at one time and write it to .npz (joints, matrices, skinned vertices)."""

from __future__ import annotations

import numpy as np

from . import UsageError
from .common import add_load_arguments, load_model, resolve_clip


def add_arguments(p):
    from .anim_options import add_animation_arguments

    p.add_argument("model")
    p.add_argument("--clip", default=None, help="clip name, index, or 'none' for the rest pose "
                                                 "(default: the first clip)")
    p.add_argument("--time", type=float, default=0.0, help="seconds (default 0)")
    p.add_argument("--interp", default="auto", choices=["auto", "nearest", "linear", "cubic"])
    p.add_argument("--out", required=True, help="the .npz file to write")
    add_animation_arguments(p)
    add_load_arguments(p)


def pose_arrays(model, clip, time: float, mode: str = "auto") -> dict:
    """The npz arrays for one clip at one time (no blending or procedural layers)."""
    from ..anim.pose import evaluate

    return arrays_from_pose(model, evaluate(model.skeleton, model.skins, clip, [time], mode))


def arrays_from_pose(model, pose) -> dict:
    from ..anim.skinning import cpu_skin

    skel = model.skeleton
    world = pose.world[0]
    # Joint space of the npz: the first skin's joints in the file's order (all nodes if no skin).
    if model.skins:
        joints = model.skins[0].joints
        pal = pose.palettes[0][0]
    else:
        joints = np.argsort(skel.source_index).astype(np.int32)
        pal = world[joints].astype(np.float32)
    position = {int(j): k for k, j in enumerate(joints)}
    parents = np.full(len(joints), -1, np.int32)
    for k, j in enumerate(joints):  # nearest ancestor that is also a joint of this space
        p = skel.parents[j]
        while p >= 0 and int(p) not in position:
            p = skel.parents[p]
        parents[k] = position[int(p)] if p >= 0 else -1
    node_world = np.empty((len(skel.parents), 4, 4))
    node_world[skel.source_index] = world
    positions, normals, counts = [], [], []
    for mesh in sorted(model.meshes, key=lambda m: m.source_node):
        if mesh.skin is None:
            continue
        palette = pose.palettes[mesh.skin][0]
        for prim in mesh.primitives:
            p, n = cpu_skin(prim.positions, prim.joints, prim.weights, palette, prim.normals)
            positions.append(p)
            normals.append(n)
            counts.append(len(p))
    loc = pose.local
    return {
        "joint_names": np.array([skel.names[j] for j in joints]),
        "parents": parents,
        "local_translation": loc.translation[0, joints],
        "local_rotation": loc.rotation[0, joints],
        "local_scale": loc.scale[0, joints],
        "world": world[joints],
        "palette": pal,
        "node_world": node_world,
        "positions": np.concatenate(positions).astype(np.float32) if positions
        else np.zeros((0, 3), np.float32),
        "normals": np.concatenate(normals).astype(np.float32) if normals
        else np.zeros((0, 3), np.float32),
        "counts": np.asarray(counts, np.int64),
    }


def run(args) -> int:
    from .anim_options import engine_for

    model = load_model(args.model, args)
    clip = resolve_clip(model, args.clip)
    engine = engine_for(model, args)
    arrays = arrays_from_pose(model, engine.pose_at(args.time))
    arrays["time"] = np.float64(args.time)
    arrays["clip"] = np.array(clip.name if clip is not None else "")
    try:
        np.savez(args.out, **arrays)
    except OSError as e:
        raise UsageError(f"cannot write {args.out}: {e.strerror or e}") from None
    print(f"wrote {args.out}: {len(arrays['joint_names'])} joints, "
          f"{len(arrays['positions'])} skinned vertices, clip "
          f"{clip.name if clip else 'none'!r} at {args.time:g} s")
    return 0
