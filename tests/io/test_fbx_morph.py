"""FBX blend shapes as morph targets, as glTF's are (viewer/io/fbx_morph.py): on the mesh, their
rest weights in the skeleton's MorphLayout, animated DeformPercent as the clip's weights channel,
and what `viewer info` and `viewer pose` make of them."""

import numpy as np
import pytest

from tests.io.fbx_ascii import fbx74_blend_shape
from viewer.anim.morph import morph_primitive
from viewer.cli import main
from viewer.io import load


def lift_model(tmp_path, name="morph.fbx", **kw):
    path = tmp_path / name
    path.write_text(fbx74_blend_shape(**kw))
    return path, load(path)


def test_blend_shapes_are_morph_targets_with_their_animated_weights(tmp_path):
    # moved from test_fbx_transforms.py, where the shape was kept in source["blend_shapes"]
    _, model = lift_model(tmp_path, percent_times=(0.0, 1.0, 2.0), percents=(0.0, 100.0, 25.0))
    (mesh,) = model.meshes
    assert mesh.target_names == ("Lift",)
    (prim,) = mesh.primitives
    lifted = np.flatnonzero(np.abs(prim.targets.positions[0]).max(axis=1) > 0)
    assert len(lifted) == 1  # the file's vertex 2, (0, 1, 0)
    np.testing.assert_allclose(prim.positions[lifted[0]], [0, 1, 0], atol=1e-9)
    np.testing.assert_allclose(prim.targets.positions[0, lifted[0]], [0, 0, 1], atol=1e-6)
    (clip,) = model.clips
    (weights,) = clip.morph_channels
    assert weights.target == mesh.node and clip.duration == pytest.approx(2.0)
    np.testing.assert_allclose(weights.times, [0, 1, 2])  # a linear curve: no keys added between
    np.testing.assert_allclose(weights.values, [[0.0], [1.0], [0.25]], atol=1e-9)


def test_the_rest_weight_is_the_channel_s_deform_percent(tmp_path):
    _, model = lift_model(tmp_path, percent_times=(), percents=(), rest_percent=40.0)
    assert model.clips == [] and model.skeleton.morph.size == 1
    assert model.skeleton.morph.rest[0] == pytest.approx(0.4)  # percent -> weight
    prim = model.meshes[0].primitives[0]
    pos, _ = morph_primitive(prim, model.skeleton.morph.rest)
    assert np.isclose(pos[:, 2], 0.4).sum() == 1


def test_offsets_are_converted_to_metres(tmp_path):
    _, model = lift_model(tmp_path, percent_times=(), percents=(), unit_cm=1.0)  # a centimetre file
    prim = model.meshes[0].primitives[0]
    assert np.abs(prim.targets.positions).max() == pytest.approx(0.01, rel=1e-6)
    assert np.abs(prim.positions).max() == pytest.approx(0.01, rel=1e-6)


def test_info_lists_the_targets_and_pose_writes_their_weights(tmp_path, capsys):
    path, _ = lift_model(tmp_path, percent_times=(0.0, 1.0, 2.0), percents=(0.0, 100.0, 25.0), rest_percent=40.0)
    assert main(["info", str(path)]) == 0
    assert "1 morph targets (default weights): 'Lift' 0.4" in capsys.readouterr().out
    out = tmp_path / "pose.npz"
    assert main(["pose", str(path), "--time", "1.5", "--out", str(out)]) == 0
    pose = np.load(out)
    assert pose["morph_meshes"].tolist() == ["Tri"] and list(pose["morph_counts"]) == [1]
    np.testing.assert_allclose(pose["morph_weights"], [0.625], atol=1e-6)  # halfway from 100 % to 25 %
    assert main(["pose", str(path), "--time", "1.5", "--morph", "Tri:Lift=0", "--out", str(out)]) == 0
    np.testing.assert_allclose(np.load(out)["morph_weights"], [0.0])
