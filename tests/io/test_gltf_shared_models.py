"""The reader and the pose on real third-party files from ../shared/models/gltf."""

import numpy as np
import pytest

from tests.conftest import run_cli, shared_gltf_files, shared_model
from tests.gltf_reference import Reference
from viewer.cli.pose import pose_arrays
from viewer.io import load

ALL = shared_gltf_files()
SKINNED = ["khronos/RiggedSimple.glb", "khronos/RiggedFigure.glb", "khronos/CesiumMan.glb",
           "khronos/SimpleSkin.gltf", "misc/gltf_simple_skin_step.gltf"] + [
    f"asset-generator/Animation_Skin/Animation_Skin_{i:02d}.gltf" for i in range(10)]


@pytest.mark.skipif(not ALL, reason="../shared/models/gltf is absent")
@pytest.mark.parametrize("path", ALL, ids=lambda p: p.name)
def test_info_succeeds_on_every_shared_model(path):
    r = run_cli("info", path, "--json")
    assert r.returncode == 0, r.stderr
    assert '"clips"' in r.stdout


@pytest.mark.parametrize("rel", SKINNED)
def test_pose_matches_an_independent_implementation(rel):
    path = shared_model(f"gltf/{rel}")
    model = load(path)
    ref = Reference(path)
    anim_count = len(ref.j.get("animations", []))
    cases = [(None, 0.0)] + [(0, t) for t in (0.0, 0.37, 1.0, 1.61, 99.0)] * (anim_count > 0)
    for anim, t in cases:
        ours = pose_arrays(model, model.clips[anim] if anim is not None else None, t)["positions"]
        theirs = ref.skinned_positions(anim, t)
        diag = np.linalg.norm(theirs.max(0) - theirs.min(0))
        assert ours.shape == theirs.shape
        err = np.abs(ours - theirs).max()
        assert err <= 1e-4 * diag, f"clip {anim} t={t}: max error {err} (diag {diag})"


def test_node_world_matches_reference_for_node_animation():
    path = shared_model("gltf/khronos/BoxAnimated.glb")
    model = load(path)
    ref = Reference(path)
    for t in (0.0, 0.9, 2.5, 3.7):
        nw = pose_arrays(model, model.clips[0], t)["node_world"]
        for i in range(len(ref.nodes)):
            np.testing.assert_allclose(nw[i], ref.world(i, ref.sample(0, t)), atol=1e-6)


def test_skinned_node_transform_is_ignored():
    # 02 is 00 plus a transform on the skinned node and on its parent: same skinned result.
    base = load(shared_model("gltf/asset-generator/Animation_Skin/Animation_Skin_00.gltf"))
    moved = load(shared_model("gltf/asset-generator/Animation_Skin/Animation_Skin_02.gltf"))
    mesh_node = moved.meshes[0].node
    assert not np.allclose(moved.skeleton.rest_translation[mesh_node], 0) or \
        not np.allclose(moved.skeleton.rest_rotation[mesh_node], [0, 0, 0, 1])
    a = pose_arrays(base, None, 0.0)["positions"]
    b = pose_arrays(moved, None, 0.0)["positions"]
    np.testing.assert_allclose(a, b, atol=1e-6)


def _keys(ref, anim=0, channel=0):
    smp = ref.j["animations"][anim]["samplers"][ref.j["animations"][anim]["channels"][channel]["sampler"]]
    return ref.accessor(smp["input"])[:, 0], ref.accessor(smp["output"])


def test_step_values_by_hand():
    path = shared_model("gltf/asset-generator/Animation_Node/Animation_Node_03.gltf")
    model = load(path)
    times, vals = _keys(Reference(path))
    for t, k in ((times[0], 0), ((times[0] + times[1]) / 2, 0), (times[1], 1),
                 (times[2] - 1e-3, 1), (times[-1] + 1, len(times) - 1)):
        got = pose_arrays(model, model.clips[0], t)["node_world"][0]
        path_name = model.clips[0].tracks[0].path
        assert model.clips[0].tracks[0].interpolation == "STEP"
        if path_name == "translation":
            np.testing.assert_allclose(got[:3, 3], vals[k], atol=1e-6)
        else:
            from viewer.anim.quat import to_matrix
            np.testing.assert_allclose(got[:3, :3], to_matrix(vals[k] / np.linalg.norm(vals[k])),
                                       atol=1e-6)


def _hermite_by_hand(times, vals, t):
    k = int(np.searchsorted(times, t, side="right") - 1)
    k = min(max(k, 0), len(times) - 2)
    dt = times[k + 1] - times[k]
    u = (t - times[k]) / dt
    p0, m0 = vals[3 * k + 1], vals[3 * k + 2] * dt
    p1, m1 = vals[3 * k + 4], vals[3 * k + 3] * dt
    return ((2 * u**3 - 3 * u**2 + 1) * p0 + (u**3 - 2 * u**2 + u) * m0
            + (-2 * u**3 + 3 * u**2) * p1 + (u**3 - u**2) * m1)


@pytest.mark.parametrize("number", ["04", "05"])
def test_cubicspline_values_by_hand(number):
    path = shared_model(f"gltf/asset-generator/Animation_Node/Animation_Node_{number}.gltf")
    model = load(path)
    times, vals = _keys(Reference(path))
    for t in (0.1, 0.5, 1.3, times[1], times[-1] - 0.05):
        expected = _hermite_by_hand(times, vals, t)
        arrays = pose_arrays(model, model.clips[0], t)
        node = int(np.flatnonzero(model.skeleton.source_index == 0)[0])
        if number == "04":  # translation
            np.testing.assert_allclose(arrays["node_world"][0][:3, 3], expected, atol=1e-6)
        else:  # rotation, normalised after the cubic
            from viewer.anim.sampling import sample

            q = sample(model.clips[0], model.skeleton, [t]).rotation[0, node]
            np.testing.assert_allclose(q, expected / np.linalg.norm(expected), atol=1e-6)


def test_cesiumman_weights_are_renormalised_to_one():
    model = load(shared_model("gltf/khronos/CesiumMan.glb"))
    prim = model.meshes[0].primitives[0]
    np.testing.assert_allclose(prim.weights.sum(axis=1), 1.0, atol=1e-6)
    assert np.all(np.diff(prim.weights, axis=1) <= 0)  # largest first
    assert model.materials[0].base_color_texture is not None  # the embedded JPEG
    assert model.materials[0].base_color_texture.shape[2] == 4


def test_joints_outside_the_scene_and_no_inverse_bind_matrices():
    m3 = load(shared_model("gltf/asset-generator/Animation_Skin/Animation_Skin_03.gltf"))
    m4 = load(shared_model("gltf/asset-generator/Animation_Skin/Animation_Skin_04.gltf"))
    assert m3.meshes[0].in_scene
    np.testing.assert_array_equal(m4.skins[0].inverse_bind, np.tile(np.eye(4), (2, 1, 1)))


def test_two_skins_share_one_skeleton():
    m = load(shared_model("gltf/asset-generator/Animation_Skin/Animation_Skin_06.gltf"))
    assert len(m.skins) == 2
    assert {m.meshes[0].skin, m.meshes[1].skin} == {0, 1}


def test_morph_weights_channels_are_kept():
    m = load(shared_model("gltf/khronos/AnimatedMorphCube/AnimatedMorphCube.gltf"))
    assert m.clips[0].morph_channels and m.clips[0].duration > 0


def test_pose_npz_from_the_cli(tmp_path):
    path = shared_model("gltf/khronos/CesiumMan.glb")
    out = tmp_path / "p.npz"
    r = run_cli("pose", path, "--clip", "0", "--time", "0.5", "--out", out)
    assert r.returncode == 0, r.stderr
    d = np.load(out)
    j = len(d["joint_names"])
    assert j == 19
    assert d["local_translation"].shape == (j, 3) and d["local_rotation"].shape == (j, 4)
    assert d["world"].shape == (j, 4, 4) and d["palette"].shape == (j, 4, 4)
    assert d["node_world"].shape == (22, 4, 4)
    assert d["positions"].dtype == np.float32 and d["positions"].shape == (3273, 3)
    assert d["counts"].tolist() == [3273]
    np.testing.assert_allclose(np.linalg.norm(d["normals"], axis=1), 1.0, atol=1e-5)
    assert np.all(d["parents"] < np.arange(j))
