"""The crowd frame as one compiled numba kernel (cached on disk after the first run).

It does exactly what CrowdPipeline.reference does, instance by instance and
joint by joint inside compiled code: sample both clips (binary search per
channel; STEP / LINEAR with shortest-path slerp / CUBICSPLINE), blend in TRS
with the rest pose under unanimated channels and quaternion signs aligned to
the first clip, compose T @ R @ S, post-multiply the shake offset
T(trans f u) Rz Ry Rx, walk the topologically ordered parents, and write
world @ inverse_bind as float32. numpy stays the reference; this must agree.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _find(times, lo, hi, t):
    """Index k in [lo, hi-2] with times[k] <= t < times[k+1] (t already clamped)."""
    a, b = lo, hi - 1
    while b - a > 1:
        m = (a + b) >> 1
        if times[m] <= t:
            a = m
        else:
            b = m
    return a


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _locate(lstart, lend, lstep, times, bstride, t, lk, lu, ldt):
    """Per timeline at time t: the key block offset of k0, the step to k1's block (0 for a
    single key), u in [0, 1] and the key interval."""
    for line in range(lstart.shape[0]):
        lo, hi = lstart[line], lend[line]
        tc = min(max(t, times[lo]), times[hi - 1])
        if hi - lo < 2:
            lk[line, 0], lk[line, 1], lu[line], ldt[line] = 0, 0, 0.0, 0.0
            continue
        step = lstep[line]
        if step > 0.0:  # evenly keyed: a direct guess, then an exact fix-up
            k = lo + int((tc - times[lo]) / step)
            k = min(max(k, lo), hi - 2)
            while k < hi - 2 and times[k + 1] <= tc:
                k += 1
            while k > lo and times[k] > tc:
                k -= 1
        else:
            k = _find(times, lo, hi, tc)
        dt = times[k + 1] - times[k]
        u = (tc - times[k]) / dt if dt > 0 else 0.0
        lk[line, 0], lk[line, 1] = (k - lo) * bstride[line], bstride[line]
        lu[line], ldt[line] = min(max(u, 0.0), 1.0), dt


STEP, LIN3, LINQ, CUB3, CUBQ = 0, 1, 2, 3, 4  # channel kinds, each sampled by its own tight loop


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _sample(kind_end, target, poff, cbase, line, values, lk, lu, ldt, pose):
    """Write every channel into pose (J, 10): translation 0:3, rotation 3:7, scale 7:10.

    Channels come sorted by kind; channel c reads key k0 at cbase[c] + lk[line, 0] and k1 one
    block further (lk[line, 1], 0 for a single key, which then reads as a constant).
    """
    c = 0
    while c < kind_end[STEP]:  # STEP: k0 until the next key's time
        ln = line[c]
        a = cbase[c] + lk[ln, 0] + (lk[ln, 1] if lu[ln] >= 1.0 else 0)
        j, o = target[c], poff[c]
        for d in range(4 if o == 3 else 3):
            pose[j, o + d] = values[a + d]
        c += 1
    while c < kind_end[LIN3]:
        ln = line[c]
        a0 = cbase[c] + lk[ln, 0]
        a1 = a0 + lk[ln, 1]
        u = lu[ln]
        j, o = target[c], poff[c]
        pose[j, o] = values[a0] + (values[a1] - values[a0]) * u
        pose[j, o + 1] = values[a0 + 1] + (values[a1 + 1] - values[a0 + 1]) * u
        pose[j, o + 2] = values[a0 + 2] + (values[a1 + 2] - values[a0 + 2]) * u
        c += 1
    while c < kind_end[LINQ]:  # slerp on the shortest path
        ln = line[c]
        a0 = cbase[c] + lk[ln, 0]
        a1 = a0 + lk[ln, 1]
        u = lu[ln]
        j = target[c]
        x0, y0, z0, w0 = values[a0], values[a0 + 1], values[a0 + 2], values[a0 + 3]
        x1, y1, z1, w1 = values[a1], values[a1 + 1], values[a1 + 2], values[a1 + 3]
        dot = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1
        sign = 1.0
        if dot < 0.0:
            sign, dot = -1.0, -dot
        if u >= 1.0:
            pose[j, 3], pose[j, 4], pose[j, 5], pose[j, 6] = x1, y1, z1, w1
        elif dot > 0.9995:
            wa, wb = 1.0 - u, u * sign
            x, y, z, w = wa * x0 + wb * x1, wa * y0 + wb * y1, wa * z0 + wb * z1, wa * w0 + wb * w1
            inv = 1.0 / math.sqrt(x * x + y * y + z * z + w * w)
            pose[j, 3], pose[j, 4], pose[j, 5], pose[j, 6] = x * inv, y * inv, z * inv, w * inv
        else:
            # sin((1-u)th) = sin(th)cos(u th) - cos(th)sin(u th): one acos, one sin/cos pair
            th = math.acos(min(dot, 1.0))
            s = math.sqrt(1.0 - dot * dot)
            su, cu = math.sin(u * th), math.cos(u * th)
            wa = cu - dot * su / s
            wb = su / s * sign
            pose[j, 3], pose[j, 4] = wa * x0 + wb * x1, wa * y0 + wb * y1
            pose[j, 5], pose[j, 6] = wa * z0 + wb * z1, wa * w0 + wb * w1
        c += 1
    while c < kind_end[CUBQ]:  # CUBICSPLINE: Hermite, tangents scaled by the key interval
        ln = line[c]
        a0 = cbase[c] + lk[ln, 0]
        a1 = a0 + lk[ln, 1]
        u, dt = lu[ln], ldt[ln]
        j, o = target[c], poff[c]
        width = 4 if o == 3 else 3
        u2, u3 = u * u, u * u * u
        h00, h10 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u
        h01, h11 = -2 * u3 + 3 * u2, u3 - u2
        n = 0.0
        for d in range(width):
            v = (h00 * values[a0 + d] + h10 * dt * values[a0 + width + d]
                 + h01 * values[a1 + d] + h11 * dt * values[a1 - width + d])
            pose[j, o + d] = v
            n += v * v
        if width == 4:
            inv = 1.0 / math.sqrt(n)
            for d in range(4):
                pose[j, o + d] *= inv
        c += 1


@njit(cache=True, fastmath=True, error_model="numpy")
def crowd_frame(a_kind_end, a_target, a_poff, a_cbase, a_line, a_values, a_lstart, a_lend, a_lstep, a_times,
                a_bstride, a_lk, a_lu, a_ldt,
                b_kind_end, b_target, b_poff, b_cbase, b_line, b_values, b_lstart, b_lend, b_lstep, b_times,
                b_bstride, b_lk, b_lu, b_ldt,
                time_a, time_b, weight_b, shake, mod_level, mod_values, trig, trans, rot, unit,
                rest, parents, needed, fixed_index, fixed_matrix, joints, inverse_bind, affine, pa, pb, world, out):
    n_inst = time_a.shape[0]
    n_joint = parents.shape[0]
    fixed_slot = np.full(n_joint, -1, np.int64)
    for i in range(fixed_index.shape[0]):
        fixed_slot[fixed_index[i]] = i
    # Unanimated channels keep the rest pose: set once, since sampling only ever writes the
    # slots of animated channels (the same slots for every instance).
    pa[:] = rest
    pb[:] = rest
    for n in range(n_inst):
        _locate(a_lstart, a_lend, a_lstep, a_times, a_bstride, time_a[n], a_lk, a_lu, a_ldt)
        _sample(a_kind_end, a_target, a_poff, a_cbase, a_line, a_values, a_lk, a_lu, a_ldt, pa)
        _locate(b_lstart, b_lend, b_lstep, b_times, b_bstride, time_b[n], b_lk, b_lu, b_ldt)
        _sample(b_kind_end, b_target, b_poff, b_cbase, b_line, b_values, b_lk, b_lu, b_ldt, pb)
        wb = weight_b[n]
        wa = 1.0 - wb
        # the shake's sines and cosines once per distinct modifier (a handful), not per joint
        for lv in range(mod_values.shape[0]):
            f = shake[n] * mod_values[lv]
            trig[lv, 0], trig[lv, 1] = 1.0, 0.0
            trig[lv, 2], trig[lv, 3] = 1.0, 0.0
            trig[lv, 4], trig[lv, 5] = 1.0, 0.0
            if rot[0] != 0.0:
                trig[lv, 0], trig[lv, 1] = math.cos(rot[0] * f), math.sin(rot[0] * f)
            if rot[1] != 0.0:
                trig[lv, 2], trig[lv, 3] = math.cos(rot[1] * f), math.sin(rot[1] * f)
            if rot[2] != 0.0:
                trig[lv, 4], trig[lv, 5] = math.cos(rot[2] * f), math.sin(rot[2] * f)
        for j in range(n_joint):
            if not needed[j]:  # no skin joint below: nothing depends on it
                continue
            # blend in TRS space, B brought to A's hemisphere, then normalised
            dot = pa[j, 3] * pb[j, 3] + pa[j, 4] * pb[j, 4] + pa[j, 5] * pb[j, 5] + pa[j, 6] * pb[j, 6]
            sgn = -1.0 if dot < 0.0 else 1.0
            qx = wa * pa[j, 3] + wb * sgn * pb[j, 3]
            qy = wa * pa[j, 4] + wb * sgn * pb[j, 4]
            qz = wa * pa[j, 5] + wb * sgn * pb[j, 5]
            qw = wa * pa[j, 6] + wb * sgn * pb[j, 6]
            qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            if qn > 1e-12:
                inv = 1.0 / qn
                qx, qy, qz, qw = qx * inv, qy * inv, qz * inv, qw * inv
            else:
                qx, qy, qz, qw = 0.0, 0.0, 0.0, 1.0
            sx = wa * pa[j, 7] + wb * pb[j, 7]
            sy = wa * pa[j, 8] + wb * pb[j, 8]
            sz = wa * pa[j, 9] + wb * pb[j, 9]
            # local = T R S, kept in registers (scalars), not in a scratch matrix
            xx, yy, zz = qx * qx, qy * qy, qz * qz
            xy, xz, yz = qx * qy, qx * qz, qy * qz
            wx, wy, wz = qw * qx, qw * qy, qw * qz
            m00, m01, m02 = (1 - 2 * (yy + zz)) * sx, 2 * (xy - wz) * sy, 2 * (xz + wy) * sz
            m10, m11, m12 = 2 * (xy + wz) * sx, (1 - 2 * (xx + zz)) * sy, 2 * (yz - wx) * sz
            m20, m21, m22 = 2 * (xz - wy) * sx, 2 * (yz + wx) * sy, (1 - 2 * (xx + yy)) * sz
            m03 = wa * pa[j, 0] + wb * pb[j, 0]
            m13 = wa * pa[j, 1] + wb * pb[j, 1]
            m23 = wa * pa[j, 2] + wb * pb[j, 2]
            fs = fixed_slot[j]
            if fs >= 0:  # a rest matrix with shear, kept exact
                fm = fixed_matrix[fs]
                m00, m01, m02, m03 = fm[0, 0], fm[0, 1], fm[0, 2], fm[0, 3]
                m10, m11, m12, m13 = fm[1, 0], fm[1, 1], fm[1, 2], fm[1, 3]
                m20, m21, m22, m23 = fm[2, 0], fm[2, 1], fm[2, 2], fm[2, 3]
            # the shake: local @ T(trans f u) @ Rz Ry Rx
            lv = mod_level[j]
            f = shake[n] * mod_values[lv]
            if f != 0.0:
                cx, snx, cy, sny, cz, snz = (trig[lv, 0], trig[lv, 1], trig[lv, 2], trig[lv, 3],
                                             trig[lv, 4], trig[lv, 5])
                o00, o01, o02 = cz * cy, cz * sny * snx - snz * cx, cz * sny * cx + snz * snx
                o10, o11, o12 = snz * cy, snz * sny * snx + cz * cx, snz * sny * cx - cz * snx
                o20, o21, o22 = -sny, cy * snx, cy * cx
                o03, o13, o23 = trans[0] * f * unit, trans[1] * f * unit, trans[2] * f * unit
                m00, m01, m02, m03 = (m00 * o00 + m01 * o10 + m02 * o20, m00 * o01 + m01 * o11 + m02 * o21,
                                      m00 * o02 + m01 * o12 + m02 * o22, m00 * o03 + m01 * o13 + m02 * o23 + m03)
                m10, m11, m12, m13 = (m10 * o00 + m11 * o10 + m12 * o20, m10 * o01 + m11 * o11 + m12 * o21,
                                      m10 * o02 + m11 * o12 + m12 * o22, m10 * o03 + m11 * o13 + m12 * o23 + m13)
                m20, m21, m22, m23 = (m20 * o00 + m21 * o10 + m22 * o20, m20 * o01 + m21 * o11 + m22 * o21,
                                      m20 * o02 + m21 * o12 + m22 * o22, m20 * o03 + m21 * o13 + m22 * o23 + m23)
            # world = world[parent] @ local (affine 3x4)
            p = parents[j]
            if p < 0:
                world[j, 0, 0], world[j, 0, 1], world[j, 0, 2], world[j, 0, 3] = m00, m01, m02, m03
                world[j, 1, 0], world[j, 1, 1], world[j, 1, 2], world[j, 1, 3] = m10, m11, m12, m13
                world[j, 2, 0], world[j, 2, 1], world[j, 2, 2], world[j, 2, 3] = m20, m21, m22, m23
            else:
                for r in range(3):
                    w0, w1, w2, w3 = world[p, r, 0], world[p, r, 1], world[p, r, 2], world[p, r, 3]
                    world[j, r, 0] = w0 * m00 + w1 * m10 + w2 * m20
                    world[j, r, 1] = w0 * m01 + w1 * m11 + w2 * m21
                    world[j, r, 2] = w0 * m02 + w1 * m12 + w2 * m22
                    world[j, r, 3] = w0 * m03 + w1 * m13 + w2 * m23 + w3
        # palette = world[joint] @ inverse_bind, float32
        for k in range(joints.shape[0]):
            jj = joints[k]
            for r in range(3):
                w0, w1, w2, w3 = world[jj, r, 0], world[jj, r, 1], world[jj, r, 2], world[jj, r, 3]
                if affine:  # inverse binds with a (0, 0, 0, 1) bottom row: 12 fewer products
                    for c in range(3):
                        out[n, k, r, c] = w0 * inverse_bind[k, 0, c] + w1 * inverse_bind[k, 1, c] \
                            + w2 * inverse_bind[k, 2, c]
                    out[n, k, r, 3] = w0 * inverse_bind[k, 0, 3] + w1 * inverse_bind[k, 1, 3] \
                        + w2 * inverse_bind[k, 2, 3] + w3
                else:
                    for c in range(4):
                        out[n, k, r, c] = (w0 * inverse_bind[k, 0, c] + w1 * inverse_bind[k, 1, c]
                                           + w2 * inverse_bind[k, 2, c] + w3 * inverse_bind[k, 3, c])
            for c in range(4):
                out[n, k, 3, c] = inverse_bind[k, 3, c] if not affine else (1.0 if c == 3 else 0.0)
    return out


def _needed(parents: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """(J,) bool: the skin joints and their ancestors, all the palettes depend on."""
    need = np.zeros(len(parents), np.bool_)
    for j in joints:  # set-up time only
        while j >= 0 and not need[j]:
            need[j] = True
            j = parents[j]
    return need


class CrowdKernel:
    """Holds the packed clips and scratch buffers; called like CrowdPipeline.evaluate."""

    def __init__(self, pipeline, packed_a, packed_b):
        sk, skin = pipeline.skeleton, pipeline.skin
        self.p = pipeline
        self.a = packed_a
        self.b = packed_b
        j = sk.joint_count
        self.scratch = [np.empty((j, 10)), np.empty((j, 10)), np.zeros((j, 4, 4))]
        mod_values, mod_level = np.unique(pipeline.modifiers, return_inverse=True)
        self.static = (mod_level.astype(np.int64), mod_values.astype(np.float64),
                       np.zeros((len(mod_values), 6)), pipeline.trans, pipeline.rot, pipeline.unit,
                       np.concatenate([sk.rest_translation, sk.rest_rotation, sk.rest_scale], axis=1),
                       sk.parents.astype(np.int64), _needed(sk.parents, skin.joints),
                       sk.fixed_local_index.astype(np.int64), sk.fixed_local_matrix,
                       skin.joints.astype(np.int64), np.ascontiguousarray(skin.inverse_bind),
                       bool(np.all(skin.inverse_bind[:, 3] == [0.0, 0.0, 0.0, 1.0])))
        def clip_args(c):
            lines = len(c.lstart)
            # channels sorted by kind, so each kind runs as one branch-light loop
            quat, cubic = c.path == 1, c.interp == 2
            single = (c.lend - c.lstart)[c.line] < 2
            kind = np.where((c.interp == 0) | single, STEP,
                            np.where(cubic, np.where(quat, CUBQ, CUB3), np.where(quat, LINQ, LIN3)))
            order = np.argsort(kind, kind="stable")
            width = np.where(quat, 4, 3)
            cbase = c.lvoff[c.line] + c.coff + np.where(cubic, width, 0)  # CUBICSPLINE: value after in-tangent
            kind_end = np.searchsorted(kind[order], np.arange(5), side="right").astype(np.int64)
            poff = np.choose(c.path, [0, 3, 7]).astype(np.int64)
            return (kind_end, c.target[order], poff[order], cbase[order].astype(np.int64), c.line[order], c.values,
                    c.lstart, c.lend, c.lstep, c.times, c.bstride, np.zeros((lines, 2), np.int64), np.zeros(lines),
                    np.zeros(lines))

        self.clips = clip_args(packed_a) + clip_args(packed_b)

    def __call__(self, time_a, time_b, weight_b, shake, out=None):
        n = len(time_a)
        if out is None:
            out = np.empty((n, len(self.p.skin.joints), 4, 4), np.float32)
        return crowd_frame(*self.clips, np.asarray(time_a, np.float64), np.asarray(time_b, np.float64),
                           np.asarray(weight_b, np.float64), np.asarray(shake, np.float64),
                           *self.static, *self.scratch, out)
