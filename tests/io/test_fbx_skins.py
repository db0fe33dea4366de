"""FBX skin clusters (viewer/io/fbx_skins.py): up to eight influences kept as glTF's JOINTS_0 / 1 are,
more reduced to the eight largest by reader_common.InfluenceStats, with its warning and counts."""

import numpy as np

from tests.io.fbx_ascii import fbx74_skinned_triangle
from viewer.io import load


def skinned(tmp_path, influences, bones):
    path = tmp_path / "skin.fbx"
    path.write_text(fbx74_skinned_triangle(influences, bones))
    return load(path)


def bone_weights(model, prim, vertex):
    """{bone name: weight} of one vertex of the primitive."""
    skin = model.skins[model.meshes[0].skin]
    names = model.skeleton.names
    return {names[skin.joints[j]]: float(w) for j, w in zip(prim.joints[vertex], prim.weights[vertex], strict=True)
            if w > 0}


def test_six_influences_are_kept_as_eight_slots(tmp_path):
    six = [(b, 1 / 6) for b in range(6)]
    model = skinned(tmp_path, [six, [(0, 1.0)], [(1, 0.5), (2, 0.5)]], bones=6)
    prim = model.meshes[0].primitives[0]
    assert prim.influences == 8 and not model.warnings
    assert model.source["max_influences"] == 6 and model.source["reduced_vertices"] == 0
    many = [v for v in range(3) if len(bone_weights(model, prim, v)) == 6]
    (v,) = many
    np.testing.assert_allclose(sorted(bone_weights(model, prim, v).values()), [1 / 6] * 6, atol=1e-6)


def test_four_or_fewer_keep_the_four_slot_layout(tmp_path):
    model = skinned(tmp_path, [[(0, 0.25), (1, 0.25), (2, 0.25), (3, 0.25)], [(0, 1.0)], [(1, 1.0)]], bones=4)
    assert model.meshes[0].primitives[0].influences == 4 and not model.warnings


def test_ten_influences_keep_the_eight_largest_renormalised(tmp_path):
    ten = [(b, (b + 1) / 55) for b in range(10)]  # weights 1..10 / 55
    model = skinned(tmp_path, [ten, [(0, 1.0)], [(1, 1.0)]], bones=10)
    prim = model.meshes[0].primitives[0]
    (v,) = [v for v in range(3) if len(bone_weights(model, prim, v)) > 1]
    kept = bone_weights(model, prim, v)
    assert sorted(kept) == sorted(f"b{b}" for b in range(2, 10))  # the two lightest dropped
    assert abs(sum(kept.values()) - 1) < 1e-6
    np.testing.assert_allclose(kept["b9"], 10 / 52, atol=1e-6)
    assert model.source["reduced_vertices"] == 1 and model.source["max_influences"] == 10
    assert "1 vertices had more than 8 influences; kept the 8 largest, renormalised" in model.warnings


def test_an_unweighted_vertex_follows_its_mesh_s_node(tmp_path):
    model = skinned(tmp_path, [[(0, 1.0)], [(0, 1.0)], []], bones=1)
    assert model.source["unweighted_vertices"] == 1
    assert "1 skinned vertices had no weight; bound to their mesh's node" in model.warnings
    skin = model.skins[0]
    assert model.skeleton.names[skin.joints[-1]] == "Tri"
