"""Synthetic skinned models for renderer tests, written as real .glb files."""

from __future__ import annotations

import numpy as np

from viewer.anim import quat
from viewer.io.gltf_writer import GltfWriter


def tube(length: float, radius: float, rings: int, segments: int):
    """A closed cylinder along +Y from 0 to length: positions, normals, triangle indices."""
    y = np.linspace(0.0, length, rings)
    a = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([np.cos(a), np.zeros_like(a), np.sin(a)], 1)
    pos = (ring[None] * radius + y[:, None, None] * np.array([0, 1.0, 0])).reshape(-1, 3)
    nrm = np.repeat(ring[None], rings, 0).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(rings - 1), np.arange(segments), indexing="ij")
    v0 = i * segments + j
    v1 = i * segments + (j + 1) % segments
    tris = np.stack([np.stack([v0, v0 + segments, v1], -1), np.stack([v1, v0 + segments, v1 + segments], -1)],
                    2).reshape(-1, 3)
    # caps
    caps, cap_pos, cap_nrm = [], [], []
    for end, sign in ((0, -1.0), (rings - 1, 1.0)):
        centre = len(pos) + len(cap_pos)
        cap_pos.append([0, y[end], 0])
        cap_nrm.append([0, sign, 0])
        base = end * segments
        for k in range(segments):
            a0, a1 = base + k, base + (k + 1) % segments
            caps.append([centre, a1, a0] if sign > 0 else [centre, a0, a1])
    pos = np.concatenate([pos, cap_pos])
    nrm = np.concatenate([nrm, cap_nrm])
    tris = np.concatenate([tris, np.array(caps)])
    return pos.astype(np.float32), nrm.astype(np.float32), tris.astype(np.uint32)


def chain_model(joints: int, length: float = 2.0, twist: float = 0.0, path=None) -> GltfWriter:
    """A tube skinned to a chain of ``joints`` bones along +Y, each vertex blended over two.

    Clip 'bend' rotates every joint a little about Z (and ``twist`` radians about Y
    spread over the chain), so the whole chain curls.
    """
    seg = length / joints
    rings = max(joints * 2 + 1, 9)
    pos, nrm, tris = tube(length, 0.1 * max(length / 2, 0.2), rings, 12)
    w = GltfWriter()
    # weights: linear between the two joints around each vertex's height
    s = np.clip(pos[:, 1] / seg - 0.5, 0, joints - 1)
    j0 = np.floor(s).astype(int)
    j1 = np.minimum(j0 + 1, joints - 1)
    t = s - j0
    jw = np.zeros((len(pos), 4), np.uint16)
    ww = np.zeros((len(pos), 4), np.float32)
    jw[:, 0], jw[:, 1] = j0, j1
    ww[:, 0], ww[:, 1] = 1 - t, t
    order = np.argsort(-ww, axis=1)
    jw = np.take_along_axis(jw, order, 1)
    ww = np.take_along_axis(ww, order, 1)
    attrs = {"POSITION": w.accessor(pos, min_max=True), "NORMAL": w.accessor(nrm),
             "JOINTS_0": w.accessor(jw), "WEIGHTS_0": w.accessor(ww)}
    mesh = w.mesh([{"attributes": attrs, "indices": w.accessor(tris.reshape(-1))}])
    nodes = [w.node(f"j{k}", translation=[0.0, 0.0 if k == 0 else seg, 0.0]) for k in range(joints)]
    for a, b in zip(nodes[:-1], nodes[1:], strict=True):
        w.doc.nodes[a].children.append(b)
    ibm = np.tile(np.eye(4), (joints, 1, 1))
    ibm[:, 1, 3] = -np.arange(joints) * seg
    skin = w.skin(nodes, ibm)
    w.scene([nodes[0], w.node("mesh", mesh=mesh, skin=skin)])
    times = np.array([0.0, 1.0])
    channels = []
    for k, n in enumerate(nodes):
        bend = 1.2 / joints * (0.5 + 0.5 * np.sin(k * 0.1))
        q = np.stack([quat.IDENTITY, quat.multiply(quat.from_axis_angle([0, 1, 0], twist / joints),
                                                   quat.from_axis_angle([0, 0, 1], bend))])
        channels.append((n, "rotation", times, q, "LINEAR"))
    w.animation("bend", channels)
    if path is not None:
        w.save_glb(path)
    return w


def twisted_pair(path, angle: float = np.pi) -> None:
    """Two bones along +Y; the second turns ``angle`` about its own long axis over the clip.

    The middle ring is weighted 50/50, where LBS collapses a 180-degree twist to a point.
    """
    pos, nrm, tris = tube(2.0, 0.2, 21, 24)
    w = GltfWriter()
    t = np.clip((pos[:, 1] - 0.5) / 1.0, 0, 1)  # blend over y in [0.5, 1.5]
    jw = np.zeros((len(pos), 4), np.uint16)
    ww = np.zeros((len(pos), 4), np.float32)
    first = t <= 0.5
    jw[:, 0] = np.where(first, 0, 1)
    jw[:, 1] = np.where(first, 1, 0)
    ww[:, 0] = np.where(first, 1 - t, t)
    ww[:, 1] = np.where(first, t, 1 - t)
    attrs = {"POSITION": w.accessor(pos, min_max=True), "NORMAL": w.accessor(nrm),
             "JOINTS_0": w.accessor(jw), "WEIGHTS_0": w.accessor(ww)}
    mesh = w.mesh([{"attributes": attrs, "indices": w.accessor(tris.reshape(-1))}])
    j1 = w.node("upper", translation=[0.0, 1.0, 0.0])
    j0 = w.node("lower", children=[j1])
    ibm = np.tile(np.eye(4), (2, 1, 1))
    ibm[1, 1, 3] = -1.0
    skin = w.skin([j0, j1], ibm)
    w.scene([j0, w.node("tube", mesh=mesh, skin=skin)])
    q = np.stack([quat.IDENTITY, quat.from_axis_angle([0, 1, 0], angle)])
    w.animation("twist", [(j1, "rotation", np.array([0.0, 1.0]), q, "LINEAR")])
    w.save_glb(path)


def morph_chain_model(path=None, joints: int = 10, influences: int = 8, targets: int = 5,
                      interp: str = "CUBICSPLINE") -> GltfWriter:
    """A tube skinned to a chain with ``influences`` joints per vertex (Gaussian falloff) and
    ``targets`` morph targets (position and normal deltas: bulges and a sideways lean), their
    weights animated by clip 'bend' with ``interp`` beside the bones: morph, then skin."""
    w = chain_model(joints)
    prim = w.doc.meshes[0].primitives[0]
    pos, _, _ = tube(2.0, 0.1, max(joints * 2 + 1, 9), 12)  # chain_model's tube
    seg = 2.0 / joints
    centre = (np.arange(joints) + 0.5) * seg
    fall = np.exp(-((pos[:, 1:2] - centre[None]) / (2.5 * seg)) ** 2)  # wide: all 8 count
    order = np.argsort(-fall, axis=1, kind="stable")[:, :influences]
    ww = np.take_along_axis(fall, order, 1)
    ww = (ww / ww.sum(1, keepdims=True)).astype(np.float32)
    jw = order.astype(np.uint16)
    for n in range(influences // 4):
        setattr(prim.attributes, f"JOINTS_{n}", w.accessor(np.ascontiguousarray(jw[:, 4 * n:4 * n + 4])))
        setattr(prim.attributes, f"WEIGHTS_{n}", w.accessor(np.ascontiguousarray(ww[:, 4 * n:4 * n + 4])))
    rng = np.random.default_rng(7)
    tlist = []
    for t in range(targets):
        radial = pos * np.array([1.0, 0.0, 1.0])
        bulge = radial * (0.5 * np.exp(-((pos[:, 1:2] - rng.uniform(0, 2)) / 0.3) ** 2))
        lean = np.array([0.1 * (t + 1), 0.0, 0.0]) * pos[:, 1:2] ** 2
        dn = rng.normal(0, 0.05, pos.shape)
        tlist.append({"POSITION": w.accessor((bulge + lean).astype(np.float32)),
                      "NORMAL": w.accessor(dn.astype(np.float32))})
    prim.targets = tlist
    w.doc.meshes[0].weights = [0.25] * targets
    w.doc.meshes[0].extras = {"targetNames": [f"shape{t}" for t in range(targets)]}
    times = np.array([0.0, 0.4, 1.0])
    keys = rng.uniform(-0.3, 1.2, (len(times), targets))
    if interp == "CUBICSPLINE":
        tangents = rng.normal(0, 1.0, (len(times), 2, targets))
        values = np.stack([tangents[:, 0], keys, tangents[:, 1]], axis=1).reshape(-1)
    else:
        values = keys.reshape(-1)
    mesh_node = len(w.doc.nodes) - 1
    anim = w.doc.animations[0]
    inp = w.accessor(times.astype(np.float32), min_max=True)
    out = w.accessor(values.astype(np.float32))
    from pygltflib import AnimationChannel, AnimationChannelTarget, AnimationSampler

    anim.samplers.append(AnimationSampler(input=inp, output=out, interpolation=interp))
    anim.channels.append(AnimationChannel(sampler=len(anim.samplers) - 1,
                                          target=AnimationChannelTarget(node=mesh_node, path="weights")))
    if path is not None:
        w.save_glb(path)
    return w


def tangent_chain_model(path=None) -> GltfWriter:
    """morph_chain_model with the file's tangents: TANGENT around the tube (mixed along it, the
    handedness w alternating) and TANGENT deltas on every target, so the tangents are morphed,
    then skinned with eight influences."""
    w = morph_chain_model(None)
    prim = w.doc.meshes[0].primitives[0]
    pos, _, _ = tube(2.0, 0.1, 21, 12)  # chain_model's tube (10 joints)
    around = np.stack([-pos[:, 2], np.zeros(len(pos)), pos[:, 0]], axis=1)
    around[np.linalg.norm(around, axis=1) < 1e-6] = (1.0, 0.0, 0.0)  # the caps' centres, on the axis
    t = around / np.linalg.norm(around, axis=1, keepdims=True) + np.array([0.0, 0.3, 0.0])
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    hand = np.where(np.arange(len(pos)) % 2, -1.0, 1.0)[:, None]
    prim.attributes.TANGENT = w.accessor(np.concatenate([t, hand], axis=1).astype(np.float32))
    rng = np.random.default_rng(11)
    for target in prim.targets:
        target["TANGENT"] = w.accessor(rng.normal(0, 0.1, t.shape).astype(np.float32))
    # UVs and a bumpy normal map, so the PBR draw programs read the tangents (the linker drops an
    # attribute nothing uses)
    uv = np.stack([np.arctan2(pos[:, 2], pos[:, 0]) / (2 * np.pi) + 0.5, pos[:, 1] / 2.0], axis=1)
    prim.attributes.TEXCOORD_0 = w.accessor(uv.astype(np.float32))
    prim.material = w.material("bumpy", normal_png=_normal_map_png(rng))
    if path is not None:
        w.save_glb(path)
    return w


def _normal_map_png(rng, size: int = 16) -> bytes:
    """A random bumpy tangent-space normal map (z up), PNG."""
    import io

    from PIL import Image

    n = np.concatenate([rng.normal(0, 0.4, (size, size, 2)), np.ones((size, size, 1))], axis=2)
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    png = io.BytesIO()
    Image.fromarray(((n * 0.5 + 0.5) * 255).astype(np.uint8)).save(png, "PNG")
    return png.getvalue()
