"""The crowd frame as one compiled numba kernel (cached on disk after the first run).

It does what CrowdPipeline.reference does, instance by instance inside
compiled code: sample both clips (one key search per timeline, then each
channel kind over a contiguous run of the key blocks: STEP, LINEAR with
shortest-path slerp, CUBICSPLINE), blend in TRS with the rest pose under
unanimated channels and quaternion signs aligned to the first clip, compose
T @ R @ S, post-multiply the shake offset T(trans f u) Rz Ry Rx, walk the
topologically ordered parents (skipping nodes no skin joint needs), and write
world @ inverse_bind as float32. numpy stays the reference; this must agree
(tests/anim/test_crowd.py).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange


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


# D. Eberly, "A fast and accurate algorithm for computing SLERP" (JGT 2011): the slerp weights
# sin((1-u) th) / sin th and sin(u th) / sin th as 8-term polynomials in u^2 and cos th - 1.
_MU = 1.90110745351730037
_EU = tuple([1.0 / (i * (2 * i + 1)) for i in range(1, 8)] + [_MU / (8 * 17)])
_EV = tuple([i / (2 * i + 1) for i in range(1, 8)] + [_MU * 8 / 17])


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _slerp_weights(u, dot):
    """(weight of q0, weight of q1) for cos th = dot, with no acos, sin or division."""
    xm1, d = dot - 1.0, 1.0 - u
    u2, d2 = u * u, d * d
    ct = cd = 1.0
    for i in range(7, -1, -1):
        ct = 1.0 + (_EU[i] * u2 - _EV[i]) * xm1 * ct
        cd = 1.0 + (_EU[i] * d2 - _EV[i]) * xm1 * cd
    return d * cd, u * ct


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _sample(lstart, lend, lstep, times, bstride, lvoff, sbase, kinds, values, t, out):
    """Sample every channel of a clip at time t into ``out`` (its sampled-block layout).

    Per timeline: find the key interval once, then run each channel kind over its contiguous
    range of the key blocks (STEP copies, LIN3 lerps element-wise, LINQ slerps quaternion by
    quaternion, CUB3 / CUBQ evaluate Hermite on (in, value, out) triples). A single-key
    timeline reads key 0 twice with u = 0, which every kind turns into that key.
    """
    for line in range(lstart.shape[0]):
        lo, hi = lstart[line], lend[line]
        st = bstride[line]
        tc = min(max(t, times[lo]), times[hi - 1])
        s0 = s1 = 0.0  # Catmull-Rom tangent scales (0 for a single key)
        if hi - lo < 2:
            b0 = lvoff[line]
            b1, u, dt = b0, 0.0, 0.0
            bm = bp = b0
        else:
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
            u = min(max(u, 0.0), 1.0)
            b0 = lvoff[line] + (k - lo) * st
            b1 = b0 + st
            if kinds[line, 8] > kinds[line, 6]:  # Catmull-Rom channels: the neighbour keys too
                km, kp = max(k - 1, lo), min(k + 2, hi - 1)
                bm, bp = lvoff[line] + (km - lo) * st, lvoff[line] + (kp - lo) * st
                span0, span1 = times[k + 1] - times[km], times[kp] - times[k]
                s0 = dt / span0 if span0 > 0 else 0.0
                s1 = dt / span1 if span1 > 0 else 0.0
            else:
                bm = bp = b0
        so = sbase[line]
        e0, e1, e2, e3, e4, e5 = kinds[line, 0], kinds[line, 1], kinds[line, 2], kinds[line, 3], \
            kinds[line, 4], kinds[line, 5]
        src = b0 if u < 1.0 else b1
        for i in range(e0, e1):  # STEP
            out[so + i] = values[src + i]
        for i in range(e1, e2):  # LINEAR translation / scale: element-wise
            out[so + i] = values[b0 + i] + (values[b1 + i] - values[b0 + i]) * u
        for i in range(e2, e3, 4):  # LINEAR rotation: slerp on the shortest path
            x0, y0, z0, w0 = values[b0 + i], values[b0 + i + 1], values[b0 + i + 2], values[b0 + i + 3]
            x1, y1, z1, w1 = values[b1 + i], values[b1 + i + 1], values[b1 + i + 2], values[b1 + i + 3]
            dot = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1
            sign = 1.0
            if dot < 0.0:
                sign, dot = -1.0, -dot
            if u >= 1.0:
                wa, wb = 0.0, 1.0
            elif dot > 0.9995:
                wa, wb = 1.0 - u, u * sign
                x, y, z, w = wa * x0 + wb * x1, wa * y0 + wb * y1, wa * z0 + wb * z1, wa * w0 + wb * w1
                inv = 1.0 / math.sqrt(x * x + y * y + z * z + w * w)
                wa, wb = wa * inv, wb * inv
            elif dot > 0.7:  # up to 91 degrees apart: Eberly's polynomial, within 2e-8 of the weights
                wa, wb = _slerp_weights(u, dot)
                wb *= sign
            else:
                # sin((1-u)th) = sin(th)cos(u th) - cos(th)sin(u th): one acos, one sin/cos pair
                th = math.acos(min(dot, 1.0))
                sn = math.sqrt(1.0 - dot * dot)
                su, cu = math.sin(u * th), math.cos(u * th)
                wa = cu - dot * su / sn
                wb = su / sn * sign
            out[so + i] = wa * x0 + wb * x1
            out[so + i + 1] = wa * y0 + wb * y1
            out[so + i + 2] = wa * z0 + wb * z1
            out[so + i + 3] = wa * w0 + wb * w1
        u2, u3 = u * u, u * u * u
        h00, h10 = 2 * u3 - 3 * u2 + 1, (u3 - 2 * u2 + u) * dt
        h01, h11 = -2 * u3 + 3 * u2, (u3 - u2) * dt
        for i in range(e3, e4, 9):  # CUBICSPLINE vec3: (in, value, out) per key; value slot out
            for d in range(3):
                out[so + i + 3 + d] = (h00 * values[b0 + i + 3 + d] + h10 * values[b0 + i + 6 + d]
                                       + h01 * values[b1 + i + 3 + d] + h11 * values[b1 + i + d])
        for i in range(e4, e5, 12):  # CUBICSPLINE rotation, normalised after
            n2 = 0.0
            for d in range(4):
                v = (h00 * values[b0 + i + 4 + d] + h10 * values[b0 + i + 8 + d]
                     + h01 * values[b1 + i + 4 + d] + h11 * values[b1 + i + d])
                out[so + i + 4 + d] = v
                n2 += v * v
            inv = 1.0 / math.sqrt(n2)
            for d in range(4):
                out[so + i + 4 + d] *= inv
        near = b0 if u <= 0.5 else b1
        for i in range(kinds[line, 5], kinds[line, 6]):  # NEAREST (--interp nearest)
            out[so + i] = values[near + i]
        _catmull_rom(values, kinds[line, 6], kinds[line, 7], kinds[line, 8], so, bm, b0, b1, bp, u, s0, s1, out)


@njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _catmull_rom(values, e6, e7, e8, so, bm, b0, b1, bp, u, s0, s1, out):
    """--interp cubic on keys without tangents: Hermite through the keys with finite-difference
    tangents (sampling._catmull_rom); rotations with the four keys in one hemisphere."""
    u2, u3 = u * u, u * u * u
    h00, h10, h01, h11 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2
    for i in range(e6, e7):
        a, b = values[b0 + i], values[b1 + i]
        out[so + i] = h00 * a + h10 * (b - values[bm + i]) * s0 + h01 * b + h11 * (values[bp + i] - a) * s1
    for i in range(e7, e8, 4):
        if u >= 1.0:
            for d in range(4):
                out[so + i + d] = values[b1 + i + d]
            continue
        dab = dam = dbp = 0.0
        for d in range(4):
            a = values[b0 + i + d]
            dab += values[b1 + i + d] * a
            dam += values[bm + i + d] * a
        sb = -1.0 if dab < 0.0 else 1.0
        for d in range(4):
            dbp += values[bp + i + d] * values[b1 + i + d] * sb
        sm = -1.0 if dam < 0.0 else 1.0
        sp = -1.0 if dbp < 0.0 else 1.0
        n2 = 0.0
        for d in range(4):
            a, b = values[b0 + i + d], values[b1 + i + d] * sb
            v = h00 * a + h10 * (b - values[bm + i + d] * sm) * s0 + h01 * b + h11 * (values[bp + i + d] * sp - a) * s1
            out[so + i + d] = v
            n2 += v * v
        inv = 1.0 / math.sqrt(n2)
        for d in range(4):
            out[so + i + d] *= inv


@njit(cache=True, fastmath=True, error_model="numpy")
def crowd_range(lo, hi, a_lstart, a_lend, a_lstep, a_times, a_bstride, a_lvoff, a_sbase, a_kinds, a_values, a_map,
                b_lstart, b_lend, b_lstep, b_times, b_bstride, b_lvoff, b_sbase, b_kinds, b_values, b_map,
                time_a, time_b, weight_b, shake, mod_level, mod_values, trans, rot, unit,
                rest, parents, needed, fixed_slot, fixed_matrix, joints, inverse_bind, affine,
                pa, pb, world, trig, out):
    """Instances lo..hi-1 into out, with one thread's scratch (pa, pb, world, trig)."""
    n_joint = parents.shape[0]
    # The sampled buffers end with the rest pose: unanimated channels map there, set once.
    tail_a, tail_b = pa.shape[0] - 10 * n_joint, pb.shape[0] - 10 * n_joint
    for j in range(n_joint):
        for c in range(10):
            pa[tail_a + 10 * j + c] = rest[j, c]
            pb[tail_b + 10 * j + c] = rest[j, c]
    for n in range(lo, hi):
        _sample(a_lstart, a_lend, a_lstep, a_times, a_bstride, a_lvoff, a_sbase, a_kinds, a_values, time_a[n], pa)
        _sample(b_lstart, b_lend, b_lstep, b_times, b_bstride, b_lvoff, b_sbase, b_kinds, b_values, time_b[n], pb)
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
            at, ar, as_ = a_map[j, 0], a_map[j, 1], a_map[j, 2]
            bt, br, bs = b_map[j, 0], b_map[j, 1], b_map[j, 2]
            dot = pa[ar] * pb[br] + pa[ar + 1] * pb[br + 1] + pa[ar + 2] * pb[br + 2] + pa[ar + 3] * pb[br + 3]
            sgn = -1.0 if dot < 0.0 else 1.0
            qx = wa * pa[ar] + wb * sgn * pb[br]
            qy = wa * pa[ar + 1] + wb * sgn * pb[br + 1]
            qz = wa * pa[ar + 2] + wb * sgn * pb[br + 2]
            qw = wa * pa[ar + 3] + wb * sgn * pb[br + 3]
            qn = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            if qn > 1e-12:
                inv = 1.0 / qn
                qx, qy, qz, qw = qx * inv, qy * inv, qz * inv, qw * inv
            else:
                qx, qy, qz, qw = 0.0, 0.0, 0.0, 1.0
            sx = wa * pa[as_] + wb * pb[bs]
            sy = wa * pa[as_ + 1] + wb * pb[bs + 1]
            sz = wa * pa[as_ + 2] + wb * pb[bs + 2]
            # local = T R S, kept in registers (scalars), not in a scratch matrix
            xx, yy, zz = qx * qx, qy * qy, qz * qz
            xy, xz, yz = qx * qy, qx * qz, qy * qz
            wx, wy, wz = qw * qx, qw * qy, qw * qz
            m00, m01, m02 = (1 - 2 * (yy + zz)) * sx, 2 * (xy - wz) * sy, 2 * (xz + wy) * sz
            m10, m11, m12 = 2 * (xy + wz) * sx, (1 - 2 * (xx + zz)) * sy, 2 * (yz - wx) * sz
            m20, m21, m22 = 2 * (xz - wy) * sx, 2 * (yz + wx) * sy, (1 - 2 * (xx + yy)) * sz
            m03 = wa * pa[at] + wb * pb[bt]
            m13 = wa * pa[at + 1] + wb * pb[bt + 1]
            m23 = wa * pa[at + 2] + wb * pb[bt + 2]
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


@njit(cache=True, error_model="numpy", parallel=True)
def crowd_parallel(chunks, a_lstart, a_lend, a_lstep, a_times, a_bstride, a_lvoff, a_sbase, a_kinds, a_values, a_map,
                   b_lstart, b_lend, b_lstep, b_times, b_bstride, b_lvoff, b_sbase, b_kinds, b_values, b_map,
                   time_a, time_b, weight_b, shake, mod_level, mod_values, trans, rot, unit,
                   rest, parents, needed, fixed_slot, fixed_matrix, joints, inverse_bind, affine,
                   pa, pb, world, trig, out):
    """The instances split into ``chunks`` contiguous ranges, run by the threads of numba's pool.

    Each range runs crowd_range with its own scratch row; an instance's arithmetic does not
    depend on which range it falls in, so the result is the same for any thread count.
    """
    n = time_a.shape[0]
    for c in prange(chunks):
        crowd_range(n * c // chunks, n * (c + 1) // chunks,
                    a_lstart, a_lend, a_lstep, a_times, a_bstride, a_lvoff, a_sbase, a_kinds, a_values, a_map,
                    b_lstart, b_lend, b_lstep, b_times, b_bstride, b_lvoff, b_sbase, b_kinds, b_values, b_map,
                    time_a, time_b, weight_b, shake, mod_level, mod_values, trans, rot, unit,
                    rest, parents, needed, fixed_slot, fixed_matrix, joints, inverse_bind, affine,
                    pa[c], pb[c], world[c], trig[c], out)


def _needed(parents: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """(J,) bool: the skin joints and their ancestors, all the palettes depend on."""
    need = np.zeros(len(parents), np.bool_)
    for j in joints:  # set-up time only
        while j >= 0 and not need[j]:
            need[j] = True
            j = parents[j]
    return need


def default_threads() -> int:
    """The cores this process may run on: numba reads the affinity mask, not the machine's count."""
    return max(1, numba.config.NUMBA_DEFAULT_NUM_THREADS)


def threading_layer() -> str:
    """The numba threading layer the parallel kernel runs on (omp, tbb or workqueue)."""
    return numba.threading_layer()


# Instances per range: ranges are handed to threads as each finishes one (dynamic scheduling),
# so a core taken by another process slows a frame by one range, not by half the crowd.
RANGE = 32
# Below this many joints per frame (about 0.5 ms on one core) waking the pool costs more than it
# saves: a worker thread that has gone to sleep can take a scheduler slice to come back.
MIN_PARALLEL_JOINTS = 6000


class CrowdKernel:
    """Holds the packed clips and per-thread scratch; called like CrowdPipeline.evaluate.

    ``threads`` instances ranges run in parallel on numba's thread pool (started once, at the
    first parallel call, then reused every frame); 1 runs the serial kernel with no pool at all.
    """

    def __init__(self, pipeline, packed_a, packed_b, threads: int | None = None):
        sk, skin = pipeline.skeleton, pipeline.skin
        self.p = pipeline
        self.threads = threads_in_range(threads)
        mod_values, mod_level = np.unique(pipeline.modifiers, return_inverse=True)
        fixed_slot = np.full(sk.joint_count, -1, np.int64)
        fixed_slot[sk.fixed_local_index.astype(np.int64)] = np.arange(len(sk.fixed_local_index))
        self.static = (mod_level.astype(np.int64), mod_values.astype(np.float64),
                       np.asarray(pipeline.trans, np.float64), np.asarray(pipeline.rot, np.float64), pipeline.unit,
                       np.concatenate([sk.rest_translation, sk.rest_rotation, sk.rest_scale], axis=1),
                       sk.parents.astype(np.int64), _needed(sk.parents, skin.joints),
                       fixed_slot, np.ascontiguousarray(sk.fixed_local_matrix, np.float64),
                       skin.joints.astype(np.int64), np.ascontiguousarray(skin.inverse_bind),
                       bool(np.all(skin.inverse_bind[:, 3] == [0.0, 0.0, 0.0, 1.0])))
        self.clips = tuple(x for c in (packed_a, packed_b) for x in (
            c.lstart, c.lend, c.lstep, c.times, c.bstride, c.lvoff, c.sbase, c.kinds, c.values, c.joint_map))
        self.sizes = (packed_a.sampled_size, packed_b.sampled_size, sk.joint_count, len(mod_values))
        self.scratch = self._scratch(1)

    def _scratch(self, ranges: int):
        """One scratch row per range, so ranges never share a buffer."""
        a, b, j, m = self.sizes
        return np.zeros((ranges, a)), np.zeros((ranges, b)), np.zeros((ranges, j, 4, 4)), np.zeros((ranges, m, 6))

    def __call__(self, time_a, time_b, weight_b, shake, out=None):
        n = len(time_a)
        if out is None:
            out = np.empty((n, len(self.p.skin.joints), 4, 4), np.float32)
        args = (*self.clips, np.asarray(time_a, np.float64), np.asarray(time_b, np.float64),
                np.asarray(weight_b, np.float64), np.asarray(shake, np.float64), *self.static)
        ranges = -(-n // RANGE)
        if self.threads == 1 or ranges == 1 or n * len(self.p.skin.joints) < MIN_PARALLEL_JOINTS:
            pa, pb, world, trig = self.scratch
            crowd_range(0, n, *args, pa[0], pb[0], world[0], trig[0], out)
            return out
        if len(self.scratch[0]) < ranges:
            self.scratch = self._scratch(ranges)
        numba.set_num_threads(self.threads)
        with numba.parallel_chunksize(1):
            crowd_parallel(ranges, *args, *self.scratch, out)
        return out


def threads_in_range(threads: int | None) -> int:
    """``threads`` checked against numba's pool size (NUMBA_NUM_THREADS); None: default_threads()."""
    limit = numba.config.NUMBA_NUM_THREADS
    if threads is None:
        return min(default_threads(), limit)
    if not 1 <= threads <= limit:
        raise ValueError(f"threads must be 1 to {limit} (NUMBA_NUM_THREADS), not {threads}")
    return int(threads)
