"""Morph weights as node properties: the layout, the morph itself, sampling (STEP / LINEAR /
CUBICSPLINE against the textbook formulas) and the mixer's blends (cross-fade, masked override,
additive) on weights, each against a formula written out here."""

import numpy as np
import pytest

from viewer.anim import quat
from viewer.anim.blending import add, mix, override
from viewer.anim.clip import MorphChannel, build_clip
from viewer.anim.masks import joint_mask
from viewer.anim.mixer import ClipAction, Mixer
from viewer.anim.morph import MorphTargets, apply, build_layout
from viewer.anim.sampling import sample
from viewer.anim.skeleton import Skeleton

REST = {1: np.array([0.2, 0.0, 0.5]), 3: np.array([1.0, 0.25])}  # joints 1 (3 targets) and 3 (2)


@pytest.fixture()
def skel():
    j = 4  # root -> spine -> head; root -> leg
    return Skeleton(names=("root", "spine", "head", "leg"), parents=np.array([-1, 0, 1, 0]),
                    rest_translation=np.zeros((j, 3)), rest_rotation=np.tile(quat.IDENTITY, (j, 1)),
                    rest_scale=np.ones((j, 3)), morph=build_layout(j, REST))


def test_layout_gives_each_node_its_slots(skel):
    m = skel.morph
    assert m.size == 5
    assert m.slots(1) == slice(0, 3) and m.slots(3) == slice(3, 5) and m.slots(0) == slice(0, 0)
    np.testing.assert_array_equal(m.slot_joint, [1, 1, 1, 3, 3])
    np.testing.assert_array_equal(m.rest, [0.2, 0.0, 0.5, 1.0, 0.25])
    np.testing.assert_array_equal(sample(None, skel, [0.0, 1.0]).weights, [m.rest, m.rest])


def test_apply_is_base_plus_the_weighted_deltas():
    base = np.array([[0.0, 0, 0], [1, 1, 1]])
    d = np.array([[[1.0, 0, 0], [0, 1, 0]], [[0, 0, 2.0], [0, 0, 0]]])  # (T=2, V=2, 3)
    np.testing.assert_allclose(apply(base, d, np.array([0.5, 0.25])), [[0.5, 0, 0.5], [1, 1.5, 1]])
    batched = apply(base, d, np.array([[1.0, 0], [0, 1.0]]))
    np.testing.assert_allclose(batched, [base + d[0], base + d[1]])
    assert MorphTargets(d.astype(np.float32)).count == 2


def _clip(interp, values, times=(0.0, 1.0, 3.0), target=1):
    return build_clip("c", [], [MorphChannel(target, interp, np.array(times), np.asarray(values, float))])


def test_linear_and_step_weights(skel):
    keys = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.5], [0.0, 0.0, 1.0]])
    lin = sample(_clip("LINEAR", keys), skel, [0.25, 2.0, 5.0]).weights
    np.testing.assert_allclose(lin[0, :3], 0.75 * keys[0] + 0.25 * keys[1])
    np.testing.assert_allclose(lin[1, :3], 0.5 * keys[1] + 0.5 * keys[2])
    np.testing.assert_allclose(lin[2, :3], keys[2])  # after the last key: held
    np.testing.assert_allclose(lin[:, 3:], np.tile(REST[3], (3, 1)))  # the other node rests
    step = sample(_clip("STEP", keys), skel, [0.99, 1.0, 2.9]).weights[:, :3]
    np.testing.assert_allclose(step, [keys[0], keys[1], keys[1]])


def test_cubicspline_weights_are_the_specs_hermite(skel):
    rng = np.random.default_rng(3)
    tri = rng.normal(size=(3, 3, 2))  # (key, in/value/out, W)
    clip = _clip("CUBICSPLINE", tri, target=3)
    t, (t0, t1) = 1.8, (1.0, 3.0)
    dt, s = t1 - t0, (1.8 - 1.0) / 2.0
    p0, m0, p1, m1 = tri[1, 1], dt * tri[1, 2], tri[2, 1], dt * tri[2, 0]
    want = ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * m0 + (-2 * s**3 + 3 * s**2) * p1
            + (s**3 - s**2) * m1)
    np.testing.assert_allclose(sample(clip, skel, [t]).weights[0, 3:], want, atol=1e-12)


def test_a_cross_fade_blends_weights_and_the_rest_fills(skel):
    a = sample(_clip("STEP", np.ones((3, 3))), skel, [0.0])
    b = sample(_clip("STEP", np.zeros((3, 3))), skel, [0.0])
    mixed = mix([a, b], [0.3, 0.5], skel)  # 0.2 left to the rest weights
    np.testing.assert_allclose(mixed.weights[0, :3], 0.3 * 1 + 0.5 * 0 + 0.2 * REST[1])
    np.testing.assert_allclose(mixed.weights[0, 3:], REST[3])


def test_a_masked_override_moves_only_the_masked_nodes_weights(skel):
    base = sample(None, skel, [0.0])
    layer = sample(build_clip("l", [], [MorphChannel(1, "STEP", np.zeros(1), np.ones((1, 3))),
                                         MorphChannel(3, "STEP", np.zeros(1), np.zeros((1, 2)))]), skel, [0.0])
    mask = joint_mask(skel, "spine")  # spine and head, not the leg (joint 3)
    out = override(base, layer, 0.5 * mask, skel)
    np.testing.assert_allclose(out.weights[0, :3], REST[1] + 0.5 * (1 - REST[1]))
    np.testing.assert_allclose(out.weights[0, 3:], REST[3])


def test_an_additive_layer_adds_its_change_from_its_first_frame(skel):
    keys = np.array([[0.1, 0.1, 0.1], [0.4, 0.1, 0.0], [0.1, 0.1, 0.1]])
    clip = _clip("LINEAR", keys)
    mixer = Mixer([ClipAction(_clip("STEP", np.full((3, 3), 0.3))), ClipAction(clip, blend="add", weight=0.5)])
    got = mixer.local_pose(skel, 1.0).weights[0, :3]
    np.testing.assert_allclose(got, 0.3 + 0.5 * (keys[1] - keys[0]))
    base, layer, ref = (sample(c, skel, [t]) for c, t in ((None, 0), (clip, 1.0), (clip, 0.0)))
    np.testing.assert_allclose(add(base, layer, ref, 1.0, skel).weights[0, :3], REST[1] + keys[1] - keys[0])
