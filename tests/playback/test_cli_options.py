"""`viewer pose` with the engine's options against an independent implementation.

The reference side uses tests/gltf_reference.py (plain json + struct, recursion
over nodes) and the formulas as the issue states them, nothing from viewer/.
"""

import math

import numpy as np
import pytest

from tests.conftest import ROOT, run_cli, shared_model
from tests.gltf_reference import Reference

BUNDLED = ROOT / "assets" / "skater.glb"


def shaken_node_world(ref: Reference, anim, t, p, bone=None):
    """World matrices of every node with the paper's shake applied to ``bone``'s subtree."""
    sampled = ref.sample(anim, t)
    local = {i: ref.local(i, sampled) for i in range(len(ref.nodes))}
    children = {i: n.get("children", []) for i, n in enumerate(ref.nodes)}
    # bind-pose height: the Y extent of the joints' bind positions (inverse of the IBMs)
    skin = ref.j["skins"][0]
    ibm = ref.accessor(skin["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    bind = np.array([np.linalg.inv(m)[:3, 3] for m in ibm])
    unit = 0.01 * (bind[:, 1].max() - bind[:, 1].min())
    factor = math.cos(t * p["speed"]) * p["amplitude"]
    modifier = {}

    def visit(i, m):
        modifier[i] = m
        nxt = m + p["attenuation"] if m > 0.1 else m
        for c in children[i]:
            visit(c, max(nxt, 0.0))

    roots = [i for i in range(len(ref.nodes)) if i not in ref.parent]
    if bone is None:
        for r in roots:
            visit(r, 1.0)
    else:
        visit(next(i for i, n in enumerate(ref.nodes) if n.get("name") == bone), 1.0)
    for i, m in modifier.items():
        f = factor * m * (1 - p["fade"])
        rx, ry, rz = (p["rot"][k] * f for k in range(3))
        cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
        Rx = np.array([[1, 0, 0, 0], [0, cx, -sx, 0], [0, sx, cx, 0], [0, 0, 0, 1]])
        Ry = np.array([[cy, 0, sy, 0], [0, 1, 0, 0], [-sy, 0, cy, 0], [0, 0, 0, 1]])
        Rz = np.array([[cz, -sz, 0, 0], [sz, cz, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        T = np.eye(4)
        T[:3, 3] = np.array(p["trans"]) * f * unit
        local[i] = local[i] @ T @ Rz @ Ry @ Rx
    world = {}

    def w(i):
        if i not in world:
            world[i] = local[i] if i not in ref.parent else w(ref.parent[i]) @ local[i]
        return world[i]

    return np.stack([w(i) for i in range(len(ref.nodes))])


CASES = [
    (BUNDLED, 1, 0.4, dict(speed=40, amplitude=0.3, attenuation=0.3, trans=(0, 1, 0), rot=(0, 0.1, 0), fade=0.0),
     None),
    (BUNDLED, 2, 1.3, dict(speed=25, amplitude=0.5, attenuation=-0.2, trans=(0.5, 1, 0), rot=(0.1, 0.2, 0.05),
                           fade=0.3), "chest"),
    ("gltf/khronos/CesiumMan.glb", 0, 0.77, dict(speed=40, amplitude=0.3, attenuation=0.3, trans=(0, 1, 0),
                                                 rot=(0, 0.1, 0), fade=0.0), None),
    ("gltf/khronos/RiggedFigure.glb", 0, 0.5, dict(speed=33, amplitude=0.4, attenuation=0.1, trans=(1, 0, 0),
                                                   rot=(0.2, 0, 0.1), fade=0.5), None),
]


@pytest.mark.parametrize("case", range(len(CASES)))
def test_pose_shake_options_match_the_formulas(case, tmp_path):
    model, clip, t, p, bone = CASES[case]
    path = model if model == BUNDLED else shared_model(model)
    sets = [f"speed={p['speed']}", f"amplitude={p['amplitude']}", f"attenuation={p['attenuation']}",
            "trans=" + ",".join(map(str, p["trans"])), "rot=" + ",".join(map(str, p["rot"])), f"fade={p['fade']}"]
    if bone:
        sets.append(f"bone={bone}")
    args = ["pose", path, "--clip", str(clip), "--time", str(t), "--out", tmp_path / "p.npz"]
    for s in sets:
        args += ["--shake-set", s]
    r = run_cli(*args)
    assert r.returncode == 0, r.stderr
    got = np.load(tmp_path / "p.npz")["node_world"]
    want = shaken_node_world(Reference(path), clip, t, p, bone)
    size = np.ptp(want[:, :3, 3], axis=0).max()
    assert np.abs(got - want).max() <= 1e-4 * max(size, 1.0)


def test_pose_blend_matches_a_weighted_mix(tmp_path):
    """--blend B:W at one time: TRS mixed (nlerp for rotations) with weights 1-W and W."""
    r = run_cli("pose", BUNDLED, "--clip", "walk", "--blend", "ride:0.3", "--time", "0.6", "--out",
                tmp_path / "b.npz")
    assert r.returncode == 0, r.stderr
    got = np.load(tmp_path / "b.npz")
    ref = Reference(BUNDLED)
    names = [a["name"] for a in ref.j["animations"]]
    sa, sb = ref.sample(names.index("walk"), 0.6), ref.sample(names.index("ride"), 0.6)
    index = {n["name"]: i for i, n in enumerate(ref.nodes)}
    for k, name in enumerate(got["joint_names"]):
        i = index[str(name)]
        node = ref.nodes[i]
        qa = np.asarray(sa.get(i, {}).get("rotation", node.get("rotation", [0, 0, 0, 1])), float)
        qb = np.asarray(sb.get(i, {}).get("rotation", node.get("rotation", [0, 0, 0, 1])), float)
        if np.dot(qa, qb) < 0:
            qb = -qb
        q = 0.7 * qa + 0.3 * qb
        q /= np.linalg.norm(q)
        assert abs(abs(np.dot(q, got["local_rotation"][k])) - 1) < 1e-9
        ta = np.asarray(sa.get(i, {}).get("translation", node.get("translation", [0, 0, 0])), float)
        tb = np.asarray(sb.get(i, {}).get("translation", node.get("translation", [0, 0, 0])), float)
        np.testing.assert_allclose(got["local_translation"][k], 0.7 * ta + 0.3 * tb, atol=1e-6)


def test_render_anim_writes_frames_and_a_gif(tmp_path):
    r = run_cli("render-anim", BUNDLED, "--clip", "ride", "--bumps", "1", "--frames", "3", "--size", "96x64",
                "--out", tmp_path / "frames")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in (tmp_path / "frames").iterdir()) == [f"frame_000{k}.png" for k in range(3)]
    r = run_cli("render-anim", BUNDLED, "--clip", "walk", "--frames", "4", "--size", "96x64", "--out",
                tmp_path / "a.gif")
    assert r.returncode == 0, r.stderr
    from PIL import Image

    assert Image.open(tmp_path / "a.gif").n_frames == 4


@pytest.mark.parametrize("args,message", [
    (["--blend", "ride"], "expected CLIP_B:WEIGHT"),
    (["--layer", "wave"], "expected CLIP:SUBTREE"),
    (["--trigger", "wobble@1"], "expected PRESET@T0"),
    (["--shake-set", "fade=2"], "fade must be between 0 and 1"),
    (["--crossfade", "moonwalk"], "no clip named 'moonwalk'"),
    (["--spring", "nosuchbone"], "no joint named 'nosuchbone'"),
])
def test_bad_options_give_one_line(tmp_path, args, message):
    r = run_cli("pose", BUNDLED, "--out", tmp_path / "x.npz", *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in r.stderr


def test_pose_past_the_end_holds_the_last_frame_unless_looping(tmp_path):
    ref = Reference(BUNDLED)
    names = [a["name"] for a in ref.j["animations"]]
    walk = names.index("walk")
    r = run_cli("pose", BUNDLED, "--clip", "walk", "--time", "99", "--out", tmp_path / "a.npz")
    assert r.returncode == 0, r.stderr
    got = np.load(tmp_path / "a.npz")["node_world"]
    want = np.stack([ref.world(i, ref.sample(walk, 99.0)) for i in range(len(ref.nodes))])
    np.testing.assert_allclose(got, want, atol=1e-5)
    r = run_cli("pose", BUNDLED, "--clip", "walk", "--time", "1.5", "--loop", "loop", "--out", tmp_path / "b.npz")
    assert r.returncode == 0, r.stderr
    looped = np.load(tmp_path / "b.npz")["node_world"]
    length = max(max(t) for t in (ref.accessor(s["input"])[:, 0] for s in ref.j["animations"][walk]["samplers"]))
    want = np.stack([ref.world(i, ref.sample(walk, 1.5 - length)) for i in range(len(ref.nodes))])
    np.testing.assert_allclose(looped, want, atol=1e-5)
