"""The crowd frame as one compiled numba kernel (cached on disk after the first run).

It does what CrowdPipeline.reference does, inside compiled code, for blocks of
W instances at a time, each mixing the pipeline's K clips at its own times and weights:

1. each instance samples its K clips into a row of its own (one key search per
   timeline, then each channel kind over a contiguous run of the key blocks:
   STEP, LINEAR translation / scale lerped and LINEAR rotations slerped side by
   side, CUBICSPLINE, and the --interp overrides);
2. per joint, the block's W lanes are gathered into one lane-major buffer, and
   everything after is a loop over the lanes that LLVM turns into SIMD code:
   the weighted mix in TRS (the rest pose filling what the weights leave, quaternions
   brought to the first clip's hemisphere), T @ R @ S, the shake offset
   T(trans f u) Rz Ry Rx, world = world[parent] @ local (skipping nodes no skin joint
   needs), and world @ inverse_bind;
3. the palettes are written out.

The lanes are float32 (W = 8: one AVX2 register, a half AVX-512 one, which is what LLVM uses
there by default, and two SSE2 ones); key times, key searches, interpolation factors and the
shake's angles are float64. The reference stays float64: the kernel agrees with it within
what float32 arithmetic through a joint chain allows (tests/anim/test_crowd.py).

Ranges are whole multiples of W, so an instance's lane (its index mod W) and
its block's width are the same on the serial and the parallel path: the result
does not depend on the thread count (a test).

What keeps the lane loops vectorised (ARCHITECTURE.md): a run-time trip count
(a literal 8 is unrolled into scalar code first), flat buffers indexed through
unsigned casts (a signed index carries numba's negative-index wrap-around, which
turns loads into gathers), no views, no reference counting (_nrt=False), and every
constant a float32 (a Python float or int beside a float32 makes the sum a float64).

Calls: every array the kernel reads is named once in an int64 table of addresses and
shapes (``CrowdKernel.table``), so a frame is one compiled call with five array arguments
(numba's dispatch costs about 0.1 us an argument); ``CrowdKernel.prepare`` keeps the
inputs and the output too, for a caller that fills them in place every frame (for one or two
characters its own table names them as well: one argument).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange, types
from numba.extending import intrinsic

W = 8  # instances per block: the lanes of every per-joint loop
F = np.float32  # the lanes' type
# columns of a clip's line table (one row per timeline) and of the joint table
LO, HI, STRIDE, VOFF, SBASE, KINDS = 0, 1, 2, 3, 4, 5  # KINDS..KINDS+8: the kind offsets
PARENT, NEEDED, FIXED, LEVEL = 0, 1, 2, 3
U = np.uint64  # index casts: an unsigned index has no negative wrap-around to hide the access pattern
FAST = dict(cache=True, fastmath=True, error_model="numpy", _nrt=False)
_0, _1, _2, _M1 = F(0.0), F(1.0), F(2.0), F(-1.0)


@intrinsic
def _pointer(_typingctx, address, dtype):
    """An int64 address as a typed pointer, for numba.carray."""
    sig = types.CPointer(dtype.dtype)(address, dtype)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(signature.return_type))

    return sig, codegen


@njit(inline="always", **FAST)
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
_U0, _U1, _U2, _U3, _U4, _U5, _U6 = (F(1.0 / (i * (2 * i + 1))) for i in range(1, 8))
_V0, _V1, _V2, _V3, _V4, _V5, _V6 = (F(i / (2 * i + 1)) for i in range(1, 8))
_U7, _V7 = F(_MU / (8 * 17)), F(_MU * 8 / 17)
_NEAR, _FAR = F(0.9995), F(0.7)


@njit(inline="always", **FAST)
def _eberly(u2, xm1):
    """sin(u th) / (u sin th) for u^2 = u2 and cos th - 1 = xm1, within 6e-8 for cos th >= 0.7
    (quaternions up to 46 degrees apart, rotations up to 91).

    Written out term by term: a loop over a tuple of coefficients keeps the caller from
    vectorising."""
    c = _1 + (_U7 * u2 - _V7) * xm1
    c = _1 + (_U6 * u2 - _V6) * xm1 * c
    c = _1 + (_U5 * u2 - _V5) * xm1 * c
    c = _1 + (_U4 * u2 - _V4) * xm1 * c
    c = _1 + (_U3 * u2 - _V3) * xm1 * c
    c = _1 + (_U2 * u2 - _V2) * xm1 * c
    c = _1 + (_U1 * u2 - _V1) * xm1 * c
    return _1 + (_U0 * u2 - _V0) * xm1 * c


@njit(inline="always", **FAST)
def _lerp(values, a0, a1, out, o, n, u):
    """out[o + i] = lerp of values[a0 + i] and values[a1 + i]: LINEAR translations and scales."""
    for i in range(n):
        v0 = values[U(a0 + i)]
        out[U(o + i)] = v0 + (values[U(a1 + i)] - v0) * u


@njit(**FAST)  # a function of its own, so LLVM vectorises its loop on its own terms
def _slerp(values, a0, a1, out, o, m, u):
    """Slerp m quaternions stored x[m] y[m] z[m] w[m] (from values[a0:] to values[a1:], into out[o:])
    on the shortest path, side by side (u a float32).

    Normalised lerp where |cos th| > 0.9995 (as quat.slerp), Eberly's polynomial otherwise.
    Returns how many pairs have |cos th| <= 0.7 (rotations over 91 degrees apart), where the
    polynomial is not accurate: _slerp_far redoes those.
    """
    d = _1 - u
    end = u >= _1
    far = 0
    for q in range(m):
        x0, y0, z0, w0 = values[U(a0 + q)], values[U(a0 + m + q)], values[U(a0 + 2 * m + q)], values[U(a0 + 3 * m + q)]
        x1, y1, z1, w1 = values[U(a1 + q)], values[U(a1 + m + q)], values[U(a1 + 2 * m + q)], values[U(a1 + 3 * m + q)]
        dot = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1
        sign = _M1 if dot < _0 else _1
        dot = abs(dot)
        far += 1 if dot <= _FAR else 0  # an integer count: a float min() would keep the loop scalar
        # every value computed, then chosen: a branch around the polynomial keeps the loop scalar
        ea, eb = d * _eberly(d * d, dot - _1), u * _eberly(u * u, dot - _1)
        near = dot > _NEAR
        wa = _0 if end else (d if near else ea)
        wb = (_1 if end else (u if near else eb)) * sign
        x, y, z, w = wa * x0 + wb * x1, wa * y0 + wb * y1, wa * z0 + wb * z1, wa * w0 + wb * w1
        inv_n = _1 / math.sqrt(x * x + y * y + z * z + w * w)
        inv = inv_n if near & (not end) else _1
        out[U(o + q)], out[U(o + m + q)] = x * inv, y * inv
        out[U(o + 2 * m + q)], out[U(o + 3 * m + q)] = z * inv, w * inv
    return far


@njit(**FAST)  # not inlined: it is rarely needed
def _slerp_far(values, a0, a1, out, o, m, u):
    """The pairs over 91 degrees apart, exactly (in float64): one acos and one sin / cos pair each."""
    if u >= 1.0:
        return
    f8 = np.float64
    for q in range(m):
        x0, y0, z0, w0 = f8(values[a0 + q]), f8(values[a0 + m + q]), f8(values[a0 + 2 * m + q]), \
            f8(values[a0 + 3 * m + q])
        x1, y1, z1, w1 = f8(values[a1 + q]), f8(values[a1 + m + q]), f8(values[a1 + 2 * m + q]), \
            f8(values[a1 + 3 * m + q])
        dot = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1
        sign = -1.0 if dot < 0.0 else 1.0
        dot = abs(dot)
        if dot > 0.7:
            continue
        # sin((1-u)th) = sin(th)cos(u th) - cos(th)sin(u th)
        th = math.acos(min(dot, 1.0))
        sn = math.sqrt(1.0 - dot * dot)
        su, cu = math.sin(u * th), math.cos(u * th)
        wa, wb = cu - dot * su / sn, su / sn * sign
        out[o + q], out[o + m + q] = wa * x0 + wb * x1, wa * y0 + wb * y1
        out[o + 2 * m + q], out[o + 3 * m + q] = wa * z0 + wb * z1, wa * w0 + wb * w1


@njit(inline="always", **FAST)
def _key(lo, hi, step, times, tc):
    """The key interval k of a timeline with at least two keys, for clamped time tc."""
    if step > 0.0:  # evenly keyed: a direct guess, then an exact fix-up
        k = lo + int((tc - times[lo]) / step)
        k = min(max(k, lo), hi - 2)
        while k < hi - 2 and times[k + 1] <= tc:
            k += 1
        while k > lo and times[k] > tc:
            k -= 1
        return k
    return _find(times, lo, hi, tc)


@njit(inline="always", **FAST)
def _sample(lines, l0, l1, lstep, times, values, t, out, ob):
    """Sample the channels of timelines l0..l1-1 (one clip) at time t into out[ob:] (its
    sampled-block layout).

    Per timeline: find the key interval once, then run each channel kind over its contiguous
    range of the key blocks (STEP copies, LINEAR lerps and slerps, CUB3 / CUBQ evaluate Hermite
    on (in, value, out) triples, NEAR / CR3 / CRQ for --interp). A single-key timeline reads
    key 0 twice with u = 0, which every kind turns into that key. The key search and u are
    float64; lerps and slerps run on float32 (the cubic kinds in float64, stored as float32).
    """
    for line in range(l0, l1):
        lo, hi, st, voff = lines[line, LO], lines[line, HI], lines[line, STRIDE], lines[line, VOFF]
        tc = min(max(t, times[lo]), times[hi - 1])
        s0 = s1 = 0.0  # Catmull-Rom tangent scales (0 for a single key)
        if hi - lo < 2:
            b0 = voff
            b1, u, dt = b0, 0.0, 0.0
            bm = bp = b0
        else:
            k = _key(lo, hi, lstep[line], times, tc)
            dt = times[k + 1] - times[k]
            u = (tc - times[k]) / dt if dt > 0 else 0.0
            u = min(max(u, 0.0), 1.0)
            b0 = voff + (k - lo) * st
            b1 = b0 + st
            if lines[line, KINDS + 8] > lines[line, KINDS + 6]:  # Catmull-Rom channels: the neighbour keys too
                km, kp = max(k - 1, lo), min(k + 2, hi - 1)
                bm, bp = voff + (km - lo) * st, voff + (kp - lo) * st
                span0, span1 = times[k + 1] - times[km], times[kp] - times[k]
                s0 = dt / span0 if span0 > 0 else 0.0
                s1 = dt / span1 if span1 > 0 else 0.0
            else:
                bm = bp = b0
        uf = F(u)
        so = ob + lines[line, SBASE]
        e0, e1, e2, e3 = lines[line, KINDS], lines[line, KINDS + 1], lines[line, KINDS + 2], lines[line, KINDS + 3]
        src = b0 if u < 1.0 else b1
        for i in range(e0, e1):  # STEP
            out[so + i] = values[src + i]
        _lerp(values, b0 + e1, b1 + e1, out, so + e1, e2 - e1, uf)
        m = (e3 - e2) // 4
        if m and _slerp(values, b0 + e2, b1 + e2, out, so + e2, m, uf):
            _slerp_far(values, b0 + e2, b1 + e2, out, so + e2, m, u)
        _cubicspline(values, e3, lines[line, KINDS + 4], lines[line, KINDS + 5], so, b0, b1, u, dt, out)
        near = b0 if u <= 0.5 else b1
        for i in range(lines[line, KINDS + 5], lines[line, KINDS + 6]):  # NEAREST (--interp nearest)
            out[so + i] = values[near + i]
        _catmull_rom(values, lines[line, KINDS + 6], lines[line, KINDS + 7], lines[line, KINDS + 8], so, bm, b0, b1, bp,
                     u, s0, s1, out)


@njit(inline="always", **FAST)
def _cubicspline(values, e3, e4, e5, so, b0, b1, u, dt, out):
    """CUBICSPLINE channels: Hermite on the file's (in, value, out) triples; rotations normalised."""
    u2, u3 = u * u, u * u * u
    h00, h10 = 2 * u3 - 3 * u2 + 1, (u3 - 2 * u2 + u) * dt
    h01, h11 = -2 * u3 + 3 * u2, (u3 - u2) * dt
    for i in range(e3, e4, 9):  # vec3: the value slot of the triple is written
        for d in range(3):
            out[so + i + 3 + d] = (h00 * values[b0 + i + 3 + d] + h10 * values[b0 + i + 6 + d]
                                   + h01 * values[b1 + i + 3 + d] + h11 * values[b1 + i + d])
    for i in range(e4, e5, 12):
        n2 = 0.0
        for d in range(4):
            v = (h00 * values[b0 + i + 4 + d] + h10 * values[b0 + i + 8 + d]
                 + h01 * values[b1 + i + 4 + d] + h11 * values[b1 + i + d])
            out[so + i + 4 + d] = v
            n2 += v * v
        inv = 1.0 / math.sqrt(n2)
        for d in range(4):
            out[so + i + 4 + d] *= inv


@njit(inline="always", **FAST)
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


# ---- the lane loops: flat float32 buffers of rows W lanes long, indexed through unsigned casts -----

@njit(inline="always", **FAST)
def _gather(rows, size, maps, k, j, pose, cnt):
    """pose rows 10k..10k+9: clip slot k's T xyz, R xyzw, S xyz of joint j for the block's cnt
    lanes (the others keep finite values of an earlier block, never written out)."""
    if cnt == W:
        for c in range(10):
            s = maps[k, j, c]
            for lane in range(W):  # a literal count: unrolled scalar moves, not (slow) gather instructions
                pose[U((10 * k + c) * W + lane)] = rows[U(lane * size + s)]
    else:
        for c in range(10):
            s = maps[k, j, c]
            for lane in range(cnt):
                pose[U((10 * k + c) * W + lane)] = rows[U(lane * size + s)]


@njit(inline="always", **FAST)
def _mix_first(pose, lanes, rest, j, nk, acc, nl):
    """acc (10 rows) = the rest pose times the lanes' rest weight plus slot 0 times its weight
    (lanes[0:W] slot 0's weights, lanes[nk W:(nk+1) W] the rest weights)."""
    r = rest[j]
    t0, t1, t2, rx, ry, rz, rw, s0, s1, s2 = r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9]
    for lane in range(nl):
        w, wr = lanes[U(lane)], lanes[U(nk * W + lane)]
        ax, ay, az, aw = pose[U(3 * W + lane)], pose[U(4 * W + lane)], pose[U(5 * W + lane)], pose[U(6 * W + lane)]
        ws = -wr if rx * ax + ry * ay + rz * az + rw * aw < _0 else wr  # the rest in slot 0's hemisphere
        acc[U(lane)] = wr * t0 + w * pose[U(lane)]
        acc[U(W + lane)] = wr * t1 + w * pose[U(W + lane)]
        acc[U(2 * W + lane)] = wr * t2 + w * pose[U(2 * W + lane)]
        acc[U(3 * W + lane)] = ws * rx + w * ax
        acc[U(4 * W + lane)] = ws * ry + w * ay
        acc[U(5 * W + lane)] = ws * rz + w * az
        acc[U(6 * W + lane)] = ws * rw + w * aw
        acc[U(7 * W + lane)] = wr * s0 + w * pose[U(7 * W + lane)]
        acc[U(8 * W + lane)] = wr * s1 + w * pose[U(8 * W + lane)]
        acc[U(9 * W + lane)] = wr * s2 + w * pose[U(9 * W + lane)]


@njit(inline="always", **FAST)
def _mix_next(pose, lanes, k, acc, nl):
    """acc += slot k times its weight (lanes[k W:(k+1) W]), its quaternion in slot 0's hemisphere."""
    b = 10 * k * W
    for lane in range(nl):
        w = lanes[U(k * W + lane)]
        bx, by, bz, bw = pose[U(b + 3 * W + lane)], pose[U(b + 4 * W + lane)], pose[U(b + 5 * W + lane)], \
            pose[U(b + 6 * W + lane)]
        dot = pose[U(3 * W + lane)] * bx + pose[U(4 * W + lane)] * by + pose[U(5 * W + lane)] * bz \
            + pose[U(6 * W + lane)] * bw
        ws = -w if dot < _0 else w
        acc[U(lane)] += w * pose[U(b + lane)]
        acc[U(W + lane)] += w * pose[U(b + W + lane)]
        acc[U(2 * W + lane)] += w * pose[U(b + 2 * W + lane)]
        acc[U(3 * W + lane)] += ws * bx
        acc[U(4 * W + lane)] += ws * by
        acc[U(5 * W + lane)] += ws * bz
        acc[U(6 * W + lane)] += ws * bw
        acc[U(7 * W + lane)] += w * pose[U(b + 7 * W + lane)]
        acc[U(8 * W + lane)] += w * pose[U(b + 8 * W + lane)]
        acc[U(9 * W + lane)] += w * pose[U(b + 9 * W + lane)]


_TINY = F(1e-24)


@njit(inline="always", **FAST)
def _local(acc, lanes, trig, g, fm, fs, tx, ty, tz, m, nk, nl):
    """m (12 rows): the mixed local matrix, T R S (acc's sums over the weights' total, the
    rotation normalised) or the fixed rest matrix, times the shake (1 / total at
    lanes[(nk+1) W:])."""
    fixed, f = fs >= 0, max(fs, 0)  # loaded before the loop: a conditional load keeps it scalar
    f00, f01, f02, f03 = fm[f, 0, 0], fm[f, 0, 1], fm[f, 0, 2], fm[f, 0, 3]
    f10, f11, f12, f13 = fm[f, 1, 0], fm[f, 1, 1], fm[f, 1, 2], fm[f, 1, 3]
    f20, f21, f22, f23 = fm[f, 2, 0], fm[f, 2, 1], fm[f, 2, 2], fm[f, 2, 3]
    for lane in range(nl):
        inv_w = lanes[U((nk + 1) * W + lane)]
        qx, qy, qz, qw = acc[U(3 * W + lane)], acc[U(4 * W + lane)], acc[U(5 * W + lane)], acc[U(6 * W + lane)]
        n2 = qx * qx + qy * qy + qz * qz + qw * qw
        # a zero sum (weights cancelling) is the identity; arithmetic, not a branch per lane
        ok = _1 if n2 > _TINY else _0
        inv = _1 / math.sqrt(max(n2, _TINY)) * ok
        qx, qy, qz, qw = qx * inv, qy * inv, qz * inv, qw * inv + (_1 - ok)
        sx, sy, sz = acc[U(7 * W + lane)] * inv_w, acc[U(8 * W + lane)] * inv_w, acc[U(9 * W + lane)] * inv_w
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        wx, wy, wz = qw * qx, qw * qy, qw * qz
        m00, m01, m02 = (_1 - _2 * (yy + zz)) * sx, _2 * (xy - wz) * sy, _2 * (xz + wy) * sz
        m10, m11, m12 = _2 * (xy + wz) * sx, (_1 - _2 * (xx + zz)) * sy, _2 * (yz - wx) * sz
        m20, m21, m22 = _2 * (xz - wy) * sx, _2 * (yz + wx) * sy, (_1 - _2 * (xx + yy)) * sz
        m03, m13, m23 = acc[U(lane)] * inv_w, acc[U(W + lane)] * inv_w, acc[U(2 * W + lane)] * inv_w
        if fixed:  # a rest matrix with shear, kept exact (the same choice for every lane)
            m00, m01, m02, m03, m10, m11, m12, m13 = f00, f01, f02, f03, f10, f11, f12, f13
            m20, m21, m22, m23 = f20, f21, f22, f23
        # the shake: local @ T(trans f u) @ Rz Ry Rx (f = 0 leaves local as it is)
        cx, snx = trig[U(g + lane)], trig[U(g + W + lane)]
        cy, sny = trig[U(g + 2 * W + lane)], trig[U(g + 3 * W + lane)]
        cz, snz, f = trig[U(g + 4 * W + lane)], trig[U(g + 5 * W + lane)], trig[U(g + 6 * W + lane)]
        o00, o01, o02 = cz * cy, cz * sny * snx - snz * cx, cz * sny * cx + snz * snx
        o10, o11, o12 = snz * cy, snz * sny * snx + cz * cx, snz * sny * cx - cz * snx
        o20, o21, o22 = -sny, cy * snx, cy * cx
        o03, o13, o23 = tx * f, ty * f, tz * f
        m[U(lane)] = m00 * o00 + m01 * o10 + m02 * o20
        m[U(W + lane)] = m00 * o01 + m01 * o11 + m02 * o21
        m[U(2 * W + lane)] = m00 * o02 + m01 * o12 + m02 * o22
        m[U(3 * W + lane)] = m00 * o03 + m01 * o13 + m02 * o23 + m03
        m[U(4 * W + lane)] = m10 * o00 + m11 * o10 + m12 * o20
        m[U(5 * W + lane)] = m10 * o01 + m11 * o11 + m12 * o21
        m[U(6 * W + lane)] = m10 * o02 + m11 * o12 + m12 * o22
        m[U(7 * W + lane)] = m10 * o03 + m11 * o13 + m12 * o23 + m13
        m[U(8 * W + lane)] = m20 * o00 + m21 * o10 + m22 * o20
        m[U(9 * W + lane)] = m20 * o01 + m21 * o11 + m22 * o21
        m[U(10 * W + lane)] = m20 * o02 + m21 * o12 + m22 * o22
        m[U(11 * W + lane)] = m20 * o03 + m21 * o13 + m22 * o23 + m23


@njit(inline="always", **FAST)
def _chain(world, p, j, m, nl):
    """world[j] = world[p] @ m, affine 3x4 per lane (12 rows of W for each joint): one loop with
    all twelve results, since a loop of eight lanes costs its set-up as much as its work."""
    pa, ja = p * 12 * W, j * 12 * W
    for lane in range(nl):
        m00, m01, m02, m03 = m[U(lane)], m[U(W + lane)], m[U(2 * W + lane)], m[U(3 * W + lane)]
        m10, m11, m12, m13 = m[U(4 * W + lane)], m[U(5 * W + lane)], m[U(6 * W + lane)], m[U(7 * W + lane)]
        m20, m21, m22, m23 = m[U(8 * W + lane)], m[U(9 * W + lane)], m[U(10 * W + lane)], m[U(11 * W + lane)]
        for r in range(3):  # a literal count: unrolled
            a = pa + 4 * r * W + lane
            w0, w1, w2, w3 = world[U(a)], world[U(a + W)], world[U(a + 2 * W)], world[U(a + 3 * W)]
            b = ja + 4 * r * W + lane
            world[U(b)] = w0 * m00 + w1 * m10 + w2 * m20
            world[U(b + W)] = w0 * m01 + w1 * m11 + w2 * m21
            world[U(b + 2 * W)] = w0 * m02 + w1 * m12 + w2 * m22
            world[U(b + 3 * W)] = w0 * m03 + w1 * m13 + w2 * m23 + w3


@njit(inline="always", **FAST)
def _palette(world, jj, ib, k, pal, nl):
    """pal[k] = world[jj] @ inverse_bind[k], the top three rows (12 rows of W), in one loop."""
    wj, pk = jj * 12 * W, k * 12 * W
    i00, i01, i02, i03 = ib[k, 0, 0], ib[k, 0, 1], ib[k, 0, 2], ib[k, 0, 3]
    i10, i11, i12, i13 = ib[k, 1, 0], ib[k, 1, 1], ib[k, 1, 2], ib[k, 1, 3]
    i20, i21, i22, i23 = ib[k, 2, 0], ib[k, 2, 1], ib[k, 2, 2], ib[k, 2, 3]
    i30, i31, i32, i33 = ib[k, 3, 0], ib[k, 3, 1], ib[k, 3, 2], ib[k, 3, 3]
    for lane in range(nl):
        for r in range(3):  # a literal count: unrolled
            a = wj + 4 * r * W + lane
            w0, w1, w2, w3 = world[U(a)], world[U(a + W)], world[U(a + 2 * W)], world[U(a + 3 * W)]
            e = pk + 4 * r * W + lane
            pal[U(e)] = w0 * i00 + w1 * i10 + w2 * i20 + w3 * i30
            pal[U(e + W)] = w0 * i01 + w1 * i11 + w2 * i21 + w3 * i31
            pal[U(e + 2 * W)] = w0 * i02 + w1 * i12 + w2 * i22 + w3 * i32
            pal[U(e + 3 * W)] = w0 * i03 + w1 * i13 + w2 * i23 + w3 * i33


# Cody-Waite pi/2 in three parts and Cephes' sinf / cosf minimax polynomials on [-pi/4, pi/4] (within
# an ulp or two of float32): numba calls libm's sincos one lane at a time, and the shake needs six
# per lane and level.
_P1, _P2, _P3 = F(1.5703125), F(4.837512969970703125e-4), F(7.54978995489188216e-8)
_S0, _S1, _S2 = F(-1.9515295891e-4), F(8.3321608736e-3), F(-1.6666654611e-1)
_C0, _C1, _C2 = F(2.443315711809948e-5), F(-1.388731625493765e-3), F(4.166664568298827e-2)
_2PI, _HALF, _QUARTER, _4 = F(2 / math.pi), F(0.5), F(0.25), F(4.0)
_Q1, _Q2 = F(1.0), F(2.0)
SINCOS_LIMIT = 8192.0  # radians: past this the three-part float32 reduction loses bits, and libm is used


@njit(inline="always", cache=True, error_model="numpy", _nrt=False)
def _sincos(x):
    """(cos x, sin x) of a float32 |x| < SINCOS_LIMIT, branch-free, so a loop of them vectorises."""
    k = math.floor(x * _2PI + _HALF)
    r = ((x - k * _P1) - k * _P2) - k * _P3  # no reassociation allowed here (see _trig's flags)
    z = r * r
    sn = r + r * z * ((_S0 * z + _S1) * z + _S2)
    cs = _1 - _HALF * z + z * z * ((_C0 * z + _C1) * z + _C2)
    q = k - _4 * math.floor(k * _QUARTER)  # the quadrant, 0 to 3
    c = cs if q == _0 else (-sn if q == _Q1 else (-cs if q == _Q2 else sn))
    s_ = sn if q == _0 else (cs if q == _Q1 else (-sn if q == _Q2 else -cs))
    return c, s_


# fast math without reassociation, which would fold the Cody-Waite reduction back into one step
@njit(cache=True, error_model="numpy", _nrt=False, fastmath={"nnan", "ninf", "nsz", "arcp", "contract"})
def _trig(sh, mod_values, axes, trig, nl):
    """Per modifier level and lane: cos / sin of the three shake angles and the factor f, in
    float32 (the lanes' shake factors are sh[0:W])."""
    r0, r1, r2 = F(axes[3]), F(axes[4]), F(axes[5])
    for lv in range(mod_values.shape[0]):
        g, mv = lv * 7 * W, F(mod_values[lv])
        for lane in range(nl):
            f = sh[U(lane)] * mv
            c0, s0 = _sincos(r0 * f)
            c1, s1 = _sincos(r1 * f)
            c2, s2 = _sincos(r2 * f)
            trig[U(g + lane)], trig[U(g + W + lane)] = c0, s0
            trig[U(g + 2 * W + lane)], trig[U(g + 3 * W + lane)] = c1, s1
            trig[U(g + 4 * W + lane)], trig[U(g + 5 * W + lane)] = c2, s2
            trig[U(g + 6 * W + lane)] = f
        for lane in range(nl):  # the rare huge angle, with libm
            f = np.float64(sh[lane] * mv)
            for axis in range(3):
                a = np.float64(F(axes[3 + axis])) * f
                if abs(a) >= SINCOS_LIMIT:
                    trig[g + 2 * axis * W + lane] = math.cos(a)
                    trig[g + (2 * axis + 1) * W + lane] = math.sin(a)


@njit(**FAST)
def crowd_range(lo, hi, st, sc, times_in, weights, shake, out):
    """Instances lo..hi-1 (lo a multiple of W) into out (N * S * 16 float32, flat), with one
    thread's scratch ``sc``; ``st`` the kernel's static arrays (CrowdKernel.table).

    The sampled rows end with the rest pose, and world's last joint slot holds the identity
    (every root's parent): CrowdKernel sets both once, when it makes the scratch.
    """
    lines, slots, lstep, times, values, maps, joint_table, axes, mod_values, fixed, joints, ib, rest = st
    rows, world, trig, pal, lanes, sh, pose, acc, m = sc
    n_joint, n_skin, nk = joint_table.shape[0], joints.shape[0], slots.shape[0]
    size = rows.shape[0] // W
    tx, ty, tz = F(axes[0]), F(axes[1]), F(axes[2])
    full = sh.shape[0]  # W, as a run-time value
    for n0 in range(lo, hi, W):
        cnt = min(W, hi - n0)  # lanes past the end compute on stale finite data, never written out
        nl = full  # every lane even for one character: a shorter run leaves the vector loop for a scalar one
        for lane in range(cnt):
            i = n0 + lane
            total = 0.0
            for k in range(nk):
                _sample(lines, slots[k, 0], slots[k, 1], lstep, times, values, times_in[i, k], rows, lane * size)
                total += weights[i, k]
                lanes[k * W + lane] = weights[i, k]
            rest_w = max(0.0, 1.0 - total)  # as blending.mix: the rest pose fills what the weights leave
            lanes[nk * W + lane] = rest_w
            lanes[(nk + 1) * W + lane] = 1.0 / (total + rest_w)
            sh[lane] = shake[i]  # float32 from here: the shake's angles are small
        _trig(sh, mod_values, axes, trig, nl)
        for j in range(n_joint):
            if not joint_table[j, NEEDED]:  # no skin joint below: nothing depends on it
                continue
            for k in range(nk):
                _gather(rows, size, maps, k, j, pose, cnt)
            _mix_first(pose, lanes, rest, j, nk, acc, nl)
            for k in range(1, nk):
                _mix_next(pose, lanes, k, acc, nl)
            _local(acc, lanes, trig, joint_table[j, LEVEL] * 7 * W, fixed, joint_table[j, FIXED], tx, ty, tz,
                   m, nk, nl)
            p = joint_table[j, PARENT]
            _chain(world, p if p >= 0 else n_joint, j, m, nl)
        for k in range(n_skin):
            _palette(world, joints[k], ib, k, pal, nl)
        for lane in range(cnt):
            o = (n0 + lane) * n_skin * 16
            for k in range(n_skin):
                for e in range(12):
                    out[U(o + k * 16 + e)] = pal[U((k * 12 + e) * W + lane)]
                for c in range(4):
                    out[U(o + k * 16 + 12 + c)] = ib[k, 3, c]


# ---- a few characters: one at a time, the per-joint steps vectorised over the joints ----------------

@njit(**FAST)
def crowd_one(i, st, sc, times_in, weights, shake, out):
    """Instance i alone, in the thread's scratch (world holds, joint-major, its world matrices
    (12 per joint), then the local matrices and the mix's sums as rows of J): what a block of W
    costs in set-up per joint, one character does not pay. The same arithmetic as crowd_range per
    value, in another order: it agrees with the reference within the same float32 bound, but is
    not bit-identical with the block path."""
    lines, slots, lstep, times, values, maps, joint_table, axes, mod_values, fixed, joints, ib, rest = st
    rows, world, trig, pal, lanes, sh, pose, acc, m = sc
    nj, n_skin, nk = joint_table.shape[0], joints.shape[0], slots.shape[0]
    total = 0.0
    for k in range(nk):
        _sample(lines, slots[k, 0], slots[k, 1], lstep, times, values, times_in[i, k], rows, 0)
        total += weights[i, k]
        lanes[k] = weights[i, k]
    rest_w = max(0.0, 1.0 - total)
    wr, inv_w = F(rest_w), F(1.0 / (total + rest_w))
    sh[0] = shake[i]
    _trig_one(sh, mod_values, axes, trig)
    loc, sums = 12 * (nj + 1), 24 * (nj + 1)  # where the local matrices and the sums start in world
    for j in range(nj):  # rest and slot 0
        w0 = lanes[0]
        ax, ay = rows[U(maps[0, j, 3])], rows[U(maps[0, j, 4])]
        az, aw = rows[U(maps[0, j, 5])], rows[U(maps[0, j, 6])]
        rx, ry, rz, rw = rest[j, 3], rest[j, 4], rest[j, 5], rest[j, 6]
        ws = -wr if rx * ax + ry * ay + rz * az + rw * aw < _0 else wr
        for c in range(10):
            r = ws if 3 <= c < 7 else wr
            world[U(sums + c * nj + j)] = r * rest[j, c] + w0 * rows[U(maps[0, j, c])]
    for k in range(1, nk):
        w = lanes[k]
        for j in range(nj):
            dot = rows[U(maps[0, j, 3])] * rows[U(maps[k, j, 3])] + rows[U(maps[0, j, 4])] * rows[U(maps[k, j, 4])] \
                + rows[U(maps[0, j, 5])] * rows[U(maps[k, j, 5])] + rows[U(maps[0, j, 6])] * rows[U(maps[k, j, 6])]
            ws = -w if dot < _0 else w
            for c in range(10):
                world[U(sums + c * nj + j)] += (ws if 3 <= c < 7 else w) * rows[U(maps[k, j, c])]
    tx, ty, tz = F(axes[0]), F(axes[1]), F(axes[2])
    fixed_flat = fixed.reshape(fixed.size)
    for j in range(nj):
        _local_one(world, sums, loc, nj, j, inv_w, trig, joint_table[j, LEVEL] * 7, fixed_flat, joint_table[j, FIXED],
                   tx, ty, tz)
    for j in range(nj):  # world = world[parent] @ local, skipping what no skin joint needs
        if not joint_table[j, NEEDED]:
            continue
        p = joint_table[j, PARENT]
        a, b = j * 12, loc + j * 12
        for r in range(3):
            if p >= 0:
                w0, w1, w2, w3 = world[U(p * 12 + 4 * r)], world[U(p * 12 + 4 * r + 1)], \
                    world[U(p * 12 + 4 * r + 2)], world[U(p * 12 + 4 * r + 3)]
            else:
                w0, w1, w2, w3 = F(r == 0), F(r == 1), F(r == 2), _0
            for c in range(4):
                world[U(a + 4 * r + c)] = w0 * world[U(b + c)] + w1 * world[U(b + 4 + c)] \
                    + w2 * world[U(b + 8 + c)] + (w3 if c == 3 else _0)
    o = i * n_skin * 16
    for k in range(n_skin):  # the palettes: world @ inverse_bind, straight into out
        jj = joints[k] * 12
        for r in range(3):
            w0, w1, w2, w3 = world[U(jj + 4 * r)], world[U(jj + 4 * r + 1)], world[U(jj + 4 * r + 2)], \
                world[U(jj + 4 * r + 3)]
            for c in range(4):
                out[U(o + k * 16 + 4 * r + c)] = w0 * ib[k, 0, c] + w1 * ib[k, 1, c] + w2 * ib[k, 2, c] \
                    + w3 * ib[k, 3, c]
        for c in range(4):
            out[U(o + k * 16 + 12 + c)] = ib[k, 3, c]


@njit(cache=True, error_model="numpy", _nrt=False, fastmath={"nnan", "ninf", "nsz", "arcp", "contract"})
def _trig_one(sh, mod_values, axes, trig):
    """_trig for one character: per level l, trig[7 l:7 l + 7] = cos / sin of the three angles, f
    (the loop over the levels is the vector one)."""
    r0, r1, r2, f = F(axes[3]), F(axes[4]), F(axes[5]), sh[0]
    for lv in range(mod_values.shape[0]):
        fl = f * F(mod_values[lv])
        c0, s0 = _sincos(r0 * fl)
        c1, s1 = _sincos(r1 * fl)
        c2, s2 = _sincos(r2 * fl)
        trig[U(lv * 7)], trig[U(lv * 7 + 1)], trig[U(lv * 7 + 2)], trig[U(lv * 7 + 3)] = c0, s0, c1, s1
        trig[U(lv * 7 + 4)], trig[U(lv * 7 + 5)], trig[U(lv * 7 + 6)] = c2, s2, fl
    for lv in range(mod_values.shape[0]):  # the rare huge angle, with libm
        fl = np.float64(f * F(mod_values[lv]))
        for axis in range(3):
            a = np.float64(F(axes[3 + axis])) * fl
            if abs(a) >= SINCOS_LIMIT:
                trig[lv * 7 + 2 * axis], trig[lv * 7 + 2 * axis + 1] = math.cos(a), math.sin(a)


@njit(inline="always", **FAST)
def _local_one(world, sums, loc, nj, j, inv_w, trig, g, fm, fs, tx, ty, tz):
    """Joint j's local matrix (T R S of the mix's sums, or the fixed rest matrix) times the shake,
    into world[loc + 12 j:]: _local for one character."""
    qx, qy = world[U(sums + 3 * nj + j)], world[U(sums + 4 * nj + j)]
    qz, qw = world[U(sums + 5 * nj + j)], world[U(sums + 6 * nj + j)]
    n2 = qx * qx + qy * qy + qz * qz + qw * qw
    ok = _1 if n2 > _TINY else _0
    inv = _1 / math.sqrt(max(n2, _TINY)) * ok
    qx, qy, qz, qw = qx * inv, qy * inv, qz * inv, qw * inv + (_1 - ok)
    sx, sy = world[U(sums + 7 * nj + j)] * inv_w, world[U(sums + 8 * nj + j)] * inv_w
    sz = world[U(sums + 9 * nj + j)] * inv_w
    xx, yy, zz = qx * qx, qy * qy, qz * qz
    xy, xz, yz = qx * qy, qx * qz, qy * qz
    wx, wy, wz = qw * qx, qw * qy, qw * qz
    m00, m01, m02 = (_1 - _2 * (yy + zz)) * sx, _2 * (xy - wz) * sy, _2 * (xz + wy) * sz
    m10, m11, m12 = _2 * (xy + wz) * sx, (_1 - _2 * (xx + zz)) * sy, _2 * (yz - wx) * sz
    m20, m21, m22 = _2 * (xz - wy) * sx, _2 * (yz + wx) * sy, (_1 - _2 * (xx + yy)) * sz
    m03, m13 = world[U(sums + j)] * inv_w, world[U(sums + nj + j)] * inv_w
    m23 = world[U(sums + 2 * nj + j)] * inv_w
    # the sheared rest matrix: loaded for every joint and chosen (a load under a branch keeps the loop scalar)
    fixed, f = fs >= 0, U(max(fs, 0) * 16)
    m00 = fm[f] if fixed else m00
    m01 = fm[f + U(1)] if fixed else m01
    m02 = fm[f + U(2)] if fixed else m02
    m03 = fm[f + U(3)] if fixed else m03
    m10 = fm[f + U(4)] if fixed else m10
    m11 = fm[f + U(5)] if fixed else m11
    m12 = fm[f + U(6)] if fixed else m12
    m13 = fm[f + U(7)] if fixed else m13
    m20 = fm[f + U(8)] if fixed else m20
    m21 = fm[f + U(9)] if fixed else m21
    m22 = fm[f + U(10)] if fixed else m22
    m23 = fm[f + U(11)] if fixed else m23
    cx, snx, cy, sny = trig[g], trig[g + 1], trig[g + 2], trig[g + 3]
    cz, snz, f = trig[g + 4], trig[g + 5], trig[g + 6]
    o00, o01, o02 = cz * cy, cz * sny * snx - snz * cx, cz * sny * cx + snz * snx
    o10, o11, o12 = snz * cy, snz * sny * snx + cz * cx, snz * sny * cx - cz * snx
    o20, o21, o22 = -sny, cy * snx, cy * cx
    o03, o13, o23 = tx * f, ty * f, tz * f
    b = loc + 12 * j
    world[U(b)] = m00 * o00 + m01 * o10 + m02 * o20
    world[U(b + 1)] = m00 * o01 + m01 * o11 + m02 * o21
    world[U(b + 2)] = m00 * o02 + m01 * o12 + m02 * o22
    world[U(b + 3)] = m00 * o03 + m01 * o13 + m02 * o23 + m03
    world[U(b + 4)] = m10 * o00 + m11 * o10 + m12 * o20
    world[U(b + 5)] = m10 * o01 + m11 * o11 + m12 * o21
    world[U(b + 6)] = m10 * o02 + m11 * o12 + m12 * o22
    world[U(b + 7)] = m10 * o03 + m11 * o13 + m12 * o23 + m13
    world[U(b + 8)] = m20 * o00 + m21 * o10 + m22 * o20
    world[U(b + 9)] = m20 * o01 + m21 * o11 + m22 * o21
    world[U(b + 10)] = m20 * o02 + m21 * o12 + m22 * o22
    world[U(b + 11)] = m20 * o03 + m21 * o13 + m22 * o23 + m23


# ---- the table: every array the kernel reads as (address, shape) in one int64 array ---------------

STATIC = ("lines", "slots", "lstep", "times", "values", "maps", "joint_table", "axes", "mod_values", "fixed",
          "joints", "inverse_bind", "rest")
SCRATCH = ("rows", "world", "trig", "pal", "lanes", "sh", "pose", "acc", "m")  # (threads, size) each


@njit(inline="always")
def _a1(t, s, dtype):
    return numba.carray(_pointer(t[4 * s], dtype), t[4 * s + 1])


@njit(inline="always")
def _a2(t, s, dtype):
    return numba.carray(_pointer(t[4 * s], dtype), (t[4 * s + 1], t[4 * s + 2]))


@njit(inline="always")
def _a3(t, s, dtype):
    return numba.carray(_pointer(t[4 * s], dtype), (t[4 * s + 1], t[4 * s + 2], t[4 * s + 3]))


@njit(inline="always")
def _static(t):
    """The arrays of STATIC, in that order, from the table."""
    i8, f8 = np.int64, np.float64
    return (_a2(t, 0, i8), _a2(t, 1, i8), _a1(t, 2, f8), _a1(t, 3, f8), _a1(t, 4, F), _a3(t, 5, i8),
            _a2(t, 6, i8), _a1(t, 7, f8), _a1(t, 8, f8), _a3(t, 9, F), _a1(t, 10, i8), _a3(t, 11, F),
            _a2(t, 12, F))


@njit(inline="always")
def _scratch(t):
    """The arrays of SCRATCH, each (threads, size), in that order."""
    return (_a2(t, 13, F), _a2(t, 14, F), _a2(t, 15, F), _a2(t, 16, F), _a2(t, 17, F), _a2(t, 18, F),
            _a2(t, 19, F), _a2(t, 20, F), _a2(t, 21, F))


@njit(inline="always")
def _thread(sc, t):
    rows, world, trig, pal, lanes, sh, pose, acc, m = sc
    return rows[t], world[t], trig[t], pal[t], lanes[t], sh[t], pose[t], acc[t], m[t]


@njit(cache=True, error_model="numpy")
def crowd_serial(table, times, weights, shake, out):
    """Every instance on the calling thread (the first scratch set)."""
    crowd_range(0, times.shape[0], _static(table), _thread(_scratch(table), 0), times, weights, shake, out)


@njit(cache=True, error_model="numpy")
def crowd_few(table, times, weights, shake, out):
    """Up to FEW instances, one at a time (crowd_one), on the calling thread."""
    st, sc = _static(table), _thread(_scratch(table), 0)
    for i in range(times.shape[0]):
        crowd_one(i, st, sc, times, weights, shake, out)


IO = ("times", "weights", "shake", "out")  # a prepared frame's own arrays, after SCRATCH in its table


@njit(cache=True, error_model="numpy")
def crowd_few_prepared(table):
    """crowd_few over a prepared frame's table, which names its inputs and output too: one
    argument to dispatch."""
    io = len(STATIC) + len(SCRATCH)
    crowd_few(table, _a2(table, io, np.float64), _a2(table, io + 1, np.float64), _a1(table, io + 2, np.float64),
              _a1(table, io + 3, F))


@njit(cache=True, error_model="numpy", parallel=True)
def crowd_parallel(table, times, weights, shake, out, ranges):
    """The instances in ``ranges`` ranges of RANGE, run by the threads of numba's pool.

    Each thread works in its own scratch (by thread id); an instance's arithmetic does not
    depend on which range or thread it falls in.
    """
    st, sc = _static(table), _scratch(table)
    n = times.shape[0]
    for c in prange(ranges):
        crowd_range(c * RANGE, min(n, (c + 1) * RANGE), st, _thread(sc, numba.get_thread_id()), times, weights,
                    shake, out)


def _needed(parents: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """(J,) bool: the skin joints and their ancestors, all the palettes depend on."""
    need = np.zeros(len(parents), np.bool_)
    for j in joints:  # set-up time only
        while j >= 0 and not need[j]:
            need[j] = True
            j = parents[j]
    return need


def _line_table(c) -> np.ndarray:
    """(L, 14) int64: a timeline's first and end key, block stride, key-block and sampled offsets,
    then its nine kind offsets (PackedClip's arrays side by side)."""
    return np.ascontiguousarray(np.column_stack([c.lstart, c.lend, c.bstride, c.lvoff, c.sbase,
                                                 c.kinds.reshape(-1, 9)]).astype(np.int64).reshape(-1, 14))


def _slot_tables(packed: list, joint_count: int) -> dict:
    """The K packed clips as one set of kernel arrays: the line tables one after another (slot k's
    timelines at slots[k, 0]:slots[k, 1]), key times and values once per distinct clip, each slot's
    sampled block at its own offset of one row that ends with the rest pose (10 per joint), and
    maps[k, j, c]: where slot k reads joint j's component c."""
    times, values, first = [], [], {}  # id(packed) -> (time offset, value offset)
    lines, slots, maps, s_off = [], [], [], 0
    rest_len = 10 * joint_count
    for p in packed:
        if id(p) not in first:
            first[id(p)] = (sum(len(t) for t in times), sum(len(v) for v in values))
            times.append(p.times)
            values.append(p.values)
        t_off, v_off = first[id(p)]
        table = _line_table(p)
        table[:, [LO, HI]] += t_off
        table[:, VOFF] += v_off
        table[:, SBASE] += s_off
        slots.append((sum(len(x) for x in lines), sum(len(x) for x in lines) + len(table)))
        lines.append(table)
        sampled = p.sampled_size - rest_len  # the clip's own slots; the rest pose after them
        maps.append(np.where(p.joint_map < sampled, p.joint_map + s_off, p.joint_map - sampled))
        s_off += sampled
    maps = np.stack(maps)
    rest_at = np.stack([p.joint_map >= p.sampled_size - rest_len for p in packed])
    maps[rest_at] += s_off
    return {"lines": np.concatenate(lines), "slots": np.asarray(slots, np.int64).reshape(-1, 2),
            "lstep": np.concatenate([p.lstep for p in packed]), "times": np.concatenate(times),
            "values": np.concatenate(values).astype(F), "maps": np.ascontiguousarray(maps, np.int64),
            "size": s_off + rest_len}


def _addresses(arrays: list) -> np.ndarray:
    """The table of ``arrays``: per array its address and up to three dimensions (4 int64)."""
    table = np.zeros(4 * len(arrays), np.int64)
    for s, a in enumerate(arrays):
        assert a.flags.c_contiguous and a.ndim <= 3
        table[4 * s] = a.ctypes.data
        table[4 * s + 1:4 * s + 1 + a.ndim] = a.shape
    return table


def default_threads() -> int:
    """The cores this process may run on: numba reads the affinity mask, not the machine's count."""
    return max(1, numba.config.NUMBA_DEFAULT_NUM_THREADS)


def threading_layer() -> str:
    """The numba threading layer the parallel kernel runs on (omp, tbb or workqueue)."""
    return numba.threading_layer()


# Instances per range (a multiple of W): ranges are handed to threads as each finishes one
# (dynamic scheduling), so a core taken by another process slows a frame by one range, not by
# half the crowd.
RANGE = 4 * W
# Below this many joints per frame (about 0.5 ms on one core) waking the pool costs more than it
# saves: a worker thread that has gone to sleep can take a scheduler slice to come back.
MIN_PARALLEL_JOINTS = 6000
# Up to this many instances go one at a time (crowd_one): a block's lane loops cost the same for
# one lane as for W, so a single character paid for eight.
FEW = 2


class CrowdKernel:
    """Holds the packed clips, per-thread scratch and the table of both; called like
    CrowdPipeline.mix.

    ``threads`` ranges of instances run in parallel on numba's thread pool (started once, at the
    first parallel call, then reused every frame); 1 runs the serial kernel with no pool at all.
    """

    def __init__(self, pipeline, packed: list, threads: int | None = None):
        sk, skin = pipeline.skeleton, pipeline.skin
        self.p = pipeline
        self.threads = threads_in_range(threads)
        self.slot_count = len(packed)
        mod_values, mod_level = np.unique(pipeline.modifiers, return_inverse=True)
        fixed_slot = np.full(sk.joint_count, -1, np.int64)
        fixed_slot[sk.fixed_local_index.astype(np.int64)] = np.arange(len(sk.fixed_local_index))
        fixed = np.ascontiguousarray(sk.fixed_local_matrix, F).reshape(-1, 4, 4)
        joint_table = np.stack([sk.parents, _needed(sk.parents, skin.joints), fixed_slot, mod_level], axis=1)
        axes = np.concatenate([np.asarray(pipeline.trans, np.float64) * pipeline.unit,
                               np.asarray(pipeline.rot, np.float64)])
        slots = _slot_tables(packed, sk.joint_count)
        self.rest = np.concatenate([sk.rest_translation, sk.rest_rotation, sk.rest_scale], axis=1).astype(F)
        self.static = {**{k: slots[k] for k in ("lines", "slots", "lstep", "times", "values", "maps")},
                       "joint_table": joint_table.astype(np.int64), "axes": axes,
                       "mod_values": mod_values.astype(np.float64),
                       "fixed": fixed if len(fixed) else np.eye(4, dtype=F)[None],  # never empty: slot 0 is read
                       "joints": skin.joints.astype(np.int64),
                       "inverse_bind": np.ascontiguousarray(skin.inverse_bind, F), "rest": self.rest}
        self.sizes = (slots["size"], sk.joint_count, len(mod_values), len(skin.joints))
        self._use_scratch(1)

    def _scratch(self, threads: int) -> dict:
        """One scratch set per thread (the leading axis): sampled rows ending with the rest pose,
        world matrices with the identity after the last joint, and the lane buffers."""
        size, j, levels, k = self.sizes
        rows = np.zeros((threads, W, size), F)
        rows[:, :, size - self.rest.size:] = self.rest.reshape(-1)
        world = np.zeros((threads, j + 1, 12, W), F)
        world[:, j, [0, 5, 10]] = 1.0
        z = lambda n, dtype=F: np.zeros((threads, n), dtype)  # noqa: E731
        return {"rows": rows.reshape(threads, -1), "world": world.reshape(threads, -1), "trig": z(levels * 7 * W),
                "pal": z(k * 12 * W), "lanes": z((self.slot_count + 2) * W), "sh": z(W),
                "pose": z(self.slot_count * 10 * W), "acc": z(10 * W), "m": z(12 * W)}

    def _use_scratch(self, threads: int):
        """Scratch for ``threads`` threads and the table of every array (kept alive here)."""
        self.scratch = self._scratch(threads)
        self.table = _addresses([self.static[k] for k in STATIC] + [self.scratch[k] for k in SCRATCH])

    def _runner(self, n: int):
        """The call for n instances: serial, or on the pool (whose scratch is made here, once)."""
        ranges = -(-n // RANGE)
        if n <= FEW:
            return crowd_few
        if self.threads == 1 or ranges == 1 or n * len(self.p.skin.joints) < MIN_PARALLEL_JOINTS:
            return crowd_serial
        if len(self.scratch["rows"]) < numba.config.NUMBA_NUM_THREADS:  # thread ids run up to the pool's size
            self._use_scratch(numba.config.NUMBA_NUM_THREADS)
        threads = self.threads

        def parallel(table, times, weights, shake, out):
            numba.set_num_threads(threads)
            with numba.parallel_chunksize(1):
                crowd_parallel(table, times, weights, shake, out, ranges)

        return parallel

    def mix(self, times, weights, shake, out=None):
        """Palettes (N, S, 4, 4) float32 of N instances mixing the K slots: times and weights
        (N, K), shake (N,); every shape checked, since the kernel writes without bounds checks."""
        f64 = np.float64
        times, weights = np.ascontiguousarray(times, f64), np.ascontiguousarray(weights, f64)
        shake = np.ascontiguousarray(shake, f64)
        n, k = len(shake), self.slot_count
        if times.shape != (n, k) or weights.shape != (n, k):
            raise ValueError(f"times and weights must be ({n}, {k}): one value per instance and clip, "
                             f"not {times.shape} and {weights.shape}")
        shape = (n, len(self.p.skin.joints), 4, 4)
        if out is None:
            out = np.empty(shape, F)
        elif out.shape != shape or out.dtype != F or not out.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous float32 array of shape {shape}")
        self._runner(n)(self.table, times, weights, shake, out.reshape(-1))
        return out

    def prepare(self, n: int) -> CrowdFrame:
        return CrowdFrame(self, n)


class CrowdFrame:
    """One kernel call for n instances, prepared once: write ``times`` / ``weights`` (n, K) and
    ``shake`` (n,) in place, call it, read ``out`` (n, S, 4, 4) float32. Nothing is checked or
    converted per call (the arrays are the kernel's own), so a frame of one character costs the
    kernel's work and one dispatch of five arrays."""

    def __init__(self, kernel: CrowdKernel, n: int):
        k = kernel.slot_count
        self.times, self.weights, self.shake = np.zeros((n, k)), np.zeros((n, k)), np.zeros(n)
        self.out = np.zeros((n, len(kernel.p.skin.joints), 4, 4), F)
        run = kernel._runner(n)  # first: it may make the pool's scratch and a new table
        self._arrays = (kernel.static, kernel.scratch)  # what the table points at, kept alive
        flat = self.out.reshape(-1)
        if n <= FEW:  # the inputs and output in the table as well: one argument to dispatch
            table = np.concatenate([kernel.table, _addresses([self.times, self.weights, self.shake, flat])])
            self._call = lambda: crowd_few_prepared(table)
        else:
            args = (kernel.table, self.times, self.weights, self.shake, flat)
            self._call = lambda: run(*args)

    def __call__(self) -> np.ndarray:
        self._call()
        return self.out

    def world(self) -> np.ndarray:
        """(J, 4, 4) float64: the world matrices of the last instance of a frame of up to FEW (the
        last block's first instance of a larger one) after a call, read from the serial scratch;
        NaN for nodes no skin joint needs (the kernel skips them)."""
        kernel = self._arrays
        j = kernel[0]["joint_table"].shape[0]
        if len(self.shake) <= FEW:  # crowd_one's layout: 12 per joint
            rows = kernel[1]["world"][0][:12 * j].reshape(j, 12).astype(np.float64)
        else:
            rows = kernel[1]["world"][0].reshape(j + 1, 12, W)[:j, :, 0].astype(np.float64)
        out = np.empty((j, 4, 4))
        out[:, :3] = rows.reshape(j, 3, 4)
        out[:, 3] = (0.0, 0.0, 0.0, 1.0)
        out[kernel[0]["joint_table"][:, NEEDED] == 0] = np.nan
        return out


def threads_in_range(threads: int | None) -> int:
    """``threads`` checked against numba's pool size (NUMBA_NUM_THREADS); None: default_threads()."""
    limit = numba.config.NUMBA_NUM_THREADS
    if threads is None:
        return min(default_threads(), limit)
    if not 1 <= threads <= limit:
        raise ValueError(f"threads must be 1 to {limit} (NUMBA_NUM_THREADS), not {threads}")
    return int(threads)
