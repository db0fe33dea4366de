"""The one clock (controller.Clock) over the engine: what the window, render-anim and the API run."""

import numpy as np
import pytest

from viewer import resources
from viewer.io import load
from viewer.playback import schedule
from viewer.playback.controller import Clock, Playback
from viewer.playback.engine import Engine
from viewer.playback.state import AnimState


@pytest.fixture(scope="module")
def skater():
    return load(resources.bundled_character())


def run(clock, seconds, fps=60):
    for _ in range(int(round(seconds * fps))):
        clock.advance(1 / fps)


def test_once_for_ten_seconds_then_reverse_agrees_with_the_controller(skater):
    # the case: a 2.5 s clip played once for 10 s, then backwards for 0.5 s
    e = Engine(skater, AnimState(actions=schedule.play("wave"), mode="once"))
    clock = Clock(e)
    pb = Playback(start=0.0, end=2.5, mode="once")
    for _ in range(600):
        clock.advance(1 / 60)
        pb.advance(1 / 60)
    assert e.state.time == pytest.approx(2.5) and pb.clip_time() == pytest.approx(2.5)
    e.state.speed = pb.speed = -1.0
    run(clock, 0.5)
    for _ in range(30):
        pb.advance(1 / 60)
    assert e.state.time == pytest.approx(2.0) and pb.clip_time() == pytest.approx(2.0)


@pytest.mark.parametrize("mode,expected", [("loop", lambda d: 1.35 - d), ("pingpong", lambda d: 2 * d - 1.35),
                                           ("once", lambda d: d)])
def test_loop_modes_on_the_clock(skater, mode, expected):
    e = Engine(skater, AnimState(actions=schedule.play("walk"), mode=mode))  # 1.1 s
    clock = Clock(e)
    run(clock, 1.35)
    expected = expected(skater.clip("walk").duration)
    layers = e.base_layers(e.state.time)
    assert layers[0].time == pytest.approx(expected, abs=1e-9)


def test_once_holds_the_whole_then_schedule(skater):
    # "walk then wave" lasts 1.1 + 2.5 - 0.3 s: once clamps there, not at walk's end
    e = Engine(skater, AnimState(actions=schedule.then(skater, "walk", "wave", 0.3), mode="once"))
    run(Clock(e), 10.0)
    assert e.state.time == pytest.approx(1.1 + 2.5 - 0.3, abs=1e-6)  # float32 clip lengths
    assert [x.clip.name for x in e.base_layers(e.state.time)] == ["wave"]


def test_paused_and_negative_speed(skater):
    e = Engine(skater, AnimState(actions=schedule.play("walk"), speed=-2.0))
    clock = Clock(e)
    run(clock, 0.25)
    assert e.state.time == pytest.approx(-0.5)
    assert e.base_layers(e.state.time)[0].time == pytest.approx(1.1 - 0.5, abs=1e-6)  # looping backwards
    e.state.playing = False
    run(clock, 1.0)
    assert e.state.time == pytest.approx(-0.5)


def test_step_key_pauses_on_the_playing_clips_keys(skater):
    e = Engine(skater, AnimState(actions=schedule.play("walk"), time=0.51))
    clock = Clock(e)
    clock.step_key(+1)
    keys = skater.clip("walk").key_times
    assert not e.state.playing
    assert e.state.time == pytest.approx(float(keys[keys > 0.51][0]))
    clock.step_key(-1)  # back over 0.51 to the key before it
    assert e.state.time == pytest.approx(float(keys[keys < 0.51][-1]))


def test_the_clock_and_pose_at_agree(skater):
    # a pose reached by ticking equals the pose evaluated at that time directly (no springs)
    e = Engine(skater, AnimState(actions=schedule.crossfade(skater, schedule.play("walk"), "ride", 0.2, 0.5)))
    clock = Clock(e)
    for _ in range(40):
        pose = clock.tick(1 / 60)
    assert e.state.time == pytest.approx(40 / 60)
    np.testing.assert_array_equal(pose.world, e.pose_at(e.state.time).world)
