"""The studio's precomputed lighting against closed forms, and its cache."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.render import environment as env


@pytest.fixture
def constant_studio(monkeypatch):
    monkeypatch.setattr(env, "studio_radiance", lambda d: np.full((len(d), 3), 0.7))


def test_a_constant_environment_prefilters_and_irradiates_to_itself(constant_studio):
    for roughness in (0.0, 0.4, 1.0):
        level = env.prefilter(16, roughness, samples=64)
        assert np.allclose(level, 0.7, atol=1e-6)
    sh = env.irradiance_sh(64)
    d = np.random.default_rng(0).normal(size=(50, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # irradiance / pi of a uniform radiance L is L, whatever the normal
    assert np.allclose(env.sh_basis(d) @ sh, 0.7, atol=2e-3)


def test_irradiance_of_a_single_bright_cap_follows_the_cosine(monkeypatch):
    """A small bright cap overhead: E(n) / pi ~ L * solid angle * max(cos, 0) / pi (order-2 SH: within the
    SH's own ringing)."""
    monkeypatch.setattr(env, "studio_radiance", lambda d: np.where(d[:, 1:2] > 0.95, 10.0, 0.0) * np.ones(3))
    sh = env.irradiance_sh(256)
    omega = 2 * np.pi * (1 - 0.95)
    up, side, down = (env.sh_basis(np.array([v], float)) @ sh for v in ((0, 1, 0), (1, 0, 0), (0, -1, 0)))
    assert up[0, 0] == pytest.approx(10 * omega * 0.975 / np.pi, rel=0.12)
    assert up[0, 0] > side[0, 0] > down[0, 0]
    assert abs(down[0, 0]) < 0.1 * up[0, 0]


def test_brdf_lut_limits():
    lut = env.brdf_lut(16, samples=256)
    a, b = lut[..., 0], lut[..., 1]
    assert a.min() >= 0 and b.min() >= 0
    assert (a + b).max() <= 1.0 + 1e-3  # no energy from nowhere
    assert a[0, -1] + b[0, -1] == pytest.approx(1.0, abs=0.03)  # smooth, head-on: the mirror
    assert b[0, -1] < 0.01  # and Fresnel's F0 alone
    assert (a + b)[-1].mean() < (a + b)[0].mean()  # rough surfaces lose the multiple-scattering share
    assert np.all(np.diff(b[0]) <= 1e-3)  # Fresnel's bias grows towards grazing


@pytest.mark.slow  # computes the studio's IBL
def test_the_studio_is_computed_once_then_read_from_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("VIEWER_CACHE_DIR", str(tmp_path))
    env.studio.cache_clear()
    try:
        first = env.studio()
        assert env.cache_path().is_file()
        env.studio.cache_clear()
        monkeypatch.setattr(env, "compute", lambda: pytest.fail("recomputed although cached"))
        again = env.studio()
        assert all(np.array_equal(x, y) for x, y in zip(first.levels, again.levels, strict=True))
        assert np.array_equal(first.sh, again.sh) and np.array_equal(first.lut, again.lut)
    finally:
        env.studio.cache_clear()


@pytest.mark.slow  # computes the studio's IBL
def test_a_broken_cache_file_is_recomputed(tmp_path, monkeypatch):
    monkeypatch.setenv("VIEWER_CACHE_DIR", str(tmp_path))
    env.studio.cache_clear()
    try:
        env.cache_path().write_bytes(b"not an npz")
        studio = env.studio()
        assert len(studio.levels) == env.LEVELS
        assert studio.levels[0].shape == (env.BASE_WIDTH // 2, env.BASE_WIDTH, 3)
    finally:
        env.studio.cache_clear()
