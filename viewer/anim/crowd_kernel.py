"""The crowd frame as one compiled numba kernel (cached on disk after the first run).

It does what CrowdPipeline.reference does, inside compiled code, for blocks of
W instances at a time:

1. each instance samples both clips into a row of its own (one key search per
   timeline, then each channel kind over a contiguous run of the key blocks:
   STEP, LINEAR translation / scale lerped and LINEAR rotations slerped side by
   side, CUBICSPLINE, and the --interp overrides);
2. per joint, the block's W lanes are gathered into one lane-major buffer, and
   everything after is a loop over the lanes that LLVM turns into SIMD code:
   the blend in TRS with quaternion signs aligned to the first clip, T @ R @ S,
   the shake offset T(trans f u) Rz Ry Rx, world = world[parent] @ local
   (skipping nodes no skin joint needs), and world @ inverse_bind;
3. the palettes are written out as float32.

Ranges are whole multiples of W, so an instance's lane (its index mod W) and
its block's width are the same on the serial and the parallel path: the result
does not depend on the thread count (a test). numpy stays the reference; this
must agree with it (tests/anim/test_crowd.py).

What keeps the lane loops vectorised (ARCHITECTURE.md): a run-time trip count
(a literal 8 is unrolled into scalar code first), flat buffers indexed through
unsigned casts (a signed index carries numba's negative-index wrap-around, which
turns loads into gathers), no views, and no reference counting (_nrt=False).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

W = 8  # instances per block: the lanes of every per-joint loop
# columns of a clip's line table (one row per timeline) and of the joint table: few arguments,
# because numba's dispatch costs about 0.1 us for each
LO, HI, STRIDE, VOFF, SBASE, KINDS = 0, 1, 2, 3, 4, 5  # KINDS..KINDS+8: the kind offsets
PARENT, NEEDED, FIXED, LEVEL = 0, 1, 2, 3
U = np.uint64  # index casts: an unsigned index has no negative wrap-around to hide the access pattern
FAST = dict(cache=True, fastmath=True, error_model="numpy", _nrt=False)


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
_U0, _U1, _U2, _U3, _U4, _U5, _U6 = (1.0 / (i * (2 * i + 1)) for i in range(1, 8))
_V0, _V1, _V2, _V3, _V4, _V5, _V6 = (i / (2 * i + 1) for i in range(1, 8))
_U7, _V7 = _MU / (8 * 17), _MU * 8 / 17


@njit(inline="always", **FAST)
def _eberly(u2, xm1):
    """sin(u th) / (u sin th) for u^2 = u2 and cos th - 1 = xm1, within 6e-8 for cos th >= 0.7
    (quaternions up to 46 degrees apart, rotations up to 91).

    Written out term by term: a loop over a tuple of coefficients keeps the caller from
    vectorising."""
    c = 1.0 + (_U7 * u2 - _V7) * xm1
    c = 1.0 + (_U6 * u2 - _V6) * xm1 * c
    c = 1.0 + (_U5 * u2 - _V5) * xm1 * c
    c = 1.0 + (_U4 * u2 - _V4) * xm1 * c
    c = 1.0 + (_U3 * u2 - _V3) * xm1 * c
    c = 1.0 + (_U2 * u2 - _V2) * xm1 * c
    c = 1.0 + (_U1 * u2 - _V1) * xm1 * c
    return 1.0 + (_U0 * u2 - _V0) * xm1 * c


@njit(inline="always", **FAST)
def _lerp(values, a0, a1, out, o, n, u):
    """out[o + i] = lerp of values[a0 + i] and values[a1 + i]: LINEAR translations and scales."""
    for i in range(n):
        v0 = values[U(a0 + i)]
        out[U(o + i)] = v0 + (values[U(a1 + i)] - v0) * u


@njit(**FAST)  # a function of its own, so LLVM vectorises its loop on its own terms
def _slerp(values, a0, a1, out, o, m, u):
    """Slerp m quaternions stored x[m] y[m] z[m] w[m] (from values[a0:] to values[a1:], into out[o:])
    on the shortest path, side by side.

    Normalised lerp where |cos th| > 0.9995 (as quat.slerp), Eberly's polynomial otherwise.
    Returns how many pairs have |cos th| <= 0.7 (rotations over 91 degrees apart), where the
    polynomial is not accurate: _slerp_far redoes those.
    """
    d = 1.0 - u
    end = u >= 1.0
    far = 0
    for q in range(m):
        x0, y0, z0, w0 = values[U(a0 + q)], values[U(a0 + m + q)], values[U(a0 + 2 * m + q)], values[U(a0 + 3 * m + q)]
        x1, y1, z1, w1 = values[U(a1 + q)], values[U(a1 + m + q)], values[U(a1 + 2 * m + q)], values[U(a1 + 3 * m + q)]
        dot = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1
        sign = -1.0 if dot < 0.0 else 1.0
        dot = abs(dot)
        far += 1 if dot <= 0.7 else 0  # an integer count: a float min() would keep the loop scalar
        # every value computed, then chosen: a branch around the polynomial keeps the loop scalar
        ea, eb = d * _eberly(d * d, dot - 1.0), u * _eberly(u * u, dot - 1.0)
        near = dot > 0.9995
        wa = 0.0 if end else (d if near else ea)
        wb = (1.0 if end else (u if near else eb)) * sign
        x, y, z, w = wa * x0 + wb * x1, wa * y0 + wb * y1, wa * z0 + wb * z1, wa * w0 + wb * w1
        inv_n = 1.0 / math.sqrt(x * x + y * y + z * z + w * w)
        inv = inv_n if near & (not end) else 1.0
        out[U(o + q)], out[U(o + m + q)] = x * inv, y * inv
        out[U(o + 2 * m + q)], out[U(o + 3 * m + q)] = z * inv, w * inv
    return far


@njit(**FAST)  # not inlined: it is rarely needed
def _slerp_far(values, a0, a1, out, o, m, u):
    """The pairs over 91 degrees apart, exactly: one acos and one sin / cos pair each."""
    if u >= 1.0:
        return
    for q in range(m):
        x0, y0, z0, w0 = values[a0 + q], values[a0 + m + q], values[a0 + 2 * m + q], values[a0 + 3 * m + q]
        x1, y1, z1, w1 = values[a1 + q], values[a1 + m + q], values[a1 + 2 * m + q], values[a1 + 3 * m + q]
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
def _sample(lines, lstep, times, values, t, out, ob):
    """Sample every channel of a clip at time t into out[ob:] (its sampled-block layout).

    Per timeline: find the key interval once, then run each channel kind over its contiguous
    range of the key blocks (STEP copies, LINEAR lerps and slerps, CUB3 / CUBQ evaluate Hermite
    on (in, value, out) triples, NEAR / CR3 / CRQ for --interp). A single-key timeline reads
    key 0 twice with u = 0, which every kind turns into that key.
    """
    for line in range(lines.shape[0]):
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
        so = ob + lines[line, SBASE]
        e0, e1, e2, e3 = lines[line, KINDS], lines[line, KINDS + 1], lines[line, KINDS + 2], lines[line, KINDS + 3]
        src = b0 if u < 1.0 else b1
        for i in range(e0, e1):  # STEP
            out[so + i] = values[src + i]
        _lerp(values, b0 + e1, b1 + e1, out, so + e1, e2 - e1, u)
        m = (e3 - e2) // 4
        if m and _slerp(values, b0 + e2, b1 + e2, out, so + e2, m, u):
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


# ---- the lane loops: flat buffers of rows W lanes long, indexed through unsigned casts ------------

@njit(inline="always", **FAST)
def _gather(rows_a, rows_b, map_a, map_b, j, pose):
    """pose rows 0-9: clip A's T xyz, R xyzw, S xyz of joint j for every lane; 10-19: clip B's."""
    size_a, size_b = rows_a.shape[0] // W, rows_b.shape[0] // W
    for c in range(10):
        sa, sb = map_a[j, c], map_b[j, c]
        for lane in range(W):  # a literal count: unrolled scalar moves, not (slow) gather instructions
            pose[U(c * W + lane)] = rows_a[U(lane * size_a + sa)]
            pose[U((10 + c) * W + lane)] = rows_b[U(lane * size_b + sb)]


@njit(inline="always", **FAST)
def _local(pose, lanes, trig, g, fm, fs, tx, ty, tz, m, nl):
    """m (12 rows): the blended local matrix, T R S or the fixed rest matrix, times the shake
    (the lanes' weights of clip B are lanes[0:W])."""
    for lane in range(nl):
        wb = lanes[U(lane)]
        wa = 1.0 - wb
        ax, ay, az, aw = pose[U(3 * W + lane)], pose[U(4 * W + lane)], pose[U(5 * W + lane)], pose[U(6 * W + lane)]
        bx, by, bz, bw = pose[U(13 * W + lane)], pose[U(14 * W + lane)], pose[U(15 * W + lane)], pose[U(16 * W + lane)]
        dot = ax * bx + ay * by + az * bz + aw * bw
        ws = -wb if dot < 0.0 else wb  # B brought to A's hemisphere, then normalised
        qx, qy, qz, qw = wa * ax + ws * bx, wa * ay + ws * by, wa * az + ws * bz, wa * aw + ws * bw
        n2 = qx * qx + qy * qy + qz * qz + qw * qw
        ok = n2 > 1e-24
        inv = 1.0 / math.sqrt(n2 if ok else 1.0)
        qx, qy, qz = (qx * inv, qy * inv, qz * inv) if ok else (0.0, 0.0, 0.0)
        qw = qw * inv if ok else 1.0
        sx = wa * pose[U(7 * W + lane)] + wb * pose[U(17 * W + lane)]
        sy = wa * pose[U(8 * W + lane)] + wb * pose[U(18 * W + lane)]
        sz = wa * pose[U(9 * W + lane)] + wb * pose[U(19 * W + lane)]
        xx, yy, zz = qx * qx, qy * qy, qz * qz
        xy, xz, yz = qx * qy, qx * qz, qy * qz
        wx, wy, wz = qw * qx, qw * qy, qw * qz
        m00, m01, m02 = (1 - 2 * (yy + zz)) * sx, 2 * (xy - wz) * sy, 2 * (xz + wy) * sz
        m10, m11, m12 = 2 * (xy + wz) * sx, (1 - 2 * (xx + zz)) * sy, 2 * (yz - wx) * sz
        m20, m21, m22 = 2 * (xz - wy) * sx, 2 * (yz + wx) * sy, (1 - 2 * (xx + yy)) * sz
        m03 = wa * pose[U(lane)] + wb * pose[U(10 * W + lane)]
        m13 = wa * pose[U(W + lane)] + wb * pose[U(11 * W + lane)]
        m23 = wa * pose[U(2 * W + lane)] + wb * pose[U(12 * W + lane)]
        if fs >= 0:  # a rest matrix with shear, kept exact (the same branch for every lane)
            m00, m01, m02, m03 = fm[fs, 0, 0], fm[fs, 0, 1], fm[fs, 0, 2], fm[fs, 0, 3]
            m10, m11, m12, m13 = fm[fs, 1, 0], fm[fs, 1, 1], fm[fs, 1, 2], fm[fs, 1, 3]
            m20, m21, m22, m23 = fm[fs, 2, 0], fm[fs, 2, 1], fm[fs, 2, 2], fm[fs, 2, 3]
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
    """world[j] = world[p] @ m, affine 3x4 per lane (12 rows of W for each joint)."""
    for r in range(3):
        a, b, c, d = 4 * r * W, (4 * r + 1) * W, (4 * r + 2) * W, (4 * r + 3) * W
        pa, ja = p * 12 * W, j * 12 * W
        for lane in range(nl):
            w0, w1, w2, w3 = world[U(pa + a + lane)], world[U(pa + b + lane)], world[U(pa + c + lane)], \
                world[U(pa + d + lane)]
            world[U(ja + a + lane)] = w0 * m[U(lane)] + w1 * m[U(4 * W + lane)] + w2 * m[U(8 * W + lane)]
            world[U(ja + b + lane)] = w0 * m[U(W + lane)] + w1 * m[U(5 * W + lane)] + w2 * m[U(9 * W + lane)]
            world[U(ja + c + lane)] = w0 * m[U(2 * W + lane)] + w1 * m[U(6 * W + lane)] + w2 * m[U(10 * W + lane)]
            world[U(ja + d + lane)] = w0 * m[U(3 * W + lane)] + w1 * m[U(7 * W + lane)] + w2 * m[U(11 * W + lane)] + w3


@njit(inline="always", **FAST)
def _palette(world, jj, ib, k, pal, nl):
    """pal[k] = world[jj] @ inverse_bind[k], the top three rows (12 rows of W)."""
    wj, pk = jj * 12 * W, k * 12 * W
    for r in range(3):
        for c in range(4):
            i0, i1, i2, i3 = ib[k, 0, c], ib[k, 1, c], ib[k, 2, c], ib[k, 3, c]
            e = pk + (4 * r + c) * W
            w = wj + 4 * r * W
            for lane in range(nl):
                pal[U(e + lane)] = (world[U(w + lane)] * i0 + world[U(w + W + lane)] * i1
                                    + world[U(w + 2 * W + lane)] * i2 + world[U(w + 3 * W + lane)] * i3)


# Cody-Waite pi/2 in three parts and Cephes' minimax polynomials on [-pi/4, pi/4] (within an ulp
# or two): numba calls libm's sincos one lane at a time, and the shake needs six per lane and level.
_P1, _P2, _P3 = 2 * 7.85398125648498535156e-1, 2 * 3.77489470793079817668e-8, 2 * 2.69515142907905952645e-15
_S0, _S1, _S2 = 1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6
_S3, _S4, _S5 = -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1
_C0, _C1, _C2 = -1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7
_C3, _C4, _C5 = 2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2
SINCOS_LIMIT = 1e6  # radians: past this the three-part reduction loses bits, and libm is used


@njit(inline="always", cache=True, error_model="numpy", _nrt=False)
def _sincos(x):
    """(cos x, sin x) for |x| < SINCOS_LIMIT, branch-free, so a loop of them vectorises."""
    k = math.floor(x * (2 / math.pi) + 0.5)
    r = ((x - k * _P1) - k * _P2) - k * _P3  # no reassociation allowed here (see _trig's flags)
    z = r * r
    sn = r + r * z * (((((_S0 * z + _S1) * z + _S2) * z + _S3) * z + _S4) * z + _S5)
    cs = 1.0 - 0.5 * z + z * z * (((((_C0 * z + _C1) * z + _C2) * z + _C3) * z + _C4) * z + _C5)
    q = k - 4.0 * math.floor(k * 0.25)  # the quadrant, 0 to 3
    c = cs if q == 0.0 else (-sn if q == 1.0 else (-cs if q == 2.0 else sn))
    s_ = sn if q == 0.0 else (cs if q == 1.0 else (-sn if q == 2.0 else -cs))
    return c, s_


# fast math without reassociation, which would fold the Cody-Waite reduction back into one step
@njit(cache=True, error_model="numpy", _nrt=False, fastmath={"nnan", "ninf", "nsz", "arcp", "contract"})
def _trig(lanes, mod_values, axes, trig, nl):
    """Per modifier level and lane: cos / sin of the three shake angles and the factor f
    (the lanes' shake factors are lanes[W:2W])."""
    r0, r1, r2 = axes[3], axes[4], axes[5]
    for lv in range(mod_values.shape[0]):
        g, mv = lv * 7 * W, mod_values[lv]
        for lane in range(nl):
            f = lanes[U(W + lane)] * mv
            c0, s0 = _sincos(r0 * f)
            c1, s1 = _sincos(r1 * f)
            c2, s2 = _sincos(r2 * f)
            trig[U(g + lane)], trig[U(g + W + lane)] = c0, s0
            trig[U(g + 2 * W + lane)], trig[U(g + 3 * W + lane)] = c1, s1
            trig[U(g + 4 * W + lane)], trig[U(g + 5 * W + lane)] = c2, s2
            trig[U(g + 6 * W + lane)] = f
        for lane in range(nl):  # the rare huge angle, exactly
            f = trig[g + 6 * W + lane]
            for axis in range(3):
                a = axes[3 + axis] * f
                if abs(a) >= SINCOS_LIMIT:
                    trig[g + 2 * axis * W + lane] = math.cos(a)
                    trig[g + (2 * axis + 1) * W + lane] = math.sin(a)


@njit(**FAST)
def crowd_range(lo, hi, a_lines, a_lstep, a_times, a_values, a_map, b_lines, b_lstep, b_times, b_values, b_map,
                time_a, time_b, weight_b, shake, joint_table, axes, mod_values, fixed_matrix, joints, inverse_bind,
                rows_a, rows_b, world, trig, pal, lanes, pose, m, out):
    """Instances lo..hi-1 (lo a multiple of W) into out (N * K * 16, flat), with one thread's scratch.

    rows_a / rows_b (W rows of the sampled size, flat) end with the rest pose, and world's last
    joint slot holds the identity (every root's parent): CrowdKernel sets both once, when it
    makes the scratch.
    """
    n_joint, n_skin = joint_table.shape[0], joints.shape[0]
    size_a, size_b = rows_a.shape[0] // W, rows_b.shape[0] // W
    tx, ty, tz = axes[0], axes[1], axes[2]
    full = lanes.shape[0] // 2  # W, as a run-time value
    for n0 in range(lo, hi, W):
        cnt = min(W, hi - n0)  # lanes past the end compute on stale finite data, never written out
        nl = full if cnt > W // 2 else W // 2  # a short block (one character) does half the lanes
        for lane in range(cnt):
            _sample(a_lines, a_lstep, a_times, a_values, time_a[n0 + lane], rows_a, lane * size_a)
            _sample(b_lines, b_lstep, b_times, b_values, time_b[n0 + lane], rows_b, lane * size_b)
            lanes[lane], lanes[W + lane] = weight_b[n0 + lane], shake[n0 + lane]
        _trig(lanes, mod_values, axes, trig, nl)
        for j in range(n_joint):
            if not joint_table[j, NEEDED]:  # no skin joint below: nothing depends on it
                continue
            _gather(rows_a, rows_b, a_map, b_map, j, pose)
            _local(pose, lanes, trig, joint_table[j, LEVEL] * 7 * W, fixed_matrix, joint_table[j, FIXED], tx, ty, tz,
                   m, nl)
            p = joint_table[j, PARENT]
            _chain(world, p if p >= 0 else n_joint, j, m, nl)
        for k in range(n_skin):
            _palette(world, joints[k], inverse_bind, k, pal, nl)
        for lane in range(cnt):
            o = (n0 + lane) * n_skin * 16
            for k in range(n_skin):
                for e in range(12):
                    out[U(o + k * 16 + e)] = pal[U((k * 12 + e) * W + lane)]
                for c in range(4):
                    out[U(o + k * 16 + 12 + c)] = inverse_bind[k, 3, c]


@njit(cache=True, error_model="numpy", parallel=True)
def crowd_parallel(ranges, a_lines, a_lstep, a_times, a_values, a_map, b_lines, b_lstep, b_times, b_values, b_map,
                   time_a, time_b, weight_b, shake, joint_table, axes, mod_values, fixed_matrix, joints, inverse_bind,
                   rows_a, rows_b, world, trig, pal, lanes, pose, m, out):
    """The instances in ``ranges`` ranges of RANGE, run by the threads of numba's pool.

    Each thread works in its own scratch (the leading axis, by thread id); an instance's
    arithmetic does not depend on which range or thread it falls in.
    """
    n = time_a.shape[0]
    for c in prange(ranges):
        t = numba.get_thread_id()
        crowd_range(c * RANGE, min(n, (c + 1) * RANGE),
                    a_lines, a_lstep, a_times, a_values, a_map, b_lines, b_lstep, b_times, b_values, b_map,
                    time_a, time_b, weight_b, shake, joint_table, axes, mod_values, fixed_matrix, joints, inverse_bind,
                    rows_a[t], rows_b[t], world[t], trig[t], pal[t], lanes[t], pose[t], m[t], out)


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


class CrowdKernel:
    """Holds the packed clips and per-thread scratch; called like CrowdPipeline.evaluate.

    ``threads`` ranges of instances run in parallel on numba's thread pool (started once, at the
    first parallel call, then reused every frame); 1 runs the serial kernel with no pool at all.
    """

    def __init__(self, pipeline, packed_a, packed_b, threads: int | None = None):
        sk, skin = pipeline.skeleton, pipeline.skin
        self.p = pipeline
        self.threads = threads_in_range(threads)
        mod_values, mod_level = np.unique(pipeline.modifiers, return_inverse=True)
        fixed_slot = np.full(sk.joint_count, -1, np.int64)
        fixed_slot[sk.fixed_local_index.astype(np.int64)] = np.arange(len(sk.fixed_local_index))
        fixed = np.ascontiguousarray(sk.fixed_local_matrix, np.float64).reshape(-1, 4, 4)
        joint_table = np.stack([sk.parents, _needed(sk.parents, skin.joints), fixed_slot, mod_level], axis=1)
        axes = np.concatenate([np.asarray(pipeline.trans, np.float64) * pipeline.unit,
                               np.asarray(pipeline.rot, np.float64)])
        self.static = (joint_table.astype(np.int64), axes, mod_values.astype(np.float64),
                       fixed if len(fixed) else np.eye(4)[None],  # never empty: the kernel indexes slot 0
                       skin.joints.astype(np.int64), np.ascontiguousarray(skin.inverse_bind, np.float64))
        self.clips = tuple(x for c in (packed_a, packed_b) for x in (
            _line_table(c), c.lstep, c.times, c.values, c.joint_map))
        self.rest = np.concatenate([sk.rest_translation, sk.rest_rotation, sk.rest_scale], axis=1).reshape(-1)
        self.sizes = (packed_a.sampled_size, packed_b.sampled_size, sk.joint_count, len(mod_values), len(skin.joints))
        self._use_scratch(1)

    def _scratch(self, threads: int):
        """One scratch set per thread (the leading axis): sampled rows ending with the rest pose,
        world matrices with the identity after the last joint, and the lane buffers."""
        a, b, j, m, k = self.sizes
        rows_a, rows_b = np.zeros((threads, W, a)), np.zeros((threads, W, b))
        rows_a[:, :, a - len(self.rest):] = self.rest
        rows_b[:, :, b - len(self.rest):] = self.rest
        rows_a, rows_b = rows_a.reshape(threads, -1), rows_b.reshape(threads, -1)
        world = np.zeros((threads, j + 1, 12, W))
        world[:, j, [0, 5, 10]] = 1.0
        return (rows_a, rows_b, world.reshape(threads, -1), np.zeros((threads, m * 7 * W)),
                np.zeros((threads, k * 12 * W)), np.zeros((threads, 2 * W)), np.zeros((threads, 20 * W)),
                np.zeros((threads, 12 * W)))

    def __call__(self, time_a, time_b, weight_b, shake, out=None):
        n = len(time_a)
        shape = (n, len(self.p.skin.joints), 4, 4)
        if not len(time_b) == len(weight_b) == len(shake) == n:
            raise ValueError("time_a, time_b, weight_b and shake must have one value per instance")
        if out is None:
            out = np.empty(shape, np.float32)
        elif out.shape != shape or out.dtype != np.float32 or not out.flags.c_contiguous:
            # the kernel writes through a flat view, with no bounds checks
            raise ValueError(f"out must be a C-contiguous float32 array of shape {shape}")
        f64 = np.float64
        args = (*self.clips, np.asarray(time_a, f64), np.asarray(time_b, f64), np.asarray(weight_b, f64),
                np.asarray(shake, f64), *self.static)
        ranges = -(-n // RANGE)
        if self.threads == 1 or ranges == 1 or n * len(self.p.skin.joints) < MIN_PARALLEL_JOINTS:
            crowd_range(0, n, *args, *self.serial_scratch, out.reshape(-1))
            return out
        pool = numba.config.NUMBA_NUM_THREADS  # thread ids run up to the pool's size
        if len(self.scratch[0]) < pool:
            self._use_scratch(pool)
        numba.set_num_threads(self.threads)
        with numba.parallel_chunksize(1):
            crowd_parallel(ranges, *args, *self.scratch, out.reshape(-1))
        return out

    def _use_scratch(self, threads: int):
        """Scratch for ``threads`` threads, and the first thread's (the serial kernel's) as views."""
        self.scratch = self._scratch(threads)
        self.serial_scratch = tuple(s[0] for s in self.scratch)


def threads_in_range(threads: int | None) -> int:
    """``threads`` checked against numba's pool size (NUMBA_NUM_THREADS); None: default_threads()."""
    limit = numba.config.NUMBA_NUM_THREADS
    if threads is None:
        return min(default_threads(), limit)
    if not 1 <= threads <= limit:
        raise ValueError(f"threads must be 1 to {limit} (NUMBA_NUM_THREADS), not {threads}")
    return int(threads)
