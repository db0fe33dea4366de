"""The compiled crowd kernel agrees with the numpy reference, on every interpolation, for two
clips cross-faded and for K clips mixed at per-instance weights."""

import numpy as np
import pytest

from tests.conftest import shared_model
from viewer import resources
from viewer.anim import quat
from viewer.anim.crowd import CrowdPipeline, PackedClip
from viewer.anim.procedural import shake_modifiers
from viewer.io import load
from viewer.io.gltf_writer import GltfWriter

pytest.importorskip("numba", reason="numba is not installed: only the numpy reference runs")


def mixed_interpolation_model(path):
    """Three joints in a chain; clip 'a' keys them STEP / LINEAR / CUBICSPLINE with uneven times."""
    w = GltfWriter()
    j2 = w.node("c", translation=[0.0, 0.5, 0.0])
    j1 = w.node("b", translation=[0.0, 0.5, 0.0], children=[j2])
    j0 = w.node("a", children=[j1])
    pos = np.array([[0, 0, 0], [0.1, 0.5, 0], [0, 1.0, 0.1]], np.float32)
    joints = np.array([[0, 0, 0, 0], [1, 2, 0, 0], [2, 0, 0, 0]], np.uint16)
    weights = np.array([[1, 0, 0, 0], [0.6, 0.4, 0, 0], [1, 0, 0, 0]], np.float32)
    mesh = w.mesh([{"attributes": {"POSITION": w.accessor(pos, min_max=True), "JOINTS_0": w.accessor(joints),
                                   "WEIGHTS_0": w.accessor(weights)}}])
    ibm = np.tile(np.eye(4), (3, 1, 1))
    ibm[1, 1, 3], ibm[2, 1, 3] = -0.5, -1.0
    skin = w.skin([j0, j1, j2], ibm)
    w.scene([j0, w.node("m", mesh=mesh, skin=skin)])
    rng = np.random.default_rng(4)
    t = np.array([0.0, 0.3, 0.35, 1.0, 1.9])
    rots = quat.normalize(rng.normal(size=(5, 4)))
    tangents_in, tangents_out = rng.normal(size=(2, 5, 1, 4)) * 0.3
    cubic = np.concatenate([tangents_in, rots[:, None], tangents_out], axis=1).reshape(15, 4)
    w.animation("a", [
        (j0, "translation", t, rng.normal(size=(5, 3)) * 0.1, "STEP"),
        (j1, "rotation", t, rots, "LINEAR"),
        (j2, "rotation", t, cubic, "CUBICSPLINE"),
        (j2, "scale", t[:3], 1 + rng.uniform(-0.2, 0.2, size=(3, 3)), "LINEAR"),
        (j1, "translation", [0.7], [[0.0, 0.6, 0.0]], "LINEAR"),  # a single key
    ])
    w.animation("b", [(j1, "rotation", np.linspace(0, 1, 11), quat.normalize(rng.normal(size=(11, 4))),
                       "LINEAR")])
    w.save_glb(path)
    return load(path)


# The kernel computes in float32 lanes (the reference in float64): each joint level rounds a few
# products and sums to float32, so the palettes agree within some dozen float32 epsilons of their
# magnitude (2e-6 for these unit-sized characters: 17 eps).
F32_TOL = 2e-6


def compare(model, clip_a, clip_b, n=257, attenuation=0.3, interp="auto"):
    sk, skin = model.skeleton, model.skins[0]
    mods = shake_modifiers(sk, None, attenuation)
    args = (sk, skin, clip_a, clip_b, mods, (0.3, 1.0, -0.2), (0.05, 0.1, -0.08), 0.017)
    fast = CrowdPipeline(*args, backend="numba", interp=interp)
    ref = CrowdPipeline(*args, backend="numpy", interp=interp)
    assert fast.backend == "numba" and ref.backend == "numpy"
    rng = np.random.default_rng(0)
    span = max(clip_a.duration, clip_b.duration) + 0.5
    ta, tb = rng.uniform(-0.2, span, n), rng.uniform(-0.2, span, n)
    ta[:3] = [clip_a.start, clip_a.duration, 0.3][:n]  # exactly on keys and at the ends
    w = rng.uniform(0, 1, n)
    w[:2] = [0.0, 1.0][:n]
    f = rng.uniform(-0.4, 0.4, n)
    got, want = fast.evaluate(ta, tb, w, f), ref.evaluate(ta, tb, w, f)
    assert got.dtype == np.float32 and got.shape == want.shape
    np.testing.assert_allclose(got, want, atol=F32_TOL)


@pytest.mark.parametrize("interp", ["auto", "nearest", "linear", "cubic"])
def test_every_interpolation_matches_the_reference(tmp_path, interp):
    model = mixed_interpolation_model(tmp_path / "mixed.glb")
    compare(model, model.clip("a"), model.clip("b"), interp=interp)
    compare(model, model.clip("b"), model.clip("a"), attenuation=-0.4, interp=interp)


@pytest.mark.parametrize("interp", ["auto", "cubic"])
def test_bundled_character_matches_the_reference(interp):
    model = load(resources.bundled_character())
    compare(model, model.clip("walk"), model.clip("ride"), interp=interp)


def test_cesiumman_matches_the_reference():
    model = load(shared_model("gltf/khronos/CesiumMan.glb"))
    compare(model, model.clips[0], model.clips[0])


def test_packing_shares_timelines_and_detects_even_keys():
    model = load(resources.bundled_character())
    packed = PackedClip.pack(model.clip("walk"), model.skeleton.joint_count)
    assert len(packed.lstart) == 1  # every channel keyed at the same 30 fps times
    assert packed.lstep[0] == pytest.approx(1 / 30)


def test_results_are_bitwise_the_same_for_any_thread_count():
    """Instances split over 1 or all threads (and into different ranges) give identical bits."""
    import numba

    model = load(resources.bundled_character())
    sk, skin = model.skeleton, model.skins[0]
    mods = shake_modifiers(sk, None, 0.3)
    args = (sk, skin, model.clip("walk"), model.clip("ride"), mods, (0.3, 1.0, -0.2), (0.05, 0.1, -0.08), 0.017)
    rng = np.random.default_rng(1)
    n = 301
    ta, tb, w, f = rng.uniform(0, 2, n), rng.uniform(0, 2, n), rng.uniform(0, 1, n), rng.uniform(-0.4, 0.4, n)
    results = []
    limit = numba.config.NUMBA_NUM_THREADS
    for threads in sorted({1, min(2, limit), limit}):
        pipe = CrowdPipeline(*args, backend="numba", threads=threads)
        assert pipe.kernel.threads == threads
        results.append(pipe.evaluate(ta, tb, w, f))
        results.append(pipe.evaluate(ta[:97], tb[:97], w[:97], f[:97]))  # other range boundaries
    for got in results[2::2]:
        assert np.array_equal(got, results[0])
    for got in results[1::2]:
        assert np.array_equal(got, results[0][:97])
    np.testing.assert_allclose(results[0], CrowdPipeline(*args, backend="numpy").evaluate(ta, tb, w, f), atol=2e-6)


def test_thread_count_is_checked():
    import numba

    model = load(resources.bundled_character())
    sk, skin = model.skeleton, model.skins[0]
    clip = model.clip("walk")
    with pytest.raises(ValueError, match="threads must be 1 to"):
        CrowdPipeline(sk, skin, clip, clip, np.zeros(sk.joint_count), (0, 0, 0), (0, 0, 0), 1.0,
                      backend="numba", threads=numba.config.NUMBA_NUM_THREADS + 1)


def test_out_and_inputs_are_checked_before_the_unchecked_kernel_writes():
    model = load(resources.bundled_character())
    sk, skin = model.skeleton, model.skins[0]
    clip = model.clip("walk")
    pipe = CrowdPipeline(sk, skin, clip, clip, shake_modifiers(sk, None, 0.3), (0.3, 1.0, -0.2), (0.05, 0.1, -0.08),
                         0.017, backend="numba")
    t = np.linspace(0, 1, 16)
    k = len(skin.joints)
    with pytest.raises(ValueError, match="shape"):
        pipe.evaluate(t, t, t, t, np.zeros((8, k, 4, 4), np.float32))  # too small: would be written past
    with pytest.raises(ValueError, match="one value per instance"):
        pipe.evaluate(t, t[:1], t[:1], t[:1])
    out = np.zeros((16, k, 4, 4), np.float32)
    assert pipe.evaluate(t, t, t, t, out) is out


def k_clip_pipelines(model, clips, interp="auto"):
    sk, skin = model.skeleton, model.skins[0]
    args = (sk, skin, clips, shake_modifiers(sk, None, 0.3), (0.3, 1.0, -0.2), (0.05, 0.1, -0.08), 0.017)
    return CrowdPipeline.mixing(*args, backend="numba", interp=interp), CrowdPipeline.mixing(*args, backend="numpy",
                                                                                              interp=interp)


def test_k_clips_mixed_at_per_instance_weights_match_the_reference(tmp_path):
    """Three and four clip slots (one clip in two of them), weights summing to 1, below 1 (the rest
    pose fills the remainder, as blending.mix) and above 1, zero weights, and an all-zero row."""
    model = load(resources.bundled_character())
    walk, ride, wave = model.clip("walk"), model.clip("ride"), model.clip("wave")
    rng = np.random.default_rng(3)
    for clips in ([walk, ride, wave], [wave, walk, walk, ride]):
        fast, ref = k_clip_pipelines(model, clips)
        n, k = 77, len(clips)
        times = rng.uniform(-0.2, 3.0, (n, k))
        weights = rng.dirichlet(np.ones(k), n)
        weights[10:20] *= 0.6  # below 1: part rest pose
        weights[20:25] *= 1.7  # above 1: normalised
        weights[25:30, 1:] = 0.0  # one clip alone
        weights[30] = 0.0  # the rest pose
        shake = rng.uniform(-0.4, 0.4, n)
        got, want = fast.mix(times, weights, shake), ref.mix(times, weights, shake)
        assert got.dtype == np.float32 and got.shape == (n, len(model.skins[0].joints), 4, 4)
        np.testing.assert_allclose(got, want, atol=F32_TOL)
        frame = fast.prepare(n)  # the prepared call: the same kernel on its own arrays
        frame.times[:], frame.weights[:], frame.shake[:] = times, weights, shake
        assert np.array_equal(frame(), got) and frame() is frame.out


def test_the_two_clip_form_is_the_k_clip_mix_with_weights_1_minus_w_and_w():
    model = load(resources.bundled_character())
    sk, skin = model.skeleton, model.skins[0]
    walk, ride = model.clip("walk"), model.clip("ride")
    args = (sk, skin, shake_modifiers(sk, None, 0.3), (0.3, 1.0, -0.2), (0.05, 0.1, -0.08), 0.017)
    two = CrowdPipeline(sk, skin, walk, ride, *args[2:], backend="numba")
    mixing = CrowdPipeline.mixing(sk, skin, [walk, ride], *args[2:], backend="numba")
    rng = np.random.default_rng(5)
    ta, tb, w, f = rng.uniform(0, 2, 40), rng.uniform(0, 2, 40), rng.uniform(0, 1, 40), rng.uniform(-0.3, 0.3, 40)
    want = mixing.mix(np.stack([ta, tb], 1), np.stack([1 - w, w], 1), f)
    assert np.array_equal(two.evaluate(ta, tb, w, f), want)
    one = CrowdPipeline.mixing(sk, skin, [walk], *args[2:], backend="numba")
    ref = CrowdPipeline.mixing(sk, skin, [walk], *args[2:], backend="numpy")
    np.testing.assert_allclose(one.mix(ta[:, None], np.ones((40, 1)), f), ref.mix(ta[:, None], np.ones((40, 1)), f),
                               atol=F32_TOL)
    with pytest.raises(ValueError, match="two-clip form"):
        one.evaluate(ta, ta, w, f)
    with pytest.raises(ValueError, match=r"\(40, 2\)"):
        mixing.mix(np.zeros((40, 3)), np.zeros((40, 2)), f)


def test_a_deep_skeleton_stays_within_float32_of_the_reference():
    """Xbot: 67 joints in chains over 10 deep, palettes of up to about 100 units: the bound scales."""
    model = load(shared_model("gltf/threejs/Xbot.glb"))
    clips = model.clips[:3]
    fast, ref = k_clip_pipelines(model, clips)
    rng = np.random.default_rng(7)
    times, weights = rng.uniform(0, 2, (33, 3)), rng.dirichlet(np.ones(3), 33)
    shake = rng.uniform(-0.3, 0.3, 33)
    want = ref.mix(times, weights, shake)
    np.testing.assert_allclose(fast.mix(times, weights, shake), want, atol=F32_TOL * max(1.0, np.abs(want).max()))


@pytest.mark.parametrize("n", [1, 2])
def test_one_or_two_characters_take_their_own_path_and_match_the_reference(tmp_path, n):
    """crowd_one (a character at a time, vectorised over its joints): every interpolation, K clips."""
    model = mixed_interpolation_model(tmp_path / "mixed.glb")
    for interp in ("auto", "nearest", "cubic"):
        fast, ref = k_clip_pipelines(model, [model.clip("a"), model.clip("b")], interp)
        rng = np.random.default_rng(11)
        times = rng.uniform(-0.2, 2.4, (40, 2))
        times[:4, 0] = [0.0, 0.3, 1.9, 0.35]  # on keys and at the ends
        weights, shake = rng.uniform(0, 1, (40, 2)), rng.uniform(-0.4, 0.4, 40)
        want = ref.mix(times, weights, shake)
        for i in range(0, 40, n):
            np.testing.assert_allclose(fast.mix(times[i:i + n], weights[i:i + n], shake[i:i + n]), want[i:i + n],
                                       atol=F32_TOL)
    bundled = load(resources.bundled_character())
    fast, ref = k_clip_pipelines(bundled, [bundled.clip("walk"), bundled.clip("ride"), bundled.clip("wave")])
    rng = np.random.default_rng(n)
    times, weights, shake = rng.uniform(0, 2, (n, 3)), rng.uniform(0, 0.6, (n, 3)), rng.uniform(-0.4, 0.4, n)
    np.testing.assert_allclose(fast.mix(times, weights, shake), ref.mix(times, weights, shake), atol=F32_TOL)


def test_a_clip_without_tracks_is_the_rest_pose_in_its_slot():
    """A slot whose clip animates nothing reads the rest pose (a pose clip of a model with no keys)."""
    from viewer.anim.clip import Clip

    model = load(resources.bundled_character())
    still = Clip("still", 0.0, ())
    for n in (1, 20):  # crowd_one and the block path
        fast, ref = k_clip_pipelines(model, [still, model.clip("walk")])
        rng = np.random.default_rng(n)
        times, weights, shake = rng.uniform(0, 2, (n, 2)), rng.uniform(0, 1, (n, 2)), rng.uniform(-0.4, 0.4, n)
        np.testing.assert_allclose(fast.mix(times, weights, shake), ref.mix(times, weights, shake), atol=F32_TOL)
