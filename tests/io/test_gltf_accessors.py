"""Accessor decoding on hand-made buffers: strides, component types, normalized, sparse."""

import numpy as np
import pygltflib as g
import pytest

from tests.io.synthetic import two_joint_skin
from viewer.errors import ModelError
from viewer.io import load
from viewer.io.gltf_accessors import AccessorReader
from viewer.io.gltf_document import read_document
from viewer.io.gltf_writer import GltfWriter


def reader_for(w: GltfWriter, tmp_path) -> AccessorReader:
    p = tmp_path / "a.glb"
    w.save_glb(p)
    return AccessorReader(read_document(p))


def test_interleaved_byte_stride(tmp_path):
    w = GltfWriter()
    # 3 vertices of (position vec3 f32, uv vec2 f32) interleaved: stride 20
    data = np.arange(15, dtype=np.float32).reshape(3, 5)
    view = w.buffer_view(data.tobytes(), stride=20)
    w.doc.accessors += [g.Accessor(bufferView=view, byteOffset=0, componentType=g.FLOAT, count=3,
                                   type=g.VEC3),
                        g.Accessor(bufferView=view, byteOffset=12, componentType=g.FLOAT, count=3,
                                   type=g.VEC2)]
    r = reader_for(w, tmp_path)
    np.testing.assert_array_equal(r.read(0), data[:, :3])
    np.testing.assert_array_equal(r.read(1), data[:, 3:])


@pytest.mark.parametrize("dtype,raw,expected", [
    (np.uint8, [0, 255, 128], [0.0, 1.0, 128 / 255]),
    (np.uint16, [0, 65535, 32768], [0.0, 1.0, 32768 / 65535]),
    (np.int8, [-128, 127, -127], [-1.0, 1.0, -1.0]),
    (np.int16, [-32768, 32767, 16384], [-1.0, 1.0, 16384 / 32767]),
])
def test_normalized_integers(tmp_path, dtype, raw, expected):
    w = GltfWriter()
    w.accessor(np.array(raw, dtype).reshape(3, 1).repeat(2, axis=1), normalized=True)
    got = reader_for(w, tmp_path).read(0)
    assert got.dtype == np.float32
    np.testing.assert_allclose(got[:, 0], expected, rtol=1e-6)


def test_plain_integers_stay_integers(tmp_path):
    w = GltfWriter()
    w.accessor(np.array([[1, 2, 3, 4]], np.uint8))
    got = reader_for(w, tmp_path).read(0, as_float=False)
    assert got.dtype == np.uint8 and got.tolist() == [[1, 2, 3, 4]]


def test_sparse_accessor_with_and_without_base(tmp_path):
    w = GltfWriter()
    base = np.arange(12, dtype=np.float32).reshape(4, 3)
    view = w.buffer_view(base.tobytes())
    iv = w.buffer_view(np.array([1, 3], np.uint16).tobytes())
    vv = w.buffer_view(np.array([[9, 9, 9], [7, 7, 7]], np.float32).tobytes())
    sparse = g.Sparse(count=2, indices=g.AccessorSparseIndices(bufferView=iv, componentType=g.UNSIGNED_SHORT),
                      values=g.AccessorSparseValues(bufferView=vv))
    w.doc.accessors += [g.Accessor(bufferView=view, componentType=g.FLOAT, count=4, type=g.VEC3,
                                   sparse=sparse),
                        g.Accessor(componentType=g.FLOAT, count=4, type=g.VEC3, sparse=sparse)]
    r = reader_for(w, tmp_path)
    np.testing.assert_array_equal(r.read(0), [[0, 1, 2], [9, 9, 9], [6, 7, 8], [7, 7, 7]])
    np.testing.assert_array_equal(r.read(1), [[0, 0, 0], [9, 9, 9], [0, 0, 0], [7, 7, 7]])


def test_mat4_is_read_column_major(tmp_path):
    w = GltfWriter()
    m = np.eye(4)
    m[:3, 3] = [1, 2, 3]
    w.accessor(np.array([m], np.float32), matrix=True)
    np.testing.assert_array_equal(reader_for(w, tmp_path).read(0)[0], m)


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_u8_and_u16_joints(tmp_path, dtype):
    p = tmp_path / "s.glb"
    two_joint_skin(dtype).save_glb(p)
    prim = load(p).meshes[0].primitives[0]
    assert prim.joints.dtype == np.uint16
    assert prim.joints[2].tolist()[:2] in ([0, 1], [1, 0])


def _extra_influences(base, sets):
    """Add JOINTS_n / WEIGHTS_n (n = 1, 2, ...) to the mesh; each set gives every vertex 4 more."""
    attrs = base.doc.meshes[0].primitives[0].attributes
    for n, (j, w) in enumerate(sets, start=1):
        setattr(attrs, f"JOINTS_{n}", base.accessor(np.tile(np.array([j], np.uint16), (6, 1))))
        setattr(attrs, f"WEIGHTS_{n}", base.accessor(np.tile(np.array([w], np.float32), (6, 1))))


def test_up_to_eight_influences_are_kept_exactly(tmp_path):
    # JOINTS_1/WEIGHTS_1 with up to four more influences on every vertex: eight slots, nothing dropped
    base = two_joint_skin()
    _extra_influences(base, [([1, 0, 1, 0], [0.4, 0.2, 0.1, 0.05])])
    p = tmp_path / "eight.glb"
    base.save_glb(p)
    model = load(p)
    prim = model.meshes[0].primitives[0]
    assert prim.influences == 8 and prim.weights.shape == (6, 8)
    np.testing.assert_allclose(prim.weights.sum(1), 1.0, atol=1e-6)
    assert model.source["max_influences"] == 6
    assert model.source["reduced_vertices"] == 0
    # vertex 0: weights 1, .4, .2, .1, .05 -> all kept, renormalised (sum 1.75)
    np.testing.assert_allclose(prim.weights[0], np.array([1, 0.4, 0.2, 0.1, 0.05, 0, 0, 0]) / 1.75, rtol=1e-6)
    assert not any("influences" in m for m in model.warnings)


def test_more_than_eight_influences_keep_the_eight_largest(tmp_path):
    base = two_joint_skin()
    _extra_influences(base, [([1, 0, 1, 0], [0.4, 0.2, 0.1, 0.05]), ([1, 0, 1, 0], [0.04, 0.03, 0.02, 0.01])])
    p = tmp_path / "twelve.glb"
    base.save_glb(p)
    model = load(p)
    prim = model.meshes[0].primitives[0]
    assert prim.weights.shape == (6, 8)
    assert model.source["reduced_vertices"] == 6  # every vertex had 9 or 10 non-zero weights
    kept = np.array([1, 0.4, 0.2, 0.1, 0.05, 0.04, 0.03, 0.02])
    np.testing.assert_allclose(prim.weights[0], kept / kept.sum(), rtol=1e-6)
    assert any("more than 8 influences" in m for m in model.warnings)


def test_four_influences_keep_four_slots(tmp_path):
    p = tmp_path / "four.glb"
    two_joint_skin().save_glb(p)
    assert load(p).meshes[0].primitives[0].influences == 4


def test_weights_not_summing_to_one_are_renormalised(tmp_path):
    w = two_joint_skin()
    # scale the WEIGHTS_0 data in the blob by 0.5
    acc = w.doc.accessors[w.doc.meshes[0].primitives[0].attributes.WEIGHTS_0]
    view = w.doc.bufferViews[acc.bufferView]
    arr = np.frombuffer(bytes(w.blob[view.byteOffset:view.byteOffset + view.byteLength]), np.float32) * 0.5
    w.blob[view.byteOffset:view.byteOffset + view.byteLength] = arr.astype(np.float32).tobytes()
    p = tmp_path / "half.glb"
    w.save_glb(p)
    model = load(p)
    np.testing.assert_allclose(model.meshes[0].primitives[0].weights.sum(1), 1.0, atol=1e-6)
    assert model.source["renormalized_vertices"] == 6
    assert any("renormalised" in m for m in model.warnings)


def test_external_bin_and_data_uri_give_the_same_model(tmp_path):
    w = two_joint_skin()
    w.save_gltf(tmp_path / "ext.gltf", embed=False)
    w2 = two_joint_skin()
    w2.save_gltf(tmp_path / "emb.gltf", embed=True)
    a, b = load(tmp_path / "ext.gltf"), load(tmp_path / "emb.gltf")
    np.testing.assert_array_equal(a.meshes[0].primitives[0].positions, b.meshes[0].primitives[0].positions)


def test_triangle_strip_and_fan_become_lists(tmp_path):
    w = GltfWriter()
    pos = w.accessor(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32), min_max=True)
    mesh = w.mesh([{"attributes": {"POSITION": pos}, "mode": 5},
                   {"attributes": {"POSITION": pos}, "mode": 6},
                   {"attributes": {"POSITION": pos}, "mode": 1}])
    w.scene([w.node(mesh=mesh)])
    w.save_glb(tmp_path / "m.glb")
    model = load(tmp_path / "m.glb")
    strip, fan = model.meshes[0].primitives
    assert strip.indices.tolist() == [0, 1, 2, 1, 3, 2]  # spec: odd triangles (i, i+2, i+1)
    assert fan.indices.tolist() == [0, 1, 2, 0, 2, 3]
    assert any("LINES" in m for m in model.warnings)
    np.testing.assert_allclose(strip.normals, [[0, 0, 1]] * 4, atol=1e-6)  # computed, smooth


def test_matrix_node_and_rest_pose(tmp_path):
    w = GltfWriter()
    m = np.eye(4)
    m[:3, 3] = [1, 2, 3]
    w.scene([w.node("m", matrix=m.T.reshape(-1).tolist())])
    w.save_glb(tmp_path / "n.glb")
    np.testing.assert_allclose(load(tmp_path / "n.glb").skeleton.rest_translation[0], [1, 2, 3])


def test_sheared_matrix_is_kept_exactly(tmp_path):
    w = GltfWriter()
    m = np.eye(4)
    m[0, 1] = 0.5  # shear
    w.scene([w.node("s", matrix=m.T.reshape(-1).tolist())])
    w.save_glb(tmp_path / "s.glb")
    from viewer.cli.pose import pose_arrays

    np.testing.assert_allclose(pose_arrays(load(tmp_path / "s.glb"), None, 0)["node_world"][0], m)


def test_reader_errors_are_model_errors(tmp_path):
    w = GltfWriter()
    w.doc.accessors.append(g.Accessor(bufferView=0, componentType=g.FLOAT, count=1, type=g.VEC3))
    with pytest.raises(ModelError, match="bufferView is 0, but there are 0 bufferViews"):
        reader_for(w, tmp_path).read(0)
