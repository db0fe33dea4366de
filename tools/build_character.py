"""Build the bundled character, "skater": a snowboarder humanoid with a ponytail.

    python tools/build_character.py assets/skater.glb

The skin is one closed surface: a signed distance field of capsules and
ellipsoids (one or more per bone) joined with a smooth minimum, polygonised
with surface nets and snapped onto the surface with Newton steps. Normals are
the field's gradient. Each vertex is weighted to the bones whose shapes are
nearest (a softmax over their distances, the 4 largest kept), so every joint
region blends at least two bones. Colours (a livery: jacket, trousers, boots,
gloves, helmet, hair) are vertex colours. Clips: idle (breathing), walk (a
seamless loop), ride (snowboard stance), wave, jump. Deterministic: the same
script writes the same file.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from viewer.anim import quat  # noqa: E402
from viewer.io.gltf_writer import GltfWriter  # noqa: E402

# -- skeleton (bind pose: identity rotations, so local axes are the world axes) ------
# name, parent, world position (metres; +Y up, the character faces +Z, its left is +X)
JOINTS = [
    ("pelvis", None, (0.0, 0.98, 0.0)),
    ("spine_01", "pelvis", (0.0, 1.08, -0.005)),
    ("spine_02", "spine_01", (0.0, 1.20, -0.01)),
    ("chest", "spine_02", (0.0, 1.32, -0.01)),
    ("neck", "chest", (0.0, 1.50, -0.015)),
    ("head", "neck", (0.0, 1.60, 0.0)),
    ("ponytail_01", "head", (0.0, 1.70, -0.10)),
    ("ponytail_02", "ponytail_01", (0.0, 1.62, -0.15)),
    ("ponytail_03", "ponytail_02", (0.0, 1.53, -0.17)),
    ("ponytail_04", "ponytail_03", (0.0, 1.44, -0.18)),
]
for side, sx in (("l", 1.0), ("r", -1.0)):
    JOINTS += [
        (f"clavicle_{side}", "chest", (sx * 0.04, 1.44, -0.01)),
        (f"upperarm_{side}", f"clavicle_{side}", (sx * 0.19, 1.43, -0.02)),
        (f"lowerarm_{side}", f"upperarm_{side}", (sx * 0.38, 1.24, -0.03)),
        (f"hand_{side}", f"lowerarm_{side}", (sx * 0.55, 1.07, -0.01)),
        (f"thigh_{side}", "pelvis", (sx * 0.10, 0.93, 0.0)),
        (f"shin_{side}", f"thigh_{side}", (sx * 0.11, 0.51, 0.01)),
        (f"foot_{side}", f"shin_{side}", (sx * 0.115, 0.09, -0.01)),
        (f"toe_{side}", f"foot_{side}", (sx * 0.12, 0.03, 0.13)),
    ]
NAMES = [j[0] for j in JOINTS]
INDEX = {n: i for i, n in enumerate(NAMES)}
PARENTS = np.array([-1 if p is None else INDEX[p] for _, p, _ in JOINTS])
BIND = np.array([pos for _, _, pos in JOINTS], float)


def P(name):
    return BIND[INDEX[name]]


# -- shapes: (bone, kind, a, b, r0, r1, colour) ---------------------------------------
JACKET = (0.93, 0.42, 0.12)
JACKET_DARK = (0.10, 0.46, 0.52)
PANTS = (0.16, 0.20, 0.32)
BOOTS = (0.08, 0.08, 0.09)
GLOVES = (0.12, 0.12, 0.13)
SKIN = (0.80, 0.57, 0.44)
HELMET = (0.95, 0.95, 0.93)
HAIR = (0.32, 0.18, 0.08)


def shapes():
    s = []

    def capsule(bone, a, b, r0, r1, colour):
        s.append((bone, "capsule", np.asarray(a, float), np.asarray(b, float), r0, r1, colour))

    def ellipsoid(bone, centre, radii, colour):
        s.append((bone, "ellipsoid", np.asarray(centre, float), np.asarray(radii, float), 0, 0, colour))

    ellipsoid("pelvis", P("pelvis") + (0, -0.02, 0), (0.165, 0.11, 0.115), PANTS)
    ellipsoid("spine_01", P("spine_01") + (0, 0.02, 0), (0.155, 0.10, 0.105), JACKET)
    ellipsoid("spine_02", P("spine_02") + (0, 0.03, 0.005), (0.165, 0.11, 0.115), JACKET)
    ellipsoid("chest", P("chest") + (0, 0.06, 0.01), (0.185, 0.13, 0.125), JACKET)
    capsule("neck", P("neck") + (0, -0.03, 0), P("head") + (0, 0.0, 0), 0.055, 0.05, SKIN)
    ellipsoid("head", P("head") + (0, 0.08, 0.015), (0.095, 0.115, 0.105), SKIN)
    ellipsoid("head", P("head") + (0, 0.135, -0.02), (0.108, 0.085, 0.108), HELMET)
    ellipsoid("head", P("head") + (0, 0.065, 0.115), (0.018, 0.025, 0.02), SKIN)  # nose
    for a, b, r0, r1 in (("ponytail_01", "ponytail_02", 0.024, 0.022),
                         ("ponytail_02", "ponytail_03", 0.022, 0.019),
                         ("ponytail_03", "ponytail_04", 0.019, 0.015)):
        capsule(a, P(a), P(b), r0, r1, HAIR)
    capsule("ponytail_04", P("ponytail_04"), P("ponytail_04") + (0, -0.05, -0.005), 0.015, 0.006, HAIR)
    for side in "lr":
        capsule(f"clavicle_{side}", P(f"clavicle_{side}"), P(f"upperarm_{side}"), 0.07, 0.065, JACKET)
        capsule(f"upperarm_{side}", P(f"upperarm_{side}"), P(f"lowerarm_{side}"), 0.062, 0.05, JACKET)
        capsule(f"lowerarm_{side}", P(f"lowerarm_{side}"), P(f"hand_{side}"), 0.05, 0.04, JACKET_DARK)
        d = P(f"hand_{side}") - P(f"lowerarm_{side}")
        d /= np.linalg.norm(d)
        capsule(f"hand_{side}", P(f"hand_{side}") + d * 0.02, P(f"hand_{side}") + d * 0.09, 0.042, 0.035,
                GLOVES)
        capsule(f"thigh_{side}", P(f"thigh_{side}"), P(f"shin_{side}"), 0.085, 0.06, PANTS)
        capsule(f"shin_{side}", P(f"shin_{side}"), P(f"foot_{side}"), 0.06, 0.05, PANTS)
        capsule(f"foot_{side}", P(f"foot_{side}") + (0, -0.02, -0.03), P(f"toe_{side}") + (0, 0.0, -0.02),
                0.055, 0.045, BOOTS)
        capsule(f"toe_{side}", P(f"toe_{side}"), P(f"toe_{side}") + (0, 0.0, 0.05), 0.043, 0.035, BOOTS)
    return s


def shape_distances(points: np.ndarray, shape_list) -> np.ndarray:
    """(S, N) signed distances of points to every shape."""
    out = np.empty((len(shape_list), len(points)))
    for i, (_, kind, a, b, r0, r1, _) in enumerate(shape_list):
        if kind == "capsule":
            ab = b - a
            h = np.clip(((points - a) @ ab) / (ab @ ab), 0.0, 1.0)
            out[i] = np.linalg.norm(points - (a + h[:, None] * ab), axis=1) - (r0 + (r1 - r0) * h)
        else:  # ellipsoid, first-order distance estimate
            q = (points - a) / b
            k0 = np.linalg.norm(q, axis=1)
            k1 = np.linalg.norm(q / b, axis=1)
            out[i] = k0 * (k0 - 1.0) / np.maximum(k1, 1e-9)
    return out


def smooth_union(d: np.ndarray, k: float = 0.025) -> np.ndarray:
    """Exponential smooth minimum over the first axis: a fillet of size ~k at every join."""
    m = d.min(axis=0)
    return m - k * np.log(np.exp(-(d - m) / k).sum(axis=0))


def field(points, shape_list):
    return smooth_union(shape_distances(points, shape_list))


def gradient(points, shape_list, h=1e-4):
    g = np.empty_like(points)
    for a in range(3):
        e = np.zeros(3)
        e[a] = h
        g[:, a] = (field(points + e, shape_list) - field(points - e, shape_list)) / (2 * h)
    return g


# -- surface nets ------------------------------------------------------------------------

def surface_nets(shape_list, lo, hi, cell):
    nx, ny, nz = (np.ceil((hi - lo) / cell).astype(int) + 1)
    xs = lo[0] + cell * np.arange(nx)
    ys = lo[1] + cell * np.arange(ny)
    zs = lo[2] + cell * np.arange(nz)
    grid = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), -1).reshape(-1, 3)
    f = np.concatenate([field(chunk, shape_list) for chunk in np.array_split(grid, 32)])
    f = f.reshape(nx, ny, nz)
    inside = f < 0
    # per cell: sum of edge crossing points and their count
    acc = np.zeros((nx - 1, ny - 1, nz - 1, 3))
    cnt = np.zeros((nx - 1, ny - 1, nz - 1))
    corners = [(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    for c0 in corners:
        for axis in range(3):
            if c0[axis] == 1:
                continue
            c1 = list(c0)
            c1[axis] = 1
            sl0 = tuple(slice(c, c + n - 1) for c, n in zip(c0, (nx, ny, nz), strict=True))
            sl1 = tuple(slice(c, c + n - 1) for c, n in zip(c1, (nx, ny, nz), strict=True))
            f0, f1 = f[sl0], f[sl1]
            cross = (f0 < 0) != (f1 < 0)
            t = np.where(cross, f0 / np.where(cross, f0 - f1, 1.0), 0.0)
            base = np.stack(np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), np.arange(nz - 1),
                                        indexing="ij"), -1) + np.array(c0)
            pos = base.astype(float)
            pos[..., axis] += t
            acc += np.where(cross[..., None], pos, 0.0)
            cnt += cross
    active = cnt > 0
    vid = -np.ones(active.shape, np.int64)
    vid[active] = np.arange(active.sum())
    verts = lo + cell * (acc[active] / cnt[active][:, None])
    quads = []
    for axis in range(3):
        # grid edges along `axis` from point p to p + e_axis, with the 4 cells around it
        o1, o2 = [a for a in range(3) if a != axis]
        shape_e = [nx, ny, nz]
        shape_e[axis] -= 1
        sl0 = [slice(0, shape_e[0]), slice(0, shape_e[1]), slice(0, shape_e[2])]
        sl1 = list(sl0)
        sl1[axis] = slice(1, shape_e[axis] + 1)
        sign_change = inside[tuple(sl0)] != inside[tuple(sl1)]
        idx = np.argwhere(sign_change)
        # edges on the border have fewer than 4 cells: skip them (the field is positive there)
        ok = (idx[:, o1] > 0) & (idx[:, o2] > 0) & (idx[:, o1] < [nx, ny, nz][o1] - 1) & \
             (idx[:, o2] < [nx, ny, nz][o2] - 1)
        idx = idx[ok]
        cells = []
        for d1, d2 in ((0, 0), (1, 0), (1, 1), (0, 1)):
            c = idx.copy()
            c[:, o1] -= 1 - d1
            c[:, o2] -= 1 - d2
            cells.append(vid[c[:, 0], c[:, 1], c[:, 2]])
        quads.append(np.stack(cells, 1))
    quads = np.concatenate(quads)
    quads = quads[(quads >= 0).all(1)]
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return verts, tris


def build_mesh(cell=0.017):
    shape_list = shapes()
    lo = np.array([-0.75, -0.05, -0.35])
    hi = np.array([0.75, 1.90, 0.35])
    verts, tris = surface_nets(shape_list, lo, hi, cell)
    for _ in range(3):  # Newton steps onto the zero set
        g = gradient(verts, shape_list)
        verts = verts - (field(verts, shape_list) / np.maximum((g * g).sum(1), 1e-12))[:, None] * g
    normals = gradient(verts, shape_list)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    # orient every triangle along the outward field gradient
    p = verts[tris]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = (fn * normals[tris].mean(1)).sum(1) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    # drop degenerate triangles
    p = verts[tris]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    tris = tris[area > 1e-12]
    return verts, normals, tris, shape_list


def skin_weights(verts, shape_list, sigma=0.012):
    """Softmax over shape distances, summed per bone, 4 largest bones kept."""
    d = shape_distances(verts, shape_list)
    bone_of_shape = np.array([INDEX[s[0]] for s in shape_list])
    logits = -(d - d.min(0)) / sigma
    w_shape = np.exp(logits)
    w_bone = np.zeros((len(NAMES), len(verts)))
    np.add.at(w_bone, bone_of_shape, w_shape)
    order = np.argsort(-w_bone, axis=0)[:4].T
    w = np.take_along_axis(w_bone.T, order, 1)
    w[w < 0.02 * w[:, :1]] = 0.0  # drop negligible influences
    w /= w.sum(1, keepdims=True)
    j = np.where(w > 0, order, 0)
    return j.astype(np.uint8), w.astype(np.float32), d


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _surface_point(start, direction, shape_list):
    """Where a ray from inside the body leaves the skin (bisection), for placing eyes."""
    start = np.asarray(start, float)
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    lo, hi = 0.0, 0.3
    for _ in range(40):
        mid = (lo + hi) / 2
        if field((start + mid * d)[None], shape_list)[0] < 0:
            lo = mid
        else:
            hi = mid
    return start + lo * d


def vertex_colours(verts, d, shape_list):
    """Colours blended over the nearest shapes (soft seams), then the livery on top."""
    palette = np.array([s[6] for s in shape_list], float)
    w = np.exp(-(d - d.min(0)) / 0.004)
    col = (w.T @ palette) / w.sum(0)[:, None]
    share = w / w.sum(0)

    def soft(colour):  # per vertex, the share of shapes of this colour
        return share[np.all(np.isclose(palette, colour), axis=1)].sum(0)

    y, x, z = verts[:, 1], verts[:, 0], verts[:, 2]

    def paint(mask_weight, colour):
        nonlocal col
        col = col + mask_weight[:, None] * (np.asarray(colour) - col)

    jacket = soft(JACKET)
    band = 1 - _smoothstep(0.022, 0.045, np.abs(y - 1.24))
    sleeve = _smoothstep(0.22, 0.24, np.abs(x)) * (1 - _smoothstep(0.014, 0.036, np.abs(np.abs(x) - 0.3)))
    paint(jacket * np.maximum(band, sleeve), JACKET_DARK)
    paint(jacket * (1 - _smoothstep(0.004, 0.014, np.abs(x))) * (z > 0), (0.2, 0.2, 0.22))
    helmet = soft(HELMET)
    paint(helmet * (1 - _smoothstep(0.016, 0.034, np.abs(x))), JACKET)
    head = P("head")
    mouth = _surface_point(head + (0, 0.03, 0.0), (0, 0, 1), shape_list)
    m = np.abs(verts - mouth) / np.array([0.022, 0.005, 0.03])
    paint(1 - _smoothstep(0.8, 1.2, np.linalg.norm(m, axis=1)), (0.55, 0.25, 0.22))
    boots = soft(BOOTS)
    paint(boots * (1 - _smoothstep(0.025, 0.035, y)), (0.55, 0.55, 0.55))
    return np.concatenate([col, np.ones((len(col), 1))], 1).astype(np.float32)


# -- clips -------------------------------------------------------------------------------

FPS = 30


def euler(x=0.0, y=0.0, z=0.0):
    """Quaternion of rotations about X, then Y, then Z (radians), as R = Rz Ry Rx."""
    qx = quat.from_axis_angle(np.array([1.0, 0, 0]), np.asarray(x, float))
    qy = quat.from_axis_angle(np.array([0, 1.0, 0]), np.asarray(y, float))
    qz = quat.from_axis_angle(np.array([0, 0, 1.0]), np.asarray(z, float))
    return quat.multiply(qz, quat.multiply(qy, qx))


class ClipBuilder:
    def __init__(self, duration):
        self.times = np.arange(int(round(duration * FPS)) + 1) / FPS
        self.phase = self.times / duration * 2 * np.pi  # one loop over the clip
        self.rot = {}
        self.trans = {}

    def rotate(self, joint, x=0.0, y=0.0, z=0.0):
        n = len(self.times)
        self.rot[joint] = euler(np.broadcast_to(x, n), np.broadcast_to(y, n), np.broadcast_to(z, n))

    def translate(self, joint, offset):
        self.trans[joint] = P(joint) - (BIND[PARENTS[INDEX[joint]]] if PARENTS[INDEX[joint]] >= 0 else 0) \
            + np.asarray(offset, float)

    def channels(self, node_of):
        out = []
        for j, q in self.rot.items():
            out.append((node_of[j], "rotation", self.times, q.astype(np.float32), "LINEAR"))
        for j, t in self.trans.items():
            out.append((node_of[j], "translation", self.times, t.astype(np.float32), "LINEAR"))
        return out


def idle():
    c = ClipBuilder(4.0)
    ph = c.phase
    br = np.sin(ph)  # one breath per clip
    c.rotate("spine_02", x=-0.02 * br)
    c.rotate("chest", x=-0.03 * br)
    c.rotate("neck", x=0.02 * br)
    c.rotate("head", x=0.015 * br + 0.02 * np.sin(2 * ph), y=0.08 * np.sin(ph + 0.5))
    for side, s in (("l", 1), ("r", -1)):
        c.rotate(f"clavicle_{side}", z=s * 0.02 * br)
        c.rotate(f"upperarm_{side}", z=s * (-0.62 + 0.02 * br), x=0.03 * np.sin(ph + 1))
        c.rotate(f"lowerarm_{side}", x=-0.12 - 0.03 * br)
    c.translate("pelvis", np.stack([np.zeros_like(ph), -0.004 * (1 - np.cos(ph)), np.zeros_like(ph)], 1))
    for k, a in enumerate(("ponytail_01", "ponytail_02", "ponytail_03")):
        c.rotate(a, x=0.05 * np.sin(ph - 0.6 * k), z=0.03 * np.sin(2 * ph - 0.5 * k))
    return c


def walk():
    c = ClipBuilder(1.1)
    ph = c.phase
    for side, s, off in (("l", 1, 0.0), ("r", -1, np.pi)):
        p = ph + off
        c.rotate(f"thigh_{side}", x=-0.45 * np.sin(p) - 0.05)
        knee = 0.55 * np.clip(np.sin(p - 1.3), 0, None) ** 1.2 + 0.1
        c.rotate(f"shin_{side}", x=knee)
        c.rotate(f"foot_{side}", x=0.25 * np.sin(p + 0.6) - 0.05)
        c.rotate(f"upperarm_{side}", x=0.38 * np.sin(p), z=s * -0.6)
        c.rotate(f"lowerarm_{side}", x=-0.25 - 0.15 * np.clip(np.sin(p), 0, None))
    c.rotate("pelvis", y=0.10 * np.sin(ph), z=0.04 * np.sin(ph))
    c.rotate("spine_02", y=-0.08 * np.sin(ph))
    c.rotate("chest", y=-0.08 * np.sin(ph), x=0.04)
    c.rotate("head", y=0.1 * np.sin(ph), x=-0.04)
    bob = -0.025 * np.cos(2 * ph) - 0.02
    c.translate("pelvis", np.stack([0.015 * np.sin(ph), bob, np.zeros_like(ph)], 1))
    for k, a in enumerate(("ponytail_01", "ponytail_02", "ponytail_03")):
        c.rotate(a, x=0.18 + 0.1 * np.sin(2 * ph - 0.8 * (k + 1)), z=0.08 * np.sin(ph - 0.7 * k))
    return c


def ride():
    c = ClipBuilder(2.4)
    ph = c.phase
    sway = np.sin(ph)
    c.rotate("pelvis", y=np.pi / 2 * 0.85, x=0.05 * sway)
    c.translate("pelvis", np.stack([np.zeros_like(ph), -0.14 + 0.02 * np.sin(2 * ph), 0.01 * sway], 1))
    c.rotate("spine_01", x=0.15, y=-0.1)
    c.rotate("chest", x=0.1, y=-0.55 + 0.08 * sway)
    c.rotate("head", y=-0.75 + 0.1 * sway, x=-0.1)
    for side, s in (("l", 1), ("r", -1)):
        c.rotate(f"thigh_{side}", x=-0.6, z=s * 0.22)
        c.rotate(f"shin_{side}", x=0.95 + 0.05 * np.sin(2 * ph))
        c.rotate(f"foot_{side}", x=-0.35, z=-s * 0.2)
        c.rotate(f"upperarm_{side}", z=s * (0.75 + 0.12 * np.sin(ph + s)), x=-0.25)
        c.rotate(f"lowerarm_{side}", x=-0.4, z=s * 0.2)
    for k, a in enumerate(("ponytail_01", "ponytail_02", "ponytail_03")):
        c.rotate(a, x=0.35 + 0.08 * np.sin(3 * ph - k), z=0.1 * np.sin(ph - 0.5 * k))
    return c


def wave():
    c = ClipBuilder(2.5)
    t = c.times / 2.5
    ph = c.phase
    up = np.clip(np.sin(np.pi * t) * 1.6, 0, 1)  # raise, hold, lower
    rest = 1 - up
    c.rotate("upperarm_r", z=-up * 2.0 + rest * 0.62, x=-0.15 * up)
    c.rotate("lowerarm_r", z=-up * (0.35 + 0.45 * np.sin(4 * ph)), x=-0.1 * up - 0.15 * rest)
    c.rotate("hand_r", z=-up * 0.2 * np.sin(4 * ph + 0.7))
    c.rotate("upperarm_l", z=-0.62)
    c.rotate("lowerarm_l", x=-0.15)
    c.rotate("chest", z=0.05 * up, y=0.04 * np.sin(ph))
    c.rotate("head", z=0.06 * up, y=-0.1 * up, x=-0.05 * up)
    for k, a in enumerate(("ponytail_01", "ponytail_02", "ponytail_03")):
        c.rotate(a, z=0.06 * np.sin(2 * ph - 0.6 * k))
    return c


def jump():
    c = ClipBuilder(1.6)
    t = c.times / 1.6
    crouch = np.exp(-((t - 0.18) / 0.09) ** 2) + np.exp(-((t - 0.82) / 0.08) ** 2) * 0.8
    air = np.clip(np.sin(np.pi * (t - 0.3) / 0.45), 0, None) * (t > 0.3) * (t < 0.75)
    height = 0.35 * air - 0.18 * crouch
    c.translate("pelvis", np.stack([np.zeros_like(t), height, 0.03 * air], 1))
    c.rotate("pelvis", x=0.15 * crouch)
    c.rotate("spine_02", x=0.2 * crouch - 0.1 * air)
    for side, s in (("l", 1), ("r", -1)):
        c.rotate(f"thigh_{side}", x=-1.0 * crouch - 0.6 * air)
        c.rotate(f"shin_{side}", x=1.6 * crouch + 1.0 * air)
        c.rotate(f"foot_{side}", x=-0.6 * crouch + 0.3 * air)
        c.rotate(f"upperarm_{side}", z=s * (-0.6 + 2.6 * air), x=0.6 * crouch)
        c.rotate(f"lowerarm_{side}", x=-0.3 - 0.3 * air)
    for a in ("ponytail_01", "ponytail_02", "ponytail_03"):
        c.rotate(a, x=-0.4 * air + 0.3 * crouch)
    return c


def eye_spheres(shape_list, radius=0.013, rings=10, segments=16):
    """Two small spheres sunk into the face: separate geometry, rigidly on the head joint."""
    head = P("head")
    v_all, n_all, t_all = [], [], []
    for sx in (-1, 1):
        centre = _surface_point(head + (sx * 0.032, 0.085, 0.0), (sx * 0.25, 0.0, 1.0), shape_list)
        centre = centre - np.array([sx * 0.25, 0, 1]) / np.linalg.norm([0.25, 0, 1]) * radius * 0.45
        th = np.linspace(0, np.pi, rings + 1)[:, None]
        ph = np.linspace(0, 2 * np.pi, segments + 1)[None, :]
        n = np.stack([np.sin(th) * np.cos(ph), np.cos(th) * np.ones_like(ph), np.sin(th) * np.sin(ph)], -1)
        n = n.reshape(-1, 3)
        base = sum(len(v) for v in v_all)
        v_all.append(centre + radius * n)
        n_all.append(n)
        i, j = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
        a = i * (segments + 1) + j
        b = a + segments + 1
        quads = np.stack([a, a + 1, b + 1, b], -1).reshape(-1, 4) + base
        t_all.append(np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]))
    verts, normals, tris = np.concatenate(v_all), np.concatenate(n_all), np.concatenate(t_all)
    p = verts[tris]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = (fn * normals[tris].mean(1)).sum(1) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    # a white eyeball with a dark iris facing forward
    forward = normals[:, 2] > 0.75
    colours = np.where(forward[:, None], [0.07, 0.06, 0.08, 1.0], [0.93, 0.93, 0.92, 1.0])
    return verts, normals, tris, colours.astype(np.float32)


def skinned_attributes(w: GltfWriter, positions, normals, colours, joints, weights) -> dict:
    """Vertex accessors of a skinned primitive: colours as normalized bytes, joints as bytes."""
    vertex_buffer = 34962
    return {
        "POSITION": w.accessor(positions.astype(np.float32), min_max=True, target=vertex_buffer),
        "NORMAL": w.accessor(normals.astype(np.float32), target=vertex_buffer),
        "COLOR_0": w.accessor(np.round(colours * 255).astype(np.uint8), normalized=True, target=vertex_buffer),
        "JOINTS_0": w.accessor(joints.astype(np.uint8), target=vertex_buffer),
        "WEIGHTS_0": w.accessor(weights.astype(np.float32), target=vertex_buffer),
    }


def main(out: str):
    verts, normals, tris, shape_list = build_mesh()
    joints, weights, d = skin_weights(verts, shape_list)
    colours = vertex_colours(verts, d, shape_list)
    w = GltfWriter()
    node_of = {}
    for i, (name, parent, pos) in enumerate(JOINTS):
        local = np.asarray(pos) - (BIND[PARENTS[i]] if parent is not None else 0)
        node_of[name] = w.node(name, translation=[float(v) for v in local])
    for i, (_, parent, _) in enumerate(JOINTS):
        if parent is not None:
            w.doc.nodes[node_of[parent]].children.append(node_of[NAMES[i]])
    attrs = skinned_attributes(w, verts, normals, colours, joints, weights)
    mat = w.material("skater", base_color=(1, 1, 1, 1))
    ev, en, et, ec = eye_spheres(shape_list)
    eye_joints = np.zeros((len(ev), 4), np.uint8)
    eye_joints[:, 0] = INDEX["head"]
    eye_weights = np.zeros((len(ev), 4), np.float32)
    eye_weights[:, 0] = 1.0
    eye_attrs = skinned_attributes(w, ev, en, ec, eye_joints, eye_weights)
    mesh = w.mesh([{"attributes": attrs, "indices": w.accessor(tris.reshape(-1).astype(np.uint32),
                                                               target=34963), "material": mat},
                   {"attributes": eye_attrs, "indices": w.accessor(et.reshape(-1).astype(np.uint16),
                                                                   target=34963), "material": mat}],
                  name="skater")
    ibm = np.tile(np.eye(4), (len(JOINTS), 1, 1))
    ibm[:, :3, 3] = -BIND
    skin = w.skin([node_of[n] for n in NAMES], ibm, name="skater")
    body = w.node("skater_mesh", mesh=mesh, skin=skin)
    w.scene([node_of["pelvis"], body])
    for name, builder in (("idle", idle), ("walk", walk), ("ride", ride), ("wave", wave), ("jump", jump)):
        w.animation(name, builder().channels(node_of))
    w.save_glb(out)
    nz = (weights > 0).sum(1)
    print(f"wrote {out}: {len(verts)} vertices, {len(tris)} triangles, {len(JOINTS)} joints, "
          f"influences per vertex {nz.min()}..{nz.max()} (mean {nz.mean():.2f})")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "assets/skater.glb")
