"""One regression test per class of hostile input (issue 9): each gives a model or one error line,
quickly and in bounded memory, and valid files that looked hostile still load."""

import json
import os
import struct
import zlib

import numpy as np
import pytest

from tests.conftest import run_cli
from tests.io.synthetic import two_joint_skin
from tests.io.test_bad_input import assert_one_line_error, gltf_json
from tests.io.xwriter import ARM, ARM_HEAD, ARM_TAIL, arm_mesh, mszip, text_file
from viewer.errors import ModelError
from viewer.io import load


def write_x(tmp_path, body: str, name="m.x") -> os.PathLike:
    p = tmp_path / name
    p.write_bytes(text_file(body))
    return p


def assert_clean_success(result):
    assert result.returncode == 0, result.stderr
    assert all(line.startswith("warning: ") for line in result.stderr.splitlines()), result.stderr


# -- 1. tracebacks ---------------------------------------------------------------------------

@pytest.mark.parametrize("uri, fragment", [("a%00b", "NUL"), ("\ud800", "not a valid file name"),
                                           (5, "buffers[0].uri is 5, expected a string")])
def test_buffer_uris_that_cannot_name_a_file(tmp_path, uri, fragment):
    def edit(doc):
        doc["buffers"][0]["uri"] = uri
    p = tmp_path / "m.gltf"
    w = two_joint_skin()
    w.save_gltf(p, embed=True)
    doc = json.loads(p.read_text())
    edit(doc)
    p.write_text(json.dumps(doc))  # json escapes the lone surrogate as \ud800
    assert_one_line_error(run_cli("info", p), "m.gltf", fragment)


def test_every_property_type_is_checked_in_one_place(tmp_path):
    cases = [("nodes", 0, "name", ["a"], "nodes[0].name is an array, expected a string"),
             ("nodes", 0, "children", [True], "nodes[0].children[0] is True, expected an integer"),
             ("nodes", 0, "translation", [0, 0, "HUGE"], "holds a NaN or infinite number"),
             ("accessors", 0, "count", "3", "accessors[0].count is the string '3'"),
             ("meshes", 0, "primitives", {}, "meshes[0].primitives is an object, expected an array"),
             ("animations", 0, "channels", [{"sampler": 0, "target": {"node": 99}}], "is 99, but there are")]
    for coll, i, key, value, fragment in cases:
        def edit(doc, coll=coll, i=i, key=key, value=value):
            doc[coll][i][key] = value
        p = gltf_json(tmp_path, f"{coll}_{key}.gltf", edit)
        p.write_text(p.read_text().replace('"HUGE"', "1e400"))  # parses as infinity
        with pytest.raises(ModelError) as e:
            load(p)
        assert fragment in str(e.value), str(e.value)


def test_nan_literals_are_not_json(tmp_path):
    p = gltf_json(tmp_path)
    p.write_text(p.read_text().replace('"asset"', '"x": NaN, "asset"', 1))
    assert_one_line_error(run_cli("info", p), "m.gltf", "NaN is not a JSON number")


def test_x_texture_in_a_missing_folder_loads_untextured_with_one_warning(tmp_path):
    body = ARM.replace("Material { 1;0.5;0.25;1;; 10; 0;0;0;; 0;0;0;; }",
                       'Material { 1;0.5;0.25;1;; 10; 0;0;0;; 0;0;0;; TextureFilename { "tiny\\\\Tiny_skin.dds"; } }')
    p = write_x(tmp_path, body)
    r = run_cli("info", p)
    assert r.returncode == 0, r.stderr
    assert "Tiny_skin.dds' not found" in r.stdout
    (tmp_path / "t.png").write_bytes(b"not a folder")
    p2 = write_x(tmp_path, body.replace("tiny\\\\Tiny_skin.dds", "t.png/x.png"), "under_a_file.x")
    assert_clean_success(run_cli("pose", p2, "--out", tmp_path / "p.npz"))


def test_x_texture_found_beside_the_model_or_in_a_folder_of_another_case(tmp_path):
    from PIL import Image

    body = ARM.replace("Material { 1;0.5;0.25;1;; 10; 0;0;0;; 0;0;0;; }",
                       'Material { 1;1;1;1;; 10; 0;0;0;; 0;0;0;; TextureFilename { "tiny\\\\Skin.PNG"; } }')
    p = write_x(tmp_path, body)
    Image.new("RGB", (4, 4), (255, 0, 0)).save(tmp_path / "skin.png")  # bare name beside the model
    tex = load(p).materials[0].base_color_texture
    assert tex is not None and tex[0, 0, 0] == 255
    (tmp_path / "skin.png").unlink()
    (tmp_path / "TINY").mkdir()
    Image.new("RGB", (4, 4), (0, 255, 0)).save(tmp_path / "TINY" / "skin.png")
    tex = load(p).materials[0].base_color_texture
    assert tex is not None and tex[0, 0, 1] == 255


@pytest.mark.parametrize("edit", [
    lambda s: s.replace("    1;\n    4;0,3,2,1;;", "    1;\n    1e999;0,3,2,1;;"),  # face size
    lambda s: s.replace("AnimationKey { 0; 2;", "AnimationKey { 1e999; 2;"),  # key type
    lambda s: s.replace("0,1,0,1;; }\n  }", "0,-nan,0,1;; }\n  }", 1),  # a NaN matrix entry
])
def test_x_numbers_that_are_not_finite(tmp_path, edit):
    p = write_x(tmp_path, edit(ARM))
    assert_one_line_error(run_cli("pose", p, "--out", tmp_path / "p.npz"), "m.x", "is not finite")


def test_x_index_beyond_int64_is_out_of_range_not_a_warning(tmp_path):
    p = write_x(tmp_path, ARM.replace("4;0,3,2,1;;", "4;0,3,2,1e300;;"))
    assert_one_line_error(run_cli("info", p), "m.x", "face vertex 1e+300 is out of range")


def test_singular_inverse_bind_matrices_bind_at_the_rest_pose(tmp_path):
    w = two_joint_skin()
    p = tmp_path / "m.glb"
    w.save_glb(p)
    good = load(p)
    ibm = np.array(good.skins[0].inverse_bind)
    w2 = two_joint_skin()
    acc = w2.doc.skins[0].inverseBindMatrices
    view = w2.doc.bufferViews[w2.doc.accessors[acc].bufferView]
    w2.blob[view.byteOffset:view.byteOffset + 64] = bytes(64)  # joint 0's matrix: all zeros
    w2.save_glb(p)
    model = load(p)
    assert any("singular inverse bind matrix" in w for w in model.warnings), model.warnings
    np.testing.assert_allclose(model.skins[0].inverse_bind[1], ibm[1])
    assert np.all(np.isfinite(model.skins[0].inverse_bind))
    assert_clean_success(run_cli("pose", p, "--out", tmp_path / "p.npz"))
    x = write_x(tmp_path, ARM.replace("0,1,0,0, 0,0,1,0, 0,-1,0,1;; }", "0,0,0,0, 0,0,0,0, 0,0,0,0;; }"))
    r = run_cli("pose", x, "--out", tmp_path / "x.npz")
    assert_clean_success(r)
    assert "singular inverse bind matrix" in r.stderr


def test_signed_joint_indices(tmp_path):
    w = two_joint_skin(joints_dtype=np.int8)
    p = tmp_path / "s.glb"
    w.save_glb(p)
    assert load(p).meshes  # non-negative signed indices are read as they are
    acc = w.doc.meshes[0].primitives[0].attributes.JOINTS_0
    view = w.doc.bufferViews[w.doc.accessors[acc].bufferView]
    w.blob[view.byteOffset] = 0xFF  # -1 on a vertex whose first weight is not zero
    w.save_glb(p)
    assert_one_line_error(run_cli("pose", p, "--out", tmp_path / "p.npz"), "s.glb", "negative joint index -1")


def test_no_nodes(tmp_path):
    p = tmp_path / "empty.gltf"
    p.write_text('{"asset": {"version": "2.0"}}')
    assert_one_line_error(run_cli("pose", p, "--out", tmp_path / "p.npz"), "empty.gltf", "no nodes")


def test_transforms_that_overflow_are_refused_at_load(tmp_path):
    p = write_x(tmp_path, ARM.replace("FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }",
                                      "FrameTransformMatrix { 1e308,0,0,0, 0,1e308,0,0, 0,0,1e308,0, 0,0,0,1;; }"))
    assert_one_line_error(run_cli("shot", p, "--out", tmp_path / "s.png", "--size", "64x48"), "m.x")

    def edit(doc):  # each transform is modest, the chain is not: joint0 scales its child's 1e6 by 1e6
        doc["nodes"][1]["scale"] = [1e6, 1e6, 1e6]
        doc["nodes"][0]["translation"] = [0, 1e6, 0]
    g = gltf_json(tmp_path, "big.gltf", edit)
    assert_one_line_error(run_cli("pose", g, "--out", tmp_path / "p.npz"), "big.gltf", "cannot be drawn")


# -- 2. only the one line -----------------------------------------------------------------------

def test_no_python_warnings_reach_the_terminal(tmp_path):
    p = write_x(tmp_path, ARM.replace("4;0,3,2,1;;", "4;0,3,2,nan;;"))
    r = run_cli("info", p)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert "RuntimeWarning" not in r.stderr


# -- 3. hangs -----------------------------------------------------------------------------------

@pytest.mark.slow
def test_twenty_thousand_equal_names_are_made_unique_in_linear_time(tmp_path):
    from viewer.io.reader_common import unique_names

    names = unique_names(["a"] * 20000 + ["a.2", "b"])
    assert len(set(names)) == len(names) and names[:3] == ["a", "a.2", "a.3"]
    frames = "".join(f"Frame A {{ FrameTransformMatrix {{ 1,0,0,0, 0,1,0,0, 0,0,1,0, {i},0,0,1;; }} }}\n"
                     for i in range(20000))
    model = load(write_x(tmp_path, frames))
    assert model.skeleton.joint_count == 20000 and len(set(model.skeleton.names)) == 20000
    w = two_joint_skin()
    p = tmp_path / "anims.glb"
    w.save_glb(p)
    doc = json.loads(p.read_bytes()[20:20 + struct.unpack_from("<I", p.read_bytes(), 12)[0]])
    assert doc["animations"]
    g = gltf_json(tmp_path, "anims.gltf", lambda d: d.update(animations=d["animations"] * 20000))
    clips = load(g).clips
    assert len({c.name for c in clips}) == 20000


@pytest.mark.parametrize("filler, fragment", [("<" * 300_000, "a GUID is never closed"),
                                               ('"' + "a" * 300_000, "a string is never closed")])
def test_the_tokenizer_is_linear_on_unclosed_tokens(tmp_path, filler, fragment):
    p = write_x(tmp_path, "Frame A { " + filler)
    assert_one_line_error(run_cli("info", p, timeout=20), "m.x", fragment)


# -- 4. memory ----------------------------------------------------------------------------------

def test_mszip_bomb_is_refused_before_inflating(tmp_path):
    p = tmp_path / "bomb.x"
    p.write_bytes(mszip(b"xof 0303tzip0032", b"Frame{" * 200_000)[:16] + struct.pack("<I", 1 << 30)
                  + mszip(b"xof 0303tzip0032", b"Frame{" * 200_000)[20:])
    assert_one_line_error(run_cli("info", p), "bomb.x", "decompression bomb")


def test_mszip_chunk_cannot_inflate_past_its_declared_size(tmp_path):
    body = ("Frame A { }\n" * 10_000).encode()
    data = b"CK" + zlib.compress(body, 9)[2:-4]  # one chunk holding 120 KB but declaring 96 bytes
    p = tmp_path / "chunk.x"
    p.write_bytes(b"xof 0303tzip0032" + struct.pack("<I", 16 + 96) + struct.pack("<HH", 96, len(data)) + data)
    assert load(p).skeleton.joint_count == 8  # the 96 declared bytes, not the 120 KB the chunk holds


def test_accessors_without_a_buffer_view_are_charged_to_the_budget(tmp_path):
    def edit(doc):
        doc["accessors"].append({"componentType": 5126, "count": 22_369_620, "type": "VEC3"})
        doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = len(doc["accessors"]) - 1
    p = gltf_json(tmp_path, "zeros.gltf", edit)
    assert_one_line_error(run_cli("info", p), "zeros.gltf", "accessor", "budget")


def test_a_mesh_drawn_by_many_nodes_is_decoded_once(tmp_path):
    def edit(doc):
        doc["nodes"] += [{"mesh": 0} for _ in range(300)]
        doc["scenes"][0]["nodes"] += list(range(len(doc["nodes"]) - 300, len(doc["nodes"])))
    model = load(gltf_json(tmp_path, "many.gltf", edit))
    rigid = [m for m in model.meshes if m.skin is None]
    assert len(rigid) == 300
    assert all(m.primitives[0] is rigid[0].primitives[0] for m in rigid)


def test_an_image_shared_by_materials_is_decoded_once(tmp_path):
    import base64
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (8, 8), (1, 2, 3)).save(buf, "PNG")
    uri = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()

    def edit(doc):
        doc["images"] = [{"uri": uri}]
        doc["textures"] = [{"source": 0}, {"source": 0}]
        doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": i % 2}}} for i in range(12)]
    model = load(gltf_json(tmp_path, "shared.gltf", edit))
    textures = [m.base_color_texture for m in model.materials]
    assert textures[0] is not None and all(t is textures[0] for t in textures)


def test_an_image_beyond_the_budget_is_a_warning(tmp_path):
    import base64
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.new("L", (8192, 8192)).save(buf, "PNG")  # ~65 KB of PNG, 256 MiB of RGBA
    uri = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()

    def edit(doc):
        doc["images"] = [{"uri": uri}]
        doc["textures"] = [{"source": 0}]
        doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    model = load(gltf_json(tmp_path, "big.gltf", edit))
    assert model.materials[0].base_color_texture is None
    assert any("memory budget" in w for w in model.warnings), model.warnings


def test_models_that_are_not_regular_files(tmp_path):
    fifo = tmp_path / "fifo.x"
    os.mkfifo(fifo)
    assert_one_line_error(run_cli("info", fifo, timeout=20), "fifo.x", "not a regular file")
    zero = tmp_path / "zero.x"
    zero.symlink_to("/dev/zero")
    assert_one_line_error(run_cli("info", zero, timeout=20), "zero.x", "not a regular file")
    os.mkfifo(tmp_path / "buffer.bin")
    p = gltf_json(tmp_path, "m.gltf", lambda d: d["buffers"][0].update(uri="buffer.bin"))
    assert_one_line_error(run_cli("info", p, timeout=20), "m.gltf", "not a regular file")


# -- 5. a valid file rejected -------------------------------------------------------------------

@pytest.mark.parametrize("name", ["skin#1.png", "a//b.png"])
def test_comment_markers_inside_x_strings_are_part_of_the_string(tmp_path, name):
    body = ARM.replace("Material { 1;0.5;0.25;1;; 10; 0;0;0;; 0;0;0;; }",
                       f'Material {{ 1;0.5;0.25;1;; 10; 0;0;0;; 0;0;0;; TextureFilename {{ "{name}"; }} }}')
    model = load(write_x(tmp_path, "# a comment\n" + body + "\n// trailing comment # with a hash\n"))
    assert any(f"texture {name!r} not found" in w for w in model.warnings), model.warnings


def test_two_meshes_one_hierarchy_still_load(tmp_path):
    model = load(write_x(tmp_path, ARM_HEAD + arm_mesh("a") + arm_mesh("b") + ARM_TAIL))
    assert len(model.skins) == 2
