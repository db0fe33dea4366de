"""The window's fast path: the compiled kernel where the state allows, the reference otherwise,
decided in one place (playback/kernel_path.py) and equal to the reference where it runs."""

import numpy as np
import pytest

from viewer import resources
from viewer.io import load
from viewer.playback import schedule
from viewer.playback.engine import Engine
from viewer.playback.state import AnimState, Trigger, shake_from_preset

pytest.importorskip("numba", reason="numba is not installed: the window uses the numpy reference")


@pytest.fixture(scope="module")
def skater():
    return load(resources.bundled_character())


def states(model):
    yield AnimState(actions=schedule.play("walk"))
    yield AnimState(actions=schedule.play("ride"), shake_enabled=True, shake=shake_from_preset("arm-shake"))
    yield AnimState(actions=schedule.crossfade(model, schedule.play("walk"), "ride", 0.2, 0.6, warp=True),
                    shake_enabled=True, shake=shake_from_preset("shiver"))
    yield AnimState(actions=schedule.blend(schedule.play("idle"), "wave", 0.35), mode="pingpong")
    yield AnimState(actions=schedule.then(model, "walk", "jump", 0.3), mode="once")
    # three and four clips mixed, a forced interpolation, base weights below 1 (the rest fills them)
    yield AnimState(actions=schedule.blend(schedule.blend(schedule.play("walk"), "idle", 0.3), "ride", 0.3),
                    shake_enabled=True, shake=shake_from_preset("arm-shake"))
    yield AnimState(actions=schedule.blend(schedule.blend(schedule.blend(schedule.play("idle"), "walk", 0.5), "wave",
                                                          0.25), "ride", 0.6), interp="cubic")
    yield AnimState(actions=schedule.blend(schedule.play("wave"), "walk", 0.4), interp="nearest")
    faded = AnimState(actions=schedule.play("walk"))
    faded.actions[0].weight = 0.55
    yield faded


@pytest.mark.parametrize("t", [0.0, 0.45, 0.93, 2.7])
def test_the_kernel_draws_what_the_reference_computes(skater, t):
    for state in states(skater):
        e = Engine(skater, state)
        fast = e.evaluate(t, draw_only=True)
        assert e.route == "kernel", e.route
        ref = e.evaluate(t)
        np.testing.assert_allclose(fast.palettes[0], ref.palettes[0], atol=2e-6)  # float32 lanes (test_crowd)
        joints = skater.skins[0].joints
        np.testing.assert_allclose(fast.world[0, joints], ref.world[0, joints], atol=1e-5)


@pytest.mark.parametrize("edit,reason", [
    (lambda st: setattr(st.spring, "enabled", True) or setattr(st.spring, "chain", "ponytail_01"), "springs"),
    (lambda st: setattr(st.noise, "enabled", True), "noise"),
    (lambda st: st.triggers.append(Trigger("arm-shake", 0.4)), "a triggered shake"),
    (lambda st: st.actions.append(schedule.override_layer("wave", "clavicle_r")), "a masked or additive layer"),
    (lambda st: setattr(st, "actions", []), "the rest pose"),
])
def test_what_the_kernel_lacks_falls_back_to_the_reference(skater, edit, reason):
    state = AnimState(actions=schedule.play("walk"))
    edit(state)
    e = Engine(skater, state)
    got = e.evaluate(0.5, spring_dt=1 / 60, draw_only=True)
    assert e.route == f"numpy ({reason})"
    want = Engine(skater, state).evaluate(0.5, spring_dt=1 / 60)
    np.testing.assert_array_equal(got.palettes[0], want.palettes[0])


def test_exact_evaluation_never_takes_the_kernel(skater):
    e = Engine(skater, AnimState(actions=schedule.play("walk")))
    pose = e.evaluate(0.3)
    assert e.route == "numpy" and pose.local is not None and np.isfinite(pose.world).all()


def test_a_pose_keeps_its_palettes_after_the_next_frame(skater):
    """The prepared call reuses its output buffer: each pose gets a copy."""
    e = Engine(skater, AnimState(actions=schedule.play("walk")))
    first = e.evaluate(0.1, draw_only=True)
    kept = first.palettes[0].copy()
    e.evaluate(0.7, draw_only=True)
    assert np.array_equal(first.palettes[0], kept)
