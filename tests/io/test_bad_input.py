"""Each broken file gives exactly one `error: FILE: problem` line and exit status 2."""

import json

import numpy as np

from tests.conftest import run_cli
from tests.io.synthetic import two_joint_skin


def assert_one_line_error(result, name: str, *fragments: str):
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert lines[0].startswith(f"error: {name}: "), lines[0]
    for f in fragments:
        assert f in lines[0], lines[0]
    return lines[0]


def gltf_json(tmp_path, name="m.gltf", edit=None):
    w = two_joint_skin()
    p = tmp_path / name
    w.save_gltf(p, embed=True)
    if edit:
        doc = json.loads(p.read_text())
        edit(doc)
        p.write_text(json.dumps(doc))
    return p


def test_missing_file(tmp_path):
    assert_one_line_error(run_cli("info", tmp_path / "nope.glb"), "nope.glb", "no such file")


def test_truncated_glb(tmp_path):
    p = tmp_path / "t.glb"
    two_joint_skin().save_glb(p)
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    assert_one_line_error(run_cli("info", p), "t.glb", "truncated GLB", f"header says {len(data)} bytes")


def test_lying_glb_header_allocates_nothing(tmp_path):
    p = tmp_path / "huge.glb"
    two_joint_skin().save_glb(p)
    data = bytearray(p.read_bytes())
    data[8:12] = (0xFFFFFFF0).to_bytes(4, "little")
    p.write_bytes(bytes(data))
    assert_one_line_error(run_cli("info", p), "huge.glb", "truncated GLB")


def test_invalid_json(tmp_path):
    p = tmp_path / "bad.gltf"
    p.write_text('{"asset": {"version": "2.0"}, "nodes": [}')
    assert_one_line_error(run_cli("info", p), "bad.gltf", "invalid JSON at line 1")


def test_accessor_reads_past_its_buffer(tmp_path):
    def edit(doc):
        doc["accessors"][0]["count"] = 1_000_000_000  # a lying count: checked before reading

    p = gltf_json(tmp_path, edit=edit)
    assert_one_line_error(run_cli("info", p), "m.gltf", "accessor 0 reads past bufferView 0",
                          "needs 12000000000 bytes")


def test_buffer_view_past_its_buffer(tmp_path):
    def edit(doc):
        doc["bufferViews"][0]["byteLength"] = 4096

    p = gltf_json(tmp_path, edit=edit)
    assert_one_line_error(run_cli("info", p), "m.gltf", "bufferView 0 reads past buffer 0",
                          "needs 4096 bytes")


def test_joint_index_out_of_range(tmp_path):
    w = two_joint_skin()
    acc = w.doc.accessors[w.doc.meshes[0].primitives[0].attributes.JOINTS_0]
    view = w.doc.bufferViews[acc.bufferView]
    joints = np.frombuffer(bytes(w.blob[view.byteOffset:view.byteOffset + view.byteLength]),
                           np.uint16).copy()
    joints[1] = 7  # vertex 0, slot 1 ... make its weight count: put it in slot 0
    joints[0] = 7
    w.blob[view.byteOffset:view.byteOffset + view.byteLength] = joints.tobytes()
    p = tmp_path / "j.glb"
    w.save_glb(p)
    assert_one_line_error(run_cli("info", p), "j.glb", "joint index 7 >= the skin's joint count 2")


def test_node_cycle(tmp_path):
    def edit(doc):
        doc["nodes"][0]["children"] = [1]
        doc["nodes"][1]["children"] = [0]  # joint0 <-> joint1

    p = gltf_json(tmp_path, edit=edit)
    assert_one_line_error(run_cli("info", p), "m.gltf", "node cycle: node 0 is its own ancestor")


def test_node_with_two_parents(tmp_path):
    def edit(doc):
        doc["nodes"][2]["children"] = [0]  # joint1 is already joint0's child

    p = gltf_json(tmp_path, edit=edit)
    assert_one_line_error(run_cli("info", p), "m.gltf", "node 0 has two parents (nodes 1 and 2)")


def test_pure_node_cycle_with_no_second_parent(tmp_path):
    def edit(doc):
        doc["nodes"] = [{"children": [1]}, {"children": [2]}, {"children": [0]}]
        doc["scenes"] = [{"nodes": []}]
        doc.pop("skins")
        doc.pop("animations")

    p = gltf_json(tmp_path, edit=edit)
    assert_one_line_error(run_cli("info", p), "m.gltf", "node cycle")


def test_nan_in_the_data(tmp_path):
    w = two_joint_skin()
    acc = w.doc.accessors[w.doc.meshes[0].primitives[0].attributes.POSITION]
    view = w.doc.bufferViews[acc.bufferView]
    pos = np.frombuffer(bytes(w.blob[view.byteOffset:view.byteOffset + view.byteLength]), np.float32).copy()
    pos[4] = np.nan
    w.blob[view.byteOffset:view.byteOffset + view.byteLength] = pos.tobytes()
    p = tmp_path / "nan.glb"
    w.save_glb(p)
    assert_one_line_error(run_cli("info", p), "nan.glb", "NaN", "element 1")


def test_buffer_uri_outside_the_model_folder(tmp_path):
    def edit(doc):
        doc["buffers"][0]["uri"] = "../../etc/passwd"

    p = gltf_json(tmp_path, edit=edit)
    assert_one_line_error(run_cli("info", p), "m.gltf", "points outside the model's folder")


def test_absolute_buffer_uri_is_refused(tmp_path):
    def edit(doc):
        doc["buffers"][0]["uri"] = "/etc/passwd"

    p = gltf_json(tmp_path, edit=edit)
    assert_one_line_error(run_cli("info", p), "m.gltf", "not a relative path")


def test_unsupported_extension(tmp_path):
    p = tmp_path / "a.obj"
    p.write_text("v 0 0 0")
    assert_one_line_error(run_cli("info", p), "a.obj", "unsupported file type")


def test_garbage_glb(tmp_path):
    p = tmp_path / "g.glb"
    p.write_bytes(b"\x00" * 100)
    assert_one_line_error(run_cli("info", p), "g.glb", "not a GLB file")


def test_unknown_clip_for_pose(tmp_path):
    p = tmp_path / "s.glb"
    two_joint_skin().save_glb(p)
    assert_one_line_error(run_cli("pose", p, "--clip", "dance", "--out", tmp_path / "o.npz"),
                          "s.glb", "no clip named 'dance'", "'bend'")
