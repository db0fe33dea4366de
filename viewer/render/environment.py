"""The image-based lighting the PBR look uses: a procedural neutral studio, computed once and cached.

The studio is a function of direction (a grey gradient room with a key, a fill, a rim and a top
softbox), so every level is computed from the function itself, never from a resampled image:

- ``levels``: the GGX-prefiltered specular chain (Karis' split sum, n = v = r), an equirectangular
  image per roughness 0, 1/(L-1), ..., 1, each half the size of the previous;
- ``sh``: the diffuse irradiance as 9 spherical-harmonic coefficients, already convolved with
  the cosine lobe (Ramamoorthi & Hanrahan), so the shader evaluates E(n) / pi directly;
- ``lut``: the split sum's BRDF scale and bias (A, B) over (n.v, roughness).

Computing it takes about a second of numpy; it is saved to ``$VIEWER_CACHE_DIR`` (default
``$XDG_CACHE_HOME/viewer`` or ``~/.cache/viewer``) and later starts only read that file.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

VERSION = 3  # bump when the studio or the filtering changes: old caches are then ignored
BASE_WIDTH = 256  # level 0 is BASE_WIDTH x BASE_WIDTH / 2
LEVELS = 6
LUT_SIZE = 32
SAMPLES = 512

# (direction towards the box, half-width, half-height, radiance): boxes are planar rectangles
# seen through a gnomonic projection, with a feathered edge.
SOFTBOXES = (
    ((-0.55, 0.65, 0.55), 0.45, 0.30, 5.0),   # key: upper front-left
    ((0.85, 0.25, 0.45), 0.35, 0.50, 0.8),    # fill: right, low
    ((0.25, 0.45, -0.85), 0.12, 0.60, 4.0),   # rim: a tall strip behind
    ((0.0, 1.0, 0.0), 0.55, 0.55, 0.7),       # top
)
# Where the ground shadow falls from: between the key and the top box, so it pools under the feet.
KEY_DIRECTION = np.array([-0.3, 1.0, 0.3]) / np.linalg.norm([-0.3, 1.0, 0.3])


@dataclass(frozen=True)
class Environment:
    levels: list[np.ndarray]  # (H, W, 3) float16 each, level k for roughness k / (LEVELS - 1)
    sh: np.ndarray            # (9, 3) float32: irradiance / pi in the SH basis
    lut: np.ndarray           # (LUT_SIZE, LUT_SIZE, 2) float16: rows roughness, columns n.v
    key_direction: np.ndarray  # (3,) towards the key softbox: where the ground shadow falls from


def studio_radiance(d: np.ndarray) -> np.ndarray:
    """Linear radiance (N, 3) of the studio towards unit directions ``d`` (N, 3)."""
    y = d[:, 1]
    wall = 0.08 + 0.05 * np.sqrt(np.clip(y, 0, 1))
    floor = np.clip(-y * 6.0, 0.0, 1.0)  # a soft horizon into the darker floor
    grey = wall * (1 - floor) + 0.05 * floor
    out = np.repeat(grey[:, None], 3, axis=1) * np.array([1.0, 1.0, 1.02])
    for direction, half_w, half_h, radiance in SOFTBOXES:
        out += radiance * _softbox(d, np.asarray(direction, float), half_w, half_h)[:, None]
    return out


def _softbox(d, direction, half_w, half_h):
    c = direction / np.linalg.norm(direction)
    up = np.array([0.0, 0.0, 1.0]) if abs(c[1]) > 0.9 else np.array([0.0, 1.0, 0.0])
    t = np.cross(up, c)
    t /= np.linalg.norm(t)
    b = np.cross(c, t)
    facing = d @ c
    inv = np.where(facing > 1e-3, 1.0 / np.maximum(facing, 1e-3), 0.0)
    u = np.abs(d @ t) * inv / half_w
    v = np.abs(d @ b) * inv / half_h
    edge = np.maximum(u, v)
    return np.where(facing > 1e-3, np.clip((1.0 - edge) / 0.12, 0.0, 1.0) ** 2, 0.0)


def equirect_directions(width: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions (H, W, 3) of an equirectangular image's texel centres and their sin(theta).

    Column u = atan2(x, -z) / 2pi + 1/2, row v = acos(y) / pi (row 0 at the top: +y), as in pbr.frag.
    """
    height = width // 2
    phi = ((np.arange(width) + 0.5) / width - 0.5) * 2 * np.pi
    theta = (np.arange(height) + 0.5) / height * np.pi
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    dirs = np.stack([st * np.sin(phi), np.broadcast_to(ct, (height, width)), -st * np.cos(phi)], axis=-1)
    return dirs, np.broadcast_to(st, (height, width))


def _hammersley(n: int) -> np.ndarray:
    i = np.arange(n, dtype=np.uint32)
    bits = i.copy()
    bits = ((bits << 16) | (bits >> 16)) & 0xFFFFFFFF
    bits = ((bits & 0x55555555) << 1) | ((bits & 0xAAAAAAAA) >> 1)
    bits = ((bits & 0x33333333) << 2) | ((bits & 0xCCCCCCCC) >> 2)
    bits = ((bits & 0x0F0F0F0F) << 4) | ((bits & 0xF0F0F0F0) >> 4)
    bits = ((bits & 0x00FF00FF) << 8) | ((bits & 0xFF00FF00) >> 8)
    return np.stack([(i + 0.5) / n, bits.astype(np.float64) / 2.0**32], axis=1)


def _ggx_half_vectors(roughness: float, n: int) -> np.ndarray:
    """GGX-distributed half vectors (n, 3) around +z (importance sampling D(h) (n.h))."""
    alpha = max(roughness, 1e-3) ** 2
    u = _hammersley(n)
    phi = 2 * np.pi * u[:, 0]
    cos_t = np.sqrt((1 - u[:, 1]) / (1 + (alpha * alpha - 1) * u[:, 1]))
    sin_t = np.sqrt(1 - cos_t * cos_t)
    return np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=1)


def _frame(n: np.ndarray):
    """Orthonormal tangent frames (N, 3) x 2 around unit normals n (N, 3)."""
    up = np.where(np.abs(n[:, 1:2]) < 0.999, np.array([[0.0, 1.0, 0.0]]), np.array([[1.0, 0.0, 0.0]]))
    t = np.cross(up, n)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return t, np.cross(n, t)


def prefilter(width: int, roughness: float, samples: int = SAMPLES) -> np.ndarray:
    """One level of the specular chain: sum L(l) (n.l) / sum (n.l) over GGX samples with n = v."""
    dirs, _ = equirect_directions(width)
    n = dirs.reshape(-1, 3)
    if roughness <= 0.0:
        return studio_radiance(n).reshape(dirs.shape)
    t, b = _frame(n)
    h = _ggx_half_vectors(roughness, samples)
    out = np.zeros_like(n)
    total = np.zeros(len(n))
    for hx, hy, hz in h:  # one pass over all texels per sample: a few hundred vectorised steps
        hw = t * hx + b * hy + n * hz
        n_dot_h = hz
        l_dir = 2 * n_dot_h * hw - n
        n_dot_l = 2 * n_dot_h * n_dot_h - 1
        if n_dot_l <= 0:
            continue
        out += studio_radiance(l_dir) * n_dot_l
        total += n_dot_l
    return (out / np.maximum(total, 1e-9)[:, None]).reshape(dirs.shape)


def sh_basis(d: np.ndarray) -> np.ndarray:
    """The 9 real SH basis functions (N, 9) at unit directions d (N, 3)."""
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    return np.stack([
        0.282095 * np.ones_like(x), 0.488603 * y, 0.488603 * z, 0.488603 * x,
        1.092548 * x * y, 1.092548 * y * z, 0.315392 * (3 * z * z - 1), 1.092548 * x * z,
        0.546274 * (x * x - y * y)], axis=1)


def irradiance_sh(width: int = 128) -> np.ndarray:
    """Irradiance / pi as SH coefficients (9, 3): radiance projected, then cosine-convolved."""
    dirs, sin_t = equirect_directions(width)
    d = dirs.reshape(-1, 3)
    solid = (sin_t * (2 * np.pi / width) * (np.pi / (width // 2))).reshape(-1)
    coeffs = (sh_basis(d) * solid[:, None]).T @ studio_radiance(d)
    band = np.array([np.pi, *[2 * np.pi / 3] * 3, *[np.pi / 4] * 5])
    return (coeffs * band[:, None] / np.pi).astype(np.float32)


def brdf_lut(size: int = LUT_SIZE, samples: int = SAMPLES) -> np.ndarray:
    """(A, B) with F0 * A + B = the GGX BRDF's hemispherical integral (Smith G, k = alpha / 2)."""
    n_dot_v = (np.arange(size) + 0.5) / size
    out = np.zeros((size, size, 2))
    for row in range(size):
        roughness = (row + 0.5) / size
        alpha = roughness * roughness
        h = _ggx_half_vectors(roughness, samples)  # (S, 3) around n = +z
        v = np.stack([np.sqrt(1 - n_dot_v**2), np.zeros(size), n_dot_v], axis=1)  # (V, 3)
        v_dot_h = v @ h.T  # (V, S)
        n_dot_l = np.clip(2 * v_dot_h * h[None, :, 2] - n_dot_v[:, None], 0, None)
        k = alpha / 2
        g = (n_dot_l / (n_dot_l * (1 - k) + k)) * (n_dot_v / (n_dot_v * (1 - k) + k))[:, None]
        vis = np.where(n_dot_l > 0, g * np.clip(v_dot_h, 0, None) / (h[None, :, 2] * n_dot_v[:, None]), 0.0)
        fc = (1 - np.clip(v_dot_h, 0, 1)) ** 5
        out[row, :, 0] = ((1 - fc) * vis).mean(axis=1)
        out[row, :, 1] = (fc * vis).mean(axis=1)
    return out


def compute() -> Environment:
    levels = [prefilter(BASE_WIDTH >> k, k / (LEVELS - 1)).astype(np.float16) for k in range(LEVELS)]
    return Environment(levels=levels, sh=irradiance_sh(), lut=brdf_lut().astype(np.float16),
                       key_direction=KEY_DIRECTION.astype(np.float32))


def cache_dir() -> Path:
    explicit = os.environ.get("VIEWER_CACHE_DIR")
    if explicit:
        return Path(explicit)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "viewer"


def cache_path() -> Path:
    return cache_dir() / f"studio-ibl-v{VERSION}-{BASE_WIDTH}-{LEVELS}-{LUT_SIZE}-{SAMPLES}.npz"


@cache
def studio() -> Environment:
    """The studio, from the cache file when there is a readable one, else computed and saved."""
    path = cache_path()
    try:
        with np.load(path) as f:
            return Environment(levels=[f[f"level{k}"] for k in range(LEVELS)], sh=f["sh"], lut=f["lut"],
                               key_direction=f["key_direction"])
    except Exception:  # noqa: BLE001 - missing, truncated, foreign: any unreadable cache is recomputed
        pass
    env = compute()
    _save(env, path)
    return env


def _save(env: Environment, path: Path) -> None:
    """Write atomically (a temporary file renamed), so a concurrent start never reads half a file;
    an unwritable cache only costs the next start the computation again."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
        with os.fdopen(fd, "wb") as f:
            np.savez(f, sh=env.sh, lut=env.lut, key_direction=env.key_direction,
                     **{f"level{k}": lv for k, lv in enumerate(env.levels)})
        os.replace(tmp, path)
    except OSError:
        pass
