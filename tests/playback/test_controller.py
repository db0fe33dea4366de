import numpy as np
import pytest

from viewer.playback.controller import Playback, wrap_time


def test_loop_once_pingpong():
    assert wrap_time(2.5, 0.0, 2.0, "loop") == pytest.approx(0.5)
    assert wrap_time(-0.5, 0.0, 2.0, "loop") == pytest.approx(1.5)
    assert wrap_time(2.5, 0.0, 2.0, "once") == 2.0
    assert wrap_time(-1.0, 0.0, 2.0, "once") == 0.0
    assert wrap_time(2.5, 0.0, 2.0, "pingpong") == pytest.approx(1.5)
    assert wrap_time(4.5, 0.0, 2.0, "pingpong") == pytest.approx(0.5)


def test_fixed_dt_playback_is_deterministic_and_reversible():
    p = Playback(end=1.0, speed=1.0)
    for _ in range(30):
        p.advance(1 / 60)
    assert p.clip_time() == pytest.approx(0.5)
    p.speed = -2.0
    for _ in range(15):
        p.advance(1 / 60)
    assert p.clip_time() == pytest.approx(0.0, abs=1e-12)


def test_once_clamps_and_then_reverses_at_once():
    p = Playback(end=1.0, mode="once")
    p.advance(5.0)
    assert p.clip_time() == 1.0
    p.speed = -1.0
    p.advance(0.25)
    assert p.clip_time() == pytest.approx(0.75)


def test_pause_scrub_and_step_key():
    p = Playback(end=2.0)
    p.playing = False
    p.advance(1.0)
    assert p.clip_time() == 0.0
    p.scrub(0.7)
    keys = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    assert p.step_key(keys, +1) == 1.0
    assert p.step_key(keys, -1) == 0.5
    assert not p.playing
