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
def _locate(lstart, lend, lstep, times, t, lk, lu, ldt):
    """Key interval of every timeline at time t: k0 (single-key: k0 == k1), u in [0, 1], length."""
    for line in range(lstart.shape[0]):
        lo, hi = lstart[line], lend[line]
        tc = min(max(t, times[lo]), times[hi - 1])
        if hi - lo < 2:
            lk[line], lu[line], ldt[line] = lo, 0.0, 0.0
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
        lk[line], lu[line], ldt[line] = k, min(max(u, 0.0), 1.0), dt


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _sample(path, interp, target, line, coff, values, lstart, lend, lvoff, bstride, lk, lu, ldt, pose):
    """Write every channel into pose (J, 10): translation 0:3, rotation 3:7, scale 7:10."""
    for c in range(path.shape[0]):
        ln = line[c]
        p, ip, j, st = path[c], interp[c], target[c], bstride[ln]
        width = 4 if p == 1 else 3
        vbase = width if ip == 2 else 0  # CUBICSPLINE: the value sits after the in-tangent
        single = lend[ln] - lstart[ln] < 2
        kk = lk[ln] - lstart[ln]
        u, dt = lu[ln], ldt[ln]
        a0 = lvoff[ln] + kk * st + coff[c] + vbase
        a1 = a0 if single else a0 + st
        o = 0 if p == 0 else (3 if p == 1 else 7)
        if ip == 0 or single:  # STEP (or a single key)
            src = a0 if u < 1.0 else a1
            for d in range(width):
                pose[j, o + d] = values[src + d]
        elif ip == 1:
            if p == 1:  # slerp on the shortest path
                dot = 0.0
                for d in range(4):
                    dot += values[a0 + d] * values[a1 + d]
                sign = 1.0
                if dot < 0.0:
                    sign, dot = -1.0, -dot
                if u >= 1.0:
                    for d in range(4):
                        pose[j, o + d] = values[a1 + d]
                elif dot > 0.9995:
                    n = 0.0
                    for d in range(4):
                        v = (1.0 - u) * values[a0 + d] + u * sign * values[a1 + d]
                        pose[j, o + d] = v
                        n += v * v
                    n = math.sqrt(n)
                    for d in range(4):
                        pose[j, o + d] /= n
                else:
                    # sin((1-u)th) = sin(th)cos(u th) - cos(th)sin(u th): one acos, one sin/cos pair
                    th = math.acos(min(dot, 1.0))
                    s = math.sqrt(1.0 - dot * dot)
                    su, cu = math.sin(u * th), math.cos(u * th)
                    wa = cu - dot * su / s
                    wb = su / s * sign
                    for d in range(4):
                        pose[j, o + d] = wa * values[a0 + d] + wb * values[a1 + d]
            else:
                for d in range(width):
                    pose[j, o + d] = values[a0 + d] + (values[a1 + d] - values[a0 + d]) * u
        else:  # CUBICSPLINE: Hermite, tangents scaled by the key interval
            u2, u3 = u * u, u * u * u
            h00, h10 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u
            h01, h11 = -2 * u3 + 3 * u2, u3 - u2
            out0 = a0 + width  # out-tangent of k0
            in1 = a1 - width  # in-tangent of k1
            n = 0.0
            for d in range(width):
                v = (h00 * values[a0 + d] + h10 * dt * values[out0 + d]
                     + h01 * values[a1 + d] + h11 * dt * values[in1 + d])
                pose[j, o + d] = v
                n += v * v
            if p == 1:
                n = math.sqrt(n)
                for d in range(4):
                    pose[j, o + d] /= n


@njit(cache=True, fastmath=True, error_model="numpy")
def crowd_frame(a_path, a_interp, a_target, a_line, a_coff, a_values, a_lstart, a_lend, a_lvoff,
                a_bstride, a_lstep, a_times, a_lk, a_lu, a_ldt,
                b_path, b_interp, b_target, b_line, b_coff, b_values, b_lstart, b_lend, b_lvoff,
                b_bstride, b_lstep, b_times, b_lk, b_lu, b_ldt,
                time_a, time_b, weight_b, shake, mod_level, mod_values, trig, trans, rot, unit,
                rest, parents, fixed_index, fixed_matrix, joints, inverse_bind, affine, pa, pb, local, world, out):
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
        _locate(a_lstart, a_lend, a_lstep, a_times, time_a[n], a_lk, a_lu, a_ldt)
        _sample(a_path, a_interp, a_target, a_line, a_coff, a_values, a_lstart, a_lend, a_lvoff,
                a_bstride, a_lk, a_lu, a_ldt, pa)
        _locate(b_lstart, b_lend, b_lstep, b_times, time_b[n], b_lk, b_lu, b_ldt)
        _sample(b_path, b_interp, b_target, b_line, b_coff, b_values, b_lstart, b_lend, b_lvoff,
                b_bstride, b_lk, b_lu, b_ldt, pb)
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
            # blend in TRS space, B brought to A's hemisphere, then normalised
            dot = pa[j, 3] * pb[j, 3] + pa[j, 4] * pb[j, 4] + pa[j, 5] * pb[j, 5] + pa[j, 6] * pb[j, 6]
            sgn = -1.0 if dot < 0.0 else 1.0
            qx = wa * pa[j, 3] + wb * sgn * pb[j, 3]
            qy = wa * pa[j, 4] + wb * sgn * pb[j, 4]
            qz = wa * pa[j, 5] + wb * sgn * pb[j, 5]
            qw = wa * pa[j, 6] + wb * sgn * pb[j, 6]
            qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            if qn > 1e-12:
                qx, qy, qz, qw = qx / qn, qy / qn, qz / qn, qw / qn
            else:
                qx, qy, qz, qw = 0.0, 0.0, 0.0, 1.0
            sx = wa * pa[j, 7] + wb * pb[j, 7]
            sy = wa * pa[j, 8] + wb * pb[j, 8]
            sz = wa * pa[j, 9] + wb * pb[j, 9]
            # local = T R S
            xx, yy, zz = qx * qx, qy * qy, qz * qz
            xy, xz, yz = qx * qy, qx * qz, qy * qz
            wx, wy, wz = qw * qx, qw * qy, qw * qz
            m = local
            m[0, 0] = (1 - 2 * (yy + zz)) * sx
            m[0, 1] = 2 * (xy - wz) * sy
            m[0, 2] = 2 * (xz + wy) * sz
            m[1, 0] = 2 * (xy + wz) * sx
            m[1, 1] = (1 - 2 * (xx + zz)) * sy
            m[1, 2] = 2 * (yz - wx) * sz
            m[2, 0] = 2 * (xz - wy) * sx
            m[2, 1] = 2 * (yz + wx) * sy
            m[2, 2] = (1 - 2 * (xx + yy)) * sz
            m[0, 3] = wa * pa[j, 0] + wb * pb[j, 0]
            m[1, 3] = wa * pa[j, 1] + wb * pb[j, 1]
            m[2, 3] = wa * pa[j, 2] + wb * pb[j, 2]
            fs = fixed_slot[j]
            if fs >= 0:
                for r in range(3):
                    for c in range(4):
                        m[r, c] = fixed_matrix[fs, r, c]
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
                for r in range(3):
                    r0, r1, r2, r3 = m[r, 0], m[r, 1], m[r, 2], m[r, 3]
                    m[r, 0] = r0 * o00 + r1 * o10 + r2 * o20
                    m[r, 1] = r0 * o01 + r1 * o11 + r2 * o21
                    m[r, 2] = r0 * o02 + r1 * o12 + r2 * o22
                    m[r, 3] = r0 * o03 + r1 * o13 + r2 * o23 + r3
            # world = world[parent] @ local (affine 3x4)
            p = parents[j]
            if p < 0:
                for r in range(3):
                    for c in range(4):
                        world[j, r, c] = m[r, c]
            else:
                for r in range(3):
                    w0, w1, w2 = world[p, r, 0], world[p, r, 1], world[p, r, 2]
                    for c in range(3):
                        world[j, r, c] = w0 * m[0, c] + w1 * m[1, c] + w2 * m[2, c]
                    world[j, r, 3] = w0 * m[0, 3] + w1 * m[1, 3] + w2 * m[2, 3] + world[p, r, 3]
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


class CrowdKernel:
    """Holds the packed clips and scratch buffers; called like CrowdPipeline.evaluate."""

    def __init__(self, pipeline, packed_a, packed_b):
        sk, skin = pipeline.skeleton, pipeline.skin
        self.p = pipeline
        self.a = packed_a
        self.b = packed_b
        j = sk.joint_count
        self.scratch = [np.empty((j, 10)), np.empty((j, 10)), np.zeros((4, 4)), np.zeros((j, 4, 4))]
        mod_values, mod_level = np.unique(pipeline.modifiers, return_inverse=True)
        self.static = (mod_level.astype(np.int64), mod_values.astype(np.float64),
                       np.zeros((len(mod_values), 6)), pipeline.trans, pipeline.rot, pipeline.unit,
                       np.concatenate([sk.rest_translation, sk.rest_rotation, sk.rest_scale], axis=1),
                       sk.parents.astype(np.int64),
                       sk.fixed_local_index.astype(np.int64), sk.fixed_local_matrix,
                       skin.joints.astype(np.int64), np.ascontiguousarray(skin.inverse_bind),
                       bool(np.all(skin.inverse_bind[:, 3] == [0.0, 0.0, 0.0, 1.0])))
        def clip_args(c):
            lines = len(c.lstart)
            return (c.path, c.interp, c.target, c.line, c.coff, c.values, c.lstart, c.lend, c.lvoff,
                    c.bstride, c.lstep, c.times, np.zeros(lines, np.int64), np.zeros(lines), np.zeros(lines))

        self.clips = clip_args(packed_a) + clip_args(packed_b)

    def __call__(self, time_a, time_b, weight_b, shake, out=None):
        n = len(time_a)
        if out is None:
            out = np.empty((n, len(self.p.skin.joints), 4, 4), np.float32)
        return crowd_frame(*self.clips, np.asarray(time_a, np.float64), np.asarray(time_b, np.float64),
                           np.asarray(weight_b, np.float64), np.asarray(shake, np.float64),
                           *self.static, *self.scratch, out)
