"""The shared FBX files posed by this reader against three.js's FBXLoader (an independent FBX
implementation, run in node): world-space skinned vertices within 1e-4 of the model's size at
several clip times.

three.js emits one vertex per triangle corner and applies neither the file's unit nor its axes;
the test scales its output by the file's unit (metres per unit, from the file) and matches each
corner to this reader's vertex at the same bind position (co-located vertices: the closest
skinned one), then compares the posed positions. Times are key times (frame multiples): between
keys three.js interpolates Euler keys linearly where ufbx evaluates the curves.
"""

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.io.threejs import run_script
from viewer.anim.pose import evaluate
from viewer.anim.skinning import cpu_skin
from viewer.io import load

pytestmark = pytest.mark.oracle  # three.js in node

CASES = {
    "mixamo.fbx": ("mixamo.com", [0.0, 1.0, 4.5, 9.9, 16.8]),
    "morph_test.fbx": (None, [0.0]),
    "spider.fbx": (None, [0.0]),
}


def our_vertices(model, clip, t):
    """Per mesh node name (three.js names meshes by node): bind positions and posed world positions."""
    pose = evaluate(model.skeleton, model.skins, clip, [t])
    out = {}
    for mesh in model.meshes:
        bind = np.concatenate([p.positions for p in mesh.primitives]).astype(np.float64)
        if mesh.skin is not None:
            world = np.concatenate([cpu_skin(p.positions, p.joints, p.weights, pose.palettes[mesh.skin][0])[0]
                                    for p in mesh.primitives])
        else:
            m = pose.world[0, mesh.node]
            world = bind @ m[:3, :3].T + m[:3, 3]
        out[model.skeleton.names[mesh.node]] = (bind, world.astype(np.float64))
    return out


def match_corners(ours_bind, theirs_bind, tol):
    """For each three.js corner, the candidate vertices of ours at the same bind position (K, C)."""
    cell = np.floor(np.concatenate([ours_bind, theirs_bind]) / tol).astype(np.int64)
    _, group = np.unique(cell, axis=0, return_inverse=True)
    group = group.reshape(-1)
    g_ours, g_theirs = group[:len(ours_bind)], group[len(ours_bind):]
    order = np.argsort(g_ours, kind="stable")
    start = np.searchsorted(g_ours[order], g_theirs, "left")
    end = np.searchsorted(g_ours[order], g_theirs, "right")
    width = int((end - start).max())
    cand = np.full((len(theirs_bind), max(width, 1)), -1)
    for k in range(width):  # at most a few co-located vertices
        ok = start + k < end
        cand[ok, k] = order[start[ok] + k]
    missing = np.flatnonzero(cand[:, 0] < 0)
    for chunk in np.array_split(missing, max(1, len(missing) // 2000)):  # grid-cell edges: nearest one
        if len(chunk):
            d = ((theirs_bind[chunk, None] - ours_bind[None]) ** 2).sum(-1)
            cand[chunk, 0] = np.argmin(d, axis=1)
    return cand


@pytest.mark.parametrize("name", list(CASES))
def test_fbx_poses_agree_with_threejs(tmp_path, name):
    path = shared_model(f"fbx/{name}")
    clip_name, times = CASES[name]
    model = load(path)
    clip = model.clip(clip_name) if clip_name else None
    info, data = run_script("fbx_pose.mjs", [path, clip_name or "-", *times], tmp_path)
    unit = model.source["unit_m"]
    assert model.source.get("declared_up") == "+Y"  # these files are Y up: no axis change to undo
    counts = [m["corners"] for m in info["meshes"]]
    blocks = np.split(data.astype(np.float64), np.cumsum([3 * c for c in counts] * (1 + len(times)))[:-1])
    theirs_bind = [b.reshape(-1, 3) * unit for b in blocks[:len(counts)]]
    names = [m["name"] for m in info["meshes"]]
    first = our_vertices(model, clip, times[0])
    assert sorted(names) == sorted(first)
    size = max(np.linalg.norm(np.ptp(b, axis=0)) for b in theirs_bind)
    cands = {n: match_corners(first[n][0], tb, 1e-5 * size) for n, tb in zip(names, theirs_bind, strict=True)}
    worst = 0.0
    for ti, t in enumerate(times):
        ours = our_vertices(model, clip, t)
        for mi, n in enumerate(names):
            theirs = blocks[len(counts) * (1 + ti) + mi].reshape(-1, 3) * unit
            cand = cands[n]
            pos = ours[n][1]
            err = np.linalg.norm(pos[np.maximum(cand, 0)] - theirs[:, None], axis=2)
            err = np.where(cand >= 0, err, np.inf).min(axis=1)
            worst = max(worst, float(err.max()))
            assert err.max() <= 1e-4 * size, f"{n} at t={t}: max error {err.max():.3g} m, size {size:.3g} m"
    print(f"{name}: worst corner error {worst:.3g} m = {worst / size:.2g} of the size over {len(times)} times")
