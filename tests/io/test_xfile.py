"""The DirectX .x reader: shared files from the wild, synthetic text / binary / compressed files,
every key type, and the left-handed to right-handed conversion written out by hand."""

import numpy as np
import pytest

from tests.conftest import run_cli, shared_model
from tests.io import xwriter
from viewer.anim import quat
from viewer.anim.sampling import sample
from viewer.cli.pose import pose_arrays
from viewer.io import load


def write(tmp_path, name, data: bytes):
    p = tmp_path / name
    p.write_bytes(data)
    return p


@pytest.fixture()
def arm(tmp_path):
    return load(write(tmp_path, "arm.x", xwriter.text_file(xwriter.ARM)))


def test_tiny_x_structure():
    m = load(shared_model("x/tiny.x"))
    assert len(m.skins) == 1 and len(m.skins[0].joints) == 35
    prim = m.meshes[0].primitives[0]
    assert m.source["max_influences"] == 2
    assert (prim.weights > 0).sum(1).max() == 2
    assert len(m.clips) == 1 and m.clips[0].name == "set0"
    assert m.source["ticks_per_second"] == 4800.0  # absent from the file: D3DX's default
    assert m.clips[0].duration == pytest.approx(4960 / 4800)
    assert m.materials[prim.material].base_color_texture is not None  # Tiny_skin.dds through Pillow
    assert not [w for w in m.warnings if "shear" in w]  # every matrix key decomposed exactly


def test_tiny_x_poses_stand_upright():
    m = load(shared_model("x/tiny.x"))
    for t in (0.0, 0.5):
        p = pose_arrays(m, m.clips[0], t)["positions"]
        ext = p.max(0) - p.min(0)
        assert ext[1] > ext[0] and ext[1] > ext[2]  # Y up after conversion
        assert np.all(np.isfinite(p))


def test_anim_test_warns_about_missing_bones_and_keeps_going():
    m = load(shared_model("x/anim_test.x"))
    assert m.source["ticks_per_second"] == 24.0
    assert sum("does not exist" in w for w in m.warnings) == 2
    assert m.clips[0].duration == pytest.approx(1.0)


def test_anim_test_first_rotation_key_is_the_frame_matrix():
    # joint2's first key (w x y z) = (-0.999483, 0, 0, 0.032145) and its FrameTransformMatrix
    # (a 0.0643 rad turn) describe the same rotation once .x's conjugate convention is applied.
    m = load(shared_model("x/anim_test.x"))
    j = m.skeleton.index("joint2")
    q = sample(m.clips[0], m.skeleton, [1 / 24]).rotation[0, j]
    assert abs(abs(np.dot(q, m.skeleton.rest_rotation[j])) - 1) < 1e-5


def test_cube_without_animation():
    m = load(shared_model("x/test_cube_text.x"))
    assert not m.clips and m.meshes[0].vertex_count == 24


def test_malformed_skinweights_is_one_line_and_exit_2():
    r = run_cli("info", shared_model("x/malformed_skinweights_oob.x"))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "vertex index" in lines[0] and "out of range" in lines[0]


@pytest.mark.parametrize("cut", [20, 200, 600])
def test_truncated_text_file(tmp_path, cut):
    p = write(tmp_path, "cut.x", xwriter.text_file(xwriter.ARM)[:cut])
    r = run_cli("info", p)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_garbage_file(tmp_path):
    p = write(tmp_path, "junk.x", bytes(range(256)) * 4)
    r = run_cli("info", p)
    assert r.returncode == 2 and "not a DirectX .x file" in r.stderr


def test_truncated_binary_and_compressed(tmp_path):
    data = xwriter.binary_file(xwriter.ARM)
    r = run_cli("info", write(tmp_path, "b.x", data[: len(data) // 2]))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    data = xwriter.compressed_text(xwriter.ARM)
    r = run_cli("info", write(tmp_path, "z.x", data[: len(data) - 30]))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("encoding", ["binary", "binary64", "tzip", "bzip"])
def test_binary_and_compressed_give_the_text_model(tmp_path, arm, encoding):
    data = {"binary": xwriter.binary_file(xwriter.ARM), "binary64": xwriter.binary_file(xwriter.ARM, 8),
            "tzip": xwriter.compressed_text(xwriter.ARM), "bzip": xwriter.compressed_binary(xwriter.ARM)}[encoding]
    other = load(write(tmp_path, f"{encoding}.x", data))
    assert other.skeleton.names == arm.skeleton.names
    for clip in (0, 1):
        for t in (0.0, 0.5, 1.7):
            a, b = pose_arrays(arm, arm.clips[clip], t), pose_arrays(other, other.clips[clip], t)
            np.testing.assert_allclose(a["positions"], b["positions"], atol=1e-6)


def test_mirror_conversion_by_hand(arm):
    # The file's bone frame sits 1 m up +y: a translation along y survives the z mirror as is.
    j = arm.skeleton.index("bone")
    np.testing.assert_allclose(arm.skeleton.rest_translation[j], [0, 1, 0])
    prim = arm.meshes[0].primitives[0]
    # vertex (1, 2, 0) keeps x and y; normal (0, 0, -1) becomes (0, 0, 1)
    assert any(np.allclose(p, [1, 2, 0]) for p in prim.positions)
    np.testing.assert_allclose(prim.normals, np.tile([0, 0, 1.0], (len(prim.normals), 1)), atol=1e-6)
    # the quad's winding is reversed, so its geometric normal agrees with the converted normal
    tri = prim.indices.reshape(-1, 3)[0]
    a, b, c = prim.positions[tri]
    assert np.cross(b - a, c - a)[2] > 0
    assert arm.materials[prim.material].base_color_factor == (1.0, 0.5, 0.25, 1.0)
    assert prim.texcoords is not None


def test_every_key_type_by_hand(arm):
    j = arm.skeleton.index("bone")
    raise_ = arm.clip("raise")
    assert raise_.duration == pytest.approx(1.0)  # 30 ticks at 30 per second
    pose = sample(raise_, arm.skeleton, [1.0])
    # rotation key (w x y z) = (0.7071, 0, 0, 0.7071): a quarter turn about the file's z; .x stores the
    # conjugate, and the z mirror turns it back: -90 degrees about +z here
    expected = quat.from_axis_angle([0, 0, 1], -np.pi / 2)
    assert abs(abs(np.dot(pose.rotation[0, j], expected)) - 1) < 1e-6
    np.testing.assert_allclose(pose.scale[0, j], [2, 1, 1], atol=1e-9)
    np.testing.assert_allclose(pose.translation[0, j], [0, 1, -0.5], atol=1e-9)  # z mirrored
    half = sample(raise_, arm.skeleton, [0.5])
    np.testing.assert_allclose(half.translation[0, j], [0, 1, -0.25], atol=1e-9)
    # matrix keys (type 4), unnamed set: set1; at 2 s the bone is turned +90 degrees in the file's
    # row-vector left-handed terms: x -> (0, 1, 0)
    set1 = arm.clips[1]
    assert set1.name == "set1"
    world = pose_arrays(arm, set1, 2.0)["node_world"]
    np.testing.assert_allclose(world[j][:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-6)


def test_skinned_positions_follow_the_bone(arm):
    arrays = pose_arrays(arm, arm.clip("raise"), 1.0)
    bone = arm.skeleton.index("bone")
    prim = arm.meshes[0].primitives[0]
    top = prim.positions[:, 1] > 1.5  # the vertices weighted 100% to the bone
    offset = np.eye(4)
    offset[1, 3] = -1.0  # the file's matrixOffset, converted
    want = (arrays["node_world"][bone] @ offset @ np.c_[prim.positions[top], np.ones(top.sum())].T).T[:, :3]
    np.testing.assert_allclose(arrays["positions"][top], want, atol=1e-6)


def test_x_files_work_with_shot_and_the_engine(tmp_path):
    tiny = shared_model("x/tiny.x")
    r = run_cli("shot", tiny, "--time", "0.4", "--size", "160x120", "--shake", "arm-shake", "--out", tmp_path / "t.png")
    assert r.returncode == 0, r.stderr
    r = run_cli("pose", tiny, "--crossfade", "set0", "--at", "0.2", "--out", tmp_path / "p.npz")
    assert r.returncode == 0, r.stderr


def test_two_skinned_meshes_on_one_hierarchy(tmp_path):
    # the arm's mesh twice under root, the second one named differently: two skins, one skeleton
    body = xwriter.ARM_HEAD + xwriter.arm_mesh("arm") + xwriter.arm_mesh("arm2") + xwriter.ARM_TAIL
    m = load(write(tmp_path, "two.x", xwriter.text_file(body)))
    assert len(m.meshes) == 2 and len(m.skins) == 2
    assert {mesh.skin for mesh in m.meshes} == {0, 1}
    a = pose_arrays(m, m.clip("raise"), 1.0)
    half = len(a["positions"]) // 2
    np.testing.assert_allclose(a["positions"][:half], a["positions"][half:], atol=1e-6)
