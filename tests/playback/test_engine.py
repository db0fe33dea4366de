"""The engine on the bundled character and on a hand-built 3-level chain."""

import numpy as np
import pytest

from viewer import resources
from viewer.anim import quat
from viewer.anim.skeleton import Skeleton
from viewer.anim.transform import compose
from viewer.io import load
from viewer.model import Model
from viewer.playback import schedule
from viewer.playback.controller import Clock
from viewer.playback.engine import Engine, EngineError, envelope
from viewer.playback.state import AnimState, ShakeParams, Trigger, load_shake, save_shake, shake_from_preset


def clip_state(clip, **kw) -> AnimState:
    """An AnimState playing ``clip`` ("none": the rest pose)."""
    return AnimState(actions=schedule.play(clip), **kw)


@pytest.fixture(scope="module")
def skater():
    return load(resources.bundled_character())


def chain_model():
    # a 3-level chain standing 2 m tall, plus a sibling outside the shaken subtree:
    #   base(0) -> mid(1) -> tip(2)      (1 m apart, +Y)
    #   other(3), a second root
    sk = Skeleton(names=("base", "mid", "tip", "other"), parents=np.array([-1, 0, 1, -1]),
                  rest_translation=np.array([[0, 0, 0], [0, 1.0, 0], [0, 1.0, 0], [1, 0, 0.0]]),
                  rest_rotation=np.tile(quat.IDENTITY, (4, 1)), rest_scale=np.ones((4, 3)))
    return Model(path="chain", format="test", skeleton=sk, skins=[], meshes=[], materials=[], clips=[])


def rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def tr(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


@pytest.mark.parametrize("attenuation,modifiers", [(0.3, [1.0, 1.3, 1.6]), (-0.3, [1.0, 0.7, 0.4]),
                                                   (-0.6, [1.0, 0.4, 0.0])])
@pytest.mark.parametrize("t", [0.0, 0.013, 0.25, 1.7])
def test_shake_matches_the_formula_on_a_3_level_chain(attenuation, modifiers, t):
    model = chain_model()
    params = ShakeParams(speed=40, amplitude=0.3, attenuation=attenuation, trans=(0.2, 1.0, -0.5),
                         rot=(0.05, 0.1, -0.2), fade=0.25, bone="base")
    engine = Engine(model, clip_state("none", shake_enabled=True, shake=params))
    got = engine.local_matrices(t)[0]
    unit = 0.01 * 2.0  # 1% of the 2 m bind-pose height
    factor = np.cos(t * 40) * 0.3
    for j in range(3):
        f = factor * modifiers[j] * (1 - 0.25)
        rest = compose(model.skeleton.rest_translation[j], quat.IDENTITY, np.ones(3))
        shift = tr(np.array([0.2, 1.0, -0.5]) * f * unit)
        expected = rest @ shift @ rz(-0.2 * f) @ ry(0.1 * f) @ rx(0.05 * f)
        np.testing.assert_allclose(got[j], expected, atol=1e-12)
    # outside the subtree: untouched
    np.testing.assert_array_equal(got[3], compose(np.array([1.0, 0, 0]), quat.IDENTITY, np.ones(3)))


def test_fade_one_gives_the_unshaken_pose_exactly(skater):
    plain = Engine(skater, clip_state("walk")).local_matrices(0.37)
    shaken = shake_from_preset("arm-shake")
    shaken.fade = 1.0
    faded = Engine(skater, clip_state("walk", shake_enabled=True, shake=shaken)).local_matrices(0.37)
    np.testing.assert_array_equal(plain, faded)
    shaken.fade = 0.0
    live = Engine(skater, clip_state("walk", shake_enabled=True, shake=shaken)).local_matrices(0.37)
    assert np.abs(live - plain).max() > 1e-4


def test_transition_timing_is_exact(skater):
    e = Engine(skater, AnimState(actions=schedule.then(skater, "walk", "wave", 0.4)))
    len_a, len_b = skater.clip("walk").duration, skater.clip("wave").duration
    start_b = len_a - 0.4
    layers = e.base_layers(0.5)
    assert [(x.clip.name, x.weight) for x in layers] == [("walk", 1.0)]
    layers = e.base_layers(start_b + 0.1)
    assert [x.clip.name for x in layers] == ["walk", "wave"]
    assert layers[1].time == pytest.approx(0.1) and layers[1].weight == pytest.approx(0.25)
    assert layers[0].time == pytest.approx(start_b + 0.1)
    layers = e.base_layers(len_a)
    assert [(x.clip.name, x.weight) for x in layers] == [("wave", 1.0)]
    assert layers[0].time == pytest.approx(0.4)
    # the whole sequence lasts len(A) + len(B) - D (then B holds in "once", loops in "loop")
    e.state.mode = "once"
    assert e.base_layers(len_a + len_b - 0.4)[0].time == pytest.approx(len_b)
    assert e.base_layers(len_a + len_b)[0].time == pytest.approx(len_b)


@pytest.mark.parametrize("warp", [False, True])
def test_crossfade_weights_sum_to_one(skater, warp):
    e = Engine(skater, AnimState(actions=schedule.crossfade(skater, schedule.play("walk"), "ride", 0.3, 0.6, warp)))
    for t in np.linspace(0, 2, 41):
        layers = e.base_layers(float(t))
        assert sum(x.weight for x in layers) == pytest.approx(1.0)
        w_ride = sum(x.weight for x in layers if x.clip.name == "ride")
        assert w_ride == pytest.approx(np.clip((t - 0.3) / 0.6, 0, 1))
    if warp:  # phase sync: ride's phase equals walk's phase during the fade
        layers = e.base_layers(0.6)
        assert layers[1].time / 2.4 == pytest.approx(layers[0].time / 1.1)


def test_blend_option_mixes_at_the_same_time(skater):
    e = Engine(skater, AnimState(actions=schedule.blend(schedule.play("walk"), "idle", 0.3), time=0.5))
    layers = e.base_layers(0.5)
    assert [(x.clip.name, round(x.weight, 6), x.time) for x in layers] == [("walk", 0.7, 0.5),
                                                                          ("idle", 0.3, 0.5)]


def test_masked_layer_moves_only_its_subtree(skater):
    base = Engine(skater, clip_state("idle")).local_pose(1.0)
    state = AnimState(actions=schedule.play("idle") + [schedule.override_layer("wave", "clavicle_r")])
    layered = Engine(skater, state).local_pose(1.0)
    sk = skater.skeleton
    inside = sk.subtree_mask(sk.index("clavicle_r"))
    np.testing.assert_array_equal(layered.rotation[0, ~inside], base.rotation[0, ~inside])
    assert np.abs(layered.rotation[0, inside] - base.rotation[0, inside]).max() > 0.1


def test_triggers_envelope_and_overlap(skater):
    assert envelope(-0.1, 1.0) == 0.0 and envelope(1.1, 1.0) == 0.0
    assert envelope(0.5, 1.0) == pytest.approx(1.0)
    assert 0.0 < envelope(0.05, 1.0) < 1.0
    plain = Engine(skater, clip_state("ride")).local_matrices(1.0)
    one = Engine(skater, clip_state("ride", triggers=[Trigger("arm-shake", 0.8)])).local_matrices(1.0)
    two = Engine(skater, clip_state("ride", triggers=[Trigger("arm-shake", 0.8),
                                                           Trigger("hit-react", 0.9)])).local_matrices(1.0)
    before = Engine(skater, clip_state("ride", triggers=[Trigger("arm-shake", 1.5)])).local_matrices(1.0)
    np.testing.assert_array_equal(before, plain)
    assert np.abs(one - plain).max() > 1e-4 and np.abs(two - one).max() > 1e-4


@pytest.mark.slow
def test_spring_settles_onto_the_animation(skater):
    st = clip_state("jump", mode="once")
    st.spring.enabled, st.spring.chain = True, "ponytail_01"
    sprung = Engine(skater, st)
    plain = Engine(skater, clip_state("jump", mode="once"))
    tip = skater.skeleton.index("ponytail_04")
    mid = sprung.pose_at(0.75).world[0, tip, :3, 3]
    assert np.linalg.norm(mid - plain.pose_at(0.75).world[0, tip, :3, 3]) > 0.01  # it lags in the air
    late = sprung.pose_at(6.0).world[0, tip, :3, 3]
    np.testing.assert_allclose(late, plain.pose_at(6.0).world[0, tip, :3, 3], atol=1e-4)


@pytest.mark.slow
def test_spring_is_frame_rate_independent(skater):
    # the same 1.2 s of the jump stepped at 30, 144 and 150 fps: the ponytail tip of a 1.75 m
    # character agrees with a 600 fps run within 1 mm (0.06% of its height)
    tip = skater.skeleton.index("ponytail_04")

    def run(fps):
        st = clip_state("jump", mode="once")
        st.spring.enabled, st.spring.chain = True, "ponytail_01"
        e = Engine(skater, st)
        e.pose_at(0.0)
        clock = Clock(e)
        out = {}
        for k in range(1, int(1.2 * fps) + 1):
            p = clock.tick(1.0 / fps)
            out[round(k / fps, 6)] = p.world[0, tip, :3, 3]
        return out

    fine = run(600)
    for fps in (30, 144, 150):
        got = run(fps)
        for t in (0.4, 0.8, 1.2):
            key = min(got, key=lambda k: abs(k - t))
            if abs(key - t) < 1e-9:
                assert np.linalg.norm(got[key] - fine[t]) < 1e-3, (fps, t)


def test_noise_is_seeded_smooth_and_bounded(skater):
    from viewer.anim.procedural import NoiseShake

    a, b = NoiseShake(5, seed=1), NoiseShake(5, seed=1)
    t = np.linspace(0, 4, 961)  # 240 Hz
    va, vb = a.angles(t), b.angles(t)
    np.testing.assert_array_equal(va, vb)
    assert np.abs(va).max() <= 1.0
    assert np.abs(np.diff(va, axis=0)).max() < 0.1  # no pops between 240 Hz samples
    assert np.abs(NoiseShake(5, seed=2).angles(t) - va).max() > 0.1


def test_presets_round_trip_as_json(tmp_path):
    p = shake_from_preset("head-bob")
    save_shake(p, tmp_path / "bob.json")
    assert load_shake(tmp_path / "bob.json") == p
    (tmp_path / "bad.json").write_text("{ nope")
    with pytest.raises(ValueError, match="bad.json: invalid JSON"):
        load_shake(tmp_path / "bad.json")
    (tmp_path / "odd.json").write_text('{"speed": 3, "wobble": 1}')
    with pytest.raises(ValueError, match="unknown shake parameter"):
        load_shake(tmp_path / "odd.json")


def test_unknown_names_are_engine_errors(skater):
    with pytest.raises(EngineError, match="no clip named 'moonwalk'"):
        Engine(skater, AnimState(actions=schedule.crossfade(skater, schedule.play("walk"), "moonwalk", 0, 0.5)))
    state = AnimState(actions=schedule.play("walk") + [schedule.additive_layer("moonwalk")])
    with pytest.raises(EngineError, match="no clip named 'moonwalk'"):
        Engine(skater, state).validate()
