"""The mixer's actions: closed-form time mappings and weight ramps."""

import numpy as np
import pytest

from viewer import resources
from viewer.anim.blending import mix
from viewer.anim.mixer import ClipAction, Mixer, ramp, weight_at, wrap_time
from viewer.anim.sampling import sample
from viewer.io import load


@pytest.fixture(scope="module")
def skater():
    return load(resources.bundled_character())


def test_ramps_and_weights():
    assert [ramp(t, (1.0, 0.5)) for t in (0.9, 1.0, 1.25, 1.5, 9)] == [0.0, 0.0, 0.5, 1.0, 1.0]
    assert ramp(1.0, (1.0, 0.0)) == 1.0 and ramp(0.99, (1.0, 0.0)) == 0.0  # a step
    assert weight_at(0.8, (0.0, 1.0), (2.0, 1.0), 0.5) == pytest.approx(0.4)
    assert weight_at(0.8, (0.0, 1.0), (2.0, 1.0), 2.75) == pytest.approx(0.2)


def test_time_mapping_start_speed_and_loop(skater):
    walk = skater.clip("walk")
    a = ClipAction(walk, start=2.0, speed=0.5, loop="loop")
    assert a.time_at(2.0) == 0.0
    assert a.time_at(3.0) == pytest.approx(0.5)
    assert a.time_at(2.0 + 2 * walk.duration + 0.2) == pytest.approx(0.1)
    assert a.span() == pytest.approx((2.0, 2.0 + 2 * walk.duration))
    assert ClipAction(walk, loop="once").time_at(7.0) == walk.duration
    assert wrap_time(-0.5, 0.0, 2.0, "loop") == pytest.approx(1.5)


def test_warp_follows_the_leaders_phase_then_its_own_rate(skater):
    walk, ride = skater.clip("walk"), skater.clip("ride")
    lead = ClipAction(walk)
    b = ClipAction(ride, start=0.3, fade_in=(0.3, 0.6), sync=lead)
    for t in (0.3, 0.5, 0.9):
        assert b.time_at(t) / ride.duration == pytest.approx(lead.phase(t))
    assert b.unwrapped_time(1.4) == pytest.approx(b.unwrapped_time(0.9) + 0.5)


def test_mixing_is_the_weighted_blend_and_layers_apply_in_order(skater):
    sk = skater.skeleton
    walk, idle, wave = skater.clip("walk"), skater.clip("idle"), skater.clip("wave")
    m = Mixer([ClipAction(walk, weight=0.7), ClipAction(idle, weight=0.3)])
    want = mix([sample(walk, sk, [0.4]), sample(idle, sk, [0.4])], [0.7, 0.3], sk)
    got = m.local_pose(sk, 0.4)
    np.testing.assert_allclose(got.rotation, want.rotation, atol=1e-15)
    mask = np.zeros(sk.joint_count)
    mask[sk.subtree_mask(sk.index("clavicle_r"))] = 1.0
    layered = Mixer(m.actions + [ClipAction(wave, mask=mask, blend="override")]).local_pose(sk, 0.4)
    np.testing.assert_allclose(layered.rotation[0, mask == 0], got.rotation[0, mask == 0], atol=1e-12)
    assert np.abs(layered.rotation[0, mask == 1] - got.rotation[0, mask == 1]).max() > 0.05


def test_current_is_what_weighs_most(skater):
    walk, ride = skater.clip("walk"), skater.clip("ride")
    m = Mixer([ClipAction(walk, fade_out=(1.0, 1.0)), ClipAction(ride, start=1.0, fade_in=(1.0, 1.0))])
    assert m.current(0.5).clip is walk and m.current(1.7).clip is ride and m.current(3).clip is ride
    assert [x.clip.name for x in m.base(3.0)] == ["ride"]
    with pytest.raises(ValueError, match="blend 'sum'"):
        Mixer([ClipAction(walk, blend="sum")])
