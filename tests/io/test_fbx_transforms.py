"""FBX's transform chain, checked against the formula the FBX SDK documents, on ASCII files
written here (7.4 and 6.1): pre/post rotation, rotation and scaling pivots and offsets, every
rotation order, inherit types, a linear rotation curve. (Blend shapes: tests/io/test_fbx_morph.py.)

  World = Parent * T * Roff * Rp * Rpre * R * Rpost^-1 * Rp^-1 * Soff * Sp * S * Sp^-1
  (R and the pre/post rotations as Euler angles in degrees; R in the node's RotationOrder,
   pre/post always XYZ; "XYZ" means X is applied first: Rz Ry Rx on column vectors)
"""

import numpy as np
import pytest

from tests.io.fbx_ascii import fbx61_triangle, fbx74
from viewer.anim.pose import evaluate
from viewer.io import load

ORDERS = ["XYZ", "XZY", "YZX", "YXZ", "ZXY", "ZYX"]


def rot(axis, deg):
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    m = np.eye(4)
    i, j = {"X": (1, 2), "Y": (2, 0), "Z": (0, 1)}[axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def euler(deg, order="XYZ"):
    m = np.eye(4)
    for axis in order:  # the first letter is applied first: it goes rightmost
        m = rot(axis, deg["XYZ".index(axis)]) @ m
    return m


def tr(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


def sc(v):
    return np.diag([*v, 1.0])


def fbx_local(p):
    g = {k: np.asarray(p.get(k, d), float) for k, d in (
        ("Lcl Translation", [0, 0, 0]), ("Lcl Rotation", [0, 0, 0]), ("Lcl Scaling", [1, 1, 1]),
        ("PreRotation", [0, 0, 0]), ("PostRotation", [0, 0, 0]), ("RotationOffset", [0, 0, 0]),
        ("RotationPivot", [0, 0, 0]), ("ScalingOffset", [0, 0, 0]), ("ScalingPivot", [0, 0, 0]))}
    order = ORDERS[int(p.get("RotationOrder", 0))]
    rp, sp = g["RotationPivot"], g["ScalingPivot"]
    return (tr(g["Lcl Translation"]) @ tr(g["RotationOffset"]) @ tr(rp) @ euler(g["PreRotation"])
            @ euler(g["Lcl Rotation"], order) @ np.linalg.inv(euler(g["PostRotation"])) @ tr(-rp)
            @ tr(g["ScalingOffset"]) @ tr(sp) @ sc(g["Lcl Scaling"]) @ tr(-sp))


def chain_nodes(order_index):
    parent = {"Lcl Translation": [0.5, -1, 2], "Lcl Rotation": [10, 20, 30], "Lcl Scaling": [2, 2, 2],
              "PreRotation": [-90, 0, 0], "RotationActive": 1}
    child = {"Lcl Translation": [1, 2, 3], "Lcl Rotation": [35, -50, 125], "Lcl Scaling": [1.5, 0.5, 2],
             "PreRotation": [15, 25, -5], "PostRotation": [-30, 10, 45], "RotationOffset": [0.3, -0.2, 0.1],
             "RotationPivot": [0.7, 0.4, -0.6], "ScalingOffset": [-0.1, 0.25, 0.05],
             "ScalingPivot": [0.2, -0.3, 0.4], "RotationOrder": order_index, "RotationActive": 1}
    return [{"id": 10, "name": "Parent", "props": parent},
            {"id": 20, "name": "Child", "parent": 10, "props": child, "mesh": True}], parent, child


@pytest.mark.parametrize("order_index", range(6))
def test_full_chain_matches_the_sdk_formula(tmp_path, order_index):
    nodes, parent, child = chain_nodes(order_index)
    path = tmp_path / f"chain{order_index}.fbx"
    path.write_text(fbx74(nodes))
    model = load(path)
    assert model.source["fbx_encoding"] == "ascii" and model.source["fbx_version"] == 7400
    assert model.skeleton.names == ("Parent", "Child")  # ufbx's synthetic scene root is no joint
    world = evaluate(model.skeleton, [], None, [0.0]).world[0]
    want_parent = fbx_local(parent)
    want_child = want_parent @ fbx_local(child)
    names = model.skeleton.names
    np.testing.assert_allclose(world[names.index("Parent")], want_parent, atol=1e-9)
    # the child has non-uniform scale under a rotated parent: compare what is drawn, the mesh points
    mesh = model.meshes[0]
    got = mesh.primitives[0].positions.astype(float) @ world[mesh.node][:3, :3].T + world[mesh.node][:3, 3]
    tri = np.array([[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1.0]]) @ want_child.T
    assert np.abs(np.sort(got, axis=0) - np.sort(tri[:, :3], axis=0)).max() < 1e-5


def test_units_are_converted_to_metres(tmp_path):
    nodes = [{"id": 10, "name": "Tri", "props": {"Lcl Translation": [100, 200, 300]}, "mesh": True}]
    path = tmp_path / "cm.fbx"
    path.write_text(fbx74(nodes, unit_cm=1.0))
    model = load(path)
    world = evaluate(model.skeleton, [], None, [0.0]).world[0]
    m = model.meshes[0]
    pts = m.primitives[0].positions.astype(float) @ world[m.node][:3, :3].T + world[m.node][:3, 3]
    np.testing.assert_allclose(np.sort(pts, axis=0), np.sort([[1, 2, 3], [1.01, 2, 3], [1, 2.01, 3]], axis=0),
                               atol=1e-6)


def test_linear_rotation_curve_is_a_clip(tmp_path):
    nodes = [{"id": 10, "name": "Spin", "props": {"Lcl Translation": [0, 1, 0]}, "mesh": True}]
    curve = {"node": 10, "axis": "Y", "times": [0.0, 1.0, 2.0], "degrees": [0.0, 90.0, 45.0]}
    path = tmp_path / "anim.fbx"
    path.write_text(fbx74(nodes, rotation_curve=curve))
    model = load(path)
    assert len(model.clips) == 1 and model.clips[0].duration == pytest.approx(2.0)
    j = model.skeleton.names.index("Spin")
    for t, deg in ((0.0, 0.0), (0.5, 45.0), (1.0, 90.0), (1.5, 67.5)):
        world = evaluate(model.skeleton, [], model.clips[0], [t]).world[0, j]
        np.testing.assert_allclose(world, tr([0, 1, 0]) @ rot("Y", deg), atol=1e-6)


def test_fbx_6_ascii(tmp_path):
    path = tmp_path / "six.fbx"
    path.write_text(fbx61_triangle())
    model = load(path)
    assert model.source["fbx_version"] == 6100 and len(model.meshes) == 1
    world = evaluate(model.skeleton, [], None, [0.0]).world[0, model.meshes[0].node]
    np.testing.assert_allclose(world[:3, 3], [0.01, 0.02, 0.03], atol=1e-9)  # FBX 6 default unit: cm


def test_inherit_type_rrs_ignores_the_parents_scale(tmp_path):
    parent = {"Lcl Translation": [1, 0, 0], "Lcl Rotation": [0, 0, 30], "Lcl Scaling": [2, 2, 2]}
    child = {"Lcl Translation": [0, 1, 0], "Lcl Rotation": [20, 0, 0], "Lcl Scaling": [1, 3, 1], "InheritType": 2}
    nodes = [{"id": 10, "name": "Parent", "props": parent},
             {"id": 20, "name": "Child", "parent": 10, "props": child, "mesh": True}]
    path = tmp_path / "rrs.fbx"
    path.write_text(fbx74(nodes))
    model = load(path)
    world = evaluate(model.skeleton, [], None, [0.0]).world[0]
    # Maya's segment scale compensation: the parent's scale moves the child, but does not scale it
    want = fbx_local(parent) @ tr([0, 1, 0]) @ sc([0.5, 0.5, 0.5]) @ rot("X", 20) @ sc([1, 3, 1])
    m = model.meshes[0]
    got = m.primitives[0].positions.astype(float) @ world[m.node][:3, :3].T + world[m.node][:3, 3]
    tri = np.array([[0, 0, 0, 1], [1, 0, 0, 1], [0, 1, 0, 1.0]]) @ want.T
    assert np.abs(np.sort(got, axis=0) - np.sort(tri[:, :3], axis=0)).max() < 1e-6


def test_a_z_up_file_is_turned_y_up_by_the_reader(tmp_path):
    from tests.io.fbx_ascii import Z_UP

    nodes = [{"id": 10, "name": "Up", "props": {"Lcl Translation": [0, 0, 5]}},
             {"id": 20, "name": "Front", "props": {"Lcl Translation": [0, -3, 0]}}]
    path = tmp_path / "zup.fbx"
    path.write_text(fbx74(nodes, axes=Z_UP))
    model = load(path)
    assert model.source["declared_up"] == "+Z" and model.source["up"].startswith("Y (the file declares +Z up")
    world = evaluate(model.skeleton, [], None, [0.0]).world[0, :, :3, 3]
    names = model.skeleton.names
    np.testing.assert_allclose(world[names.index("Up")], [0, 5, 0], atol=1e-9)
    np.testing.assert_allclose(world[names.index("Front")], [0, 0, 3], atol=1e-9)


def test_material_colour_texture_beside_the_file_and_uvs(tmp_path):
    from PIL import Image

    Image.new("RGB", (4, 2), (10, 200, 30)).save(tmp_path / "paint.png")
    nodes = [{"id": 10, "name": "Tri", "props": {}, "mesh": True}]
    path = tmp_path / "painted.fbx"
    path.write_text(fbx74(nodes, texture="paint.png"))
    model = load(path)
    (mat,) = model.materials
    assert mat.name == "Painted" and mat.base_color_texture is not None
    assert mat.base_color_texture.shape == (2, 4, 4) and tuple(mat.base_color_texture[0, 0, :3]) == (10, 200, 30)
    np.testing.assert_allclose(mat.base_color_factor[:3], [1, 0.5, 0.25], atol=1e-6)
    prim = model.meshes[0].primitives[0]
    assert prim.material == 0
    by_x = {round(float(p[0]), 3) + 10 * round(float(p[1]), 3): uv for p, uv in zip(prim.positions, prim.texcoords,
                                                                                     strict=True)}
    # FBX v runs up from the bottom; the runtime's (glTF's) down from the top
    np.testing.assert_allclose([by_x[0.0], by_x[1.0], by_x[10.0]], [[0, 0.75], [1, 0.75], [0, 0.25]], atol=1e-6)


def test_an_embedded_texture(tmp_path):
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (4, 2), (200, 20, 90)).save(buf, "PNG")
    path = tmp_path / "embedded.fbx"  # no image file beside it: only the bytes inside
    path.write_text(fbx74([{"id": 10, "name": "Tri", "props": {}, "mesh": True}], texture="gone.png",
                          embedded=buf.getvalue()))
    model = load(path)
    assert not model.warnings
    assert tuple(model.materials[0].base_color_texture[1, 3]) == (200, 20, 90, 255)
