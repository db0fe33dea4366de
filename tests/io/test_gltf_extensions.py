"""glTF extensions: meshopt and Draco compression, quantized attributes, texture transforms, KTX2 / Basis
textures; each decoded file poses like its plain twin, and decoder failures stay one line."""

import base64
import io
import json
import os
import signal

import numpy as np
import pytest
from PIL import Image

from tests.conftest import run_cli, shared_model
from tests.io.synthetic import two_joint_skin
from tests.io.test_bad_input import assert_one_line_error
from viewer.cli.pose import pose_arrays
from viewer.errors import ModelError
from viewer.io import load
from viewer.io.isolated import run_isolated


def plain(tmp_path):
    p = tmp_path / "plain.gltf"
    two_joint_skin().save_gltf(p, embed=True)
    doc = json.loads(p.read_text())
    blob = base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1])
    return p, doc, blob


def save(tmp_path, name, doc, buffers):
    doc["buffers"] = [dict(b, uri="data:application/octet-stream;base64," + base64.b64encode(d).decode())
                      if d is not None else b for b, d in buffers]
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return p


def positions(path, t=0.5):
    model = load(path)
    return pose_arrays(model, model.clips[0], t)["positions"]


def test_meshopt_compressed_views_pose_like_the_plain_file(tmp_path):
    import meshopt

    p, doc, blob = plain(tmp_path)
    packed = bytearray()
    for acc in doc["accessors"]:
        view = doc["bufferViews"][acc["bufferView"]]
        if acc["type"] not in ("VEC3", "VEC4") or "extensions" in view:
            continue
        width = {"VEC3": 3, "VEC4": 4}[acc["type"]] * (4 if acc["componentType"] in (5126, 5125) else 2)
        stride = (width + 3) & ~3
        rows = np.frombuffer(blob, np.uint8, view["byteLength"], view.get("byteOffset", 0))
        rows = np.pad(rows.reshape(acc["count"], width), ((0, 0), (0, stride - width)))
        data = meshopt.encode_gltf_buffer(rows, "ATTRIBUTES")
        view["extensions"] = {"EXT_meshopt_compression": {
            "buffer": 1, "byteOffset": len(packed), "byteLength": len(data), "byteStride": stride,
            "mode": "ATTRIBUTES", "count": acc["count"]}}
        view["byteStride"] = stride
        packed += data + b"\0" * (-len(data) % 4)
    # the views keep their offsets into buffer 0, which stays as the fallback-free original here;
    # a second file makes buffer 0 a placeholder to prove the compressed data is what is read
    doc["extensionsUsed"] = doc["extensionsRequired"] = ["EXT_meshopt_compression"]
    for view in doc["bufferViews"]:
        if "extensions" in view:
            view["buffer"] = 2
    fallback = {"byteLength": len(blob) * 2, "extensions": {"EXT_meshopt_compression": {"fallback": True}}}
    m = save(tmp_path, "meshopt.gltf", doc, [({"byteLength": len(blob)}, blob),
                                             ({"byteLength": len(packed)}, bytes(packed)), (fallback, None)])
    np.testing.assert_allclose(positions(m), positions(p), atol=1e-7)
    assert "EXT_meshopt_compression" in load(m).source["extensions"]["supported"]


def test_draco_compressed_primitive_poses_like_the_plain_file(tmp_path):
    import DracoPy

    p, doc, blob = plain(tmp_path)
    prim = doc["meshes"][0]["primitives"][0]
    model = load(p)
    src = model.meshes[0].primitives[0]
    data = DracoPy.encode(src.positions.astype(np.float64), src.indices.reshape(-1, 3), quantization_bits=16,
                          generic_attributes={10: src.joints.astype(np.float32), 11: src.weights},
                          preserve_order=True)
    decoded = DracoPy.decode(data)
    uid = {a["attribute_type"]: a["unique_id"] for a in decoded.attributes if a["attribute_type"] == 0}
    ids = {a["unique_id"] for a in decoded.attributes}
    generic = sorted(ids - set(uid.values()))
    view = len(doc["bufferViews"])
    doc["bufferViews"].append({"buffer": 1, "byteOffset": 0, "byteLength": len(data)})
    prim["extensions"] = {"KHR_draco_mesh_compression": {
        "bufferView": view, "attributes": {"POSITION": uid[0], "JOINTS_0": generic[0], "WEIGHTS_0": generic[1]}}}
    for name in ("POSITION", "JOINTS_0", "WEIGHTS_0"):
        doc["accessors"][prim["attributes"][name]].pop("bufferView")
    doc["accessors"][prim["indices"]].pop("bufferView")
    doc["extensionsUsed"] = doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    d = save(tmp_path, "draco.gltf", doc, [({"byteLength": len(blob)}, blob), ({"byteLength": len(data)}, data)])
    size = np.ptp(positions(p), axis=0).max()
    np.testing.assert_allclose(positions(d), positions(p), atol=1e-4 * size)


def test_texture_transform_and_ktx2_base_colour(tmp_path):
    import alktx2

    png = io.BytesIO()
    Image.new("RGB", (8, 8), (200, 40, 40)).save(png, "PNG")
    ktx = alktx2.encode_bytes_to_ktx2(png.getvalue(), mime="image/png", codec="uastc")
    p, doc, blob = plain(tmp_path)
    uv = np.array([[0, 0], [100, 0], [0, 50], [100, 50], [0, 100], [100, 100]], np.uint16)
    view = len(doc["bufferViews"])
    doc["bufferViews"] += [{"buffer": 1, "byteOffset": 0, "byteLength": uv.nbytes},
                           {"buffer": 1, "byteOffset": uv.nbytes, "byteLength": len(ktx)}]
    doc["accessors"].append({"bufferView": view, "componentType": 5123, "count": 6, "type": "VEC2"})
    doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = len(doc["accessors"]) - 1
    doc["meshes"][0]["primitives"][0]["material"] = 0
    doc["images"] = [{"bufferView": view + 1, "mimeType": "image/ktx2"}]
    doc["textures"] = [{"extensions": {"KHR_texture_basisu": {"source": 0}}}]
    transform = {"offset": [0.25, 0.5], "scale": [0.01, 0.01], "rotation": np.pi / 2}
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {
        "index": 0, "extensions": {"KHR_texture_transform": transform}}}}]
    doc["extensionsUsed"] = doc["extensionsRequired"] = ["KHR_texture_basisu", "KHR_texture_transform",
                                                         "KHR_mesh_quantization"]
    path = save(tmp_path, "tex.gltf", doc, [({"byteLength": len(blob)}, blob),
                                            ({"byteLength": uv.nbytes + len(ktx)}, uv.tobytes() + ktx)])
    model = load(path)
    texture = model.materials[0].base_color_texture
    assert texture is not None and texture.shape == (8, 8, 4)
    assert abs(int(texture[4, 4, 0]) - 200) < 12 and int(texture[4, 4, 1]) < 60
    s = uv * 0.01  # the spec: T * R * S, R = [[cos, sin], [-sin, cos]] at 90 degrees
    expected = np.stack([s[:, 1], -s[:, 0]], axis=1) + [0.25, 0.5]
    np.testing.assert_allclose(model.meshes[0].primitives[0].texcoords, expected, atol=1e-6)


def test_facecap_loads_with_its_texture():
    path = shared_model("gltf/threejs/facecap.glb")
    model = load(path)
    assert not model.warnings
    assert model.materials[0].base_color_texture.shape == (1024, 1024, 4)
    r = run_cli("info", path)
    assert "extensions: KHR_mesh_quantization, EXT_meshopt_compression, KHR_texture_transform, " \
           "KHR_texture_basisu" in r.stdout, r.stdout
    uv = model.meshes[2].primitives[0].texcoords
    assert uv.min() >= -0.01 and uv.max() <= 1.01  # the transform took the quantized UVs into [0, 1]


def test_unsupported_required_extension_is_one_line(tmp_path):
    p, doc, blob = plain(tmp_path)
    doc["extensionsRequired"] = ["KHR_made_up"]
    path = save(tmp_path, "req.gltf", doc, [({"byteLength": len(blob)}, blob)])
    assert_one_line_error(run_cli("info", path), "req.gltf", "requires glTF extension KHR_made_up")


def test_corrupt_compressed_data_is_one_line(tmp_path):
    p, doc, blob = plain(tmp_path)
    view = len(doc["bufferViews"])
    doc["bufferViews"].append({"buffer": 1, "byteOffset": 0, "byteLength": 64})
    prim = doc["meshes"][0]["primitives"][0]
    prim["extensions"] = {"KHR_draco_mesh_compression": {"bufferView": view, "attributes": {"POSITION": 0}}}
    path = save(tmp_path, "bad.gltf", doc, [({"byteLength": len(blob)}, blob), ({"byteLength": 64}, bytes(range(64)))])
    assert_one_line_error(run_cli("info", path), "bad.gltf", "Draco decoder")


def _crash(_):
    os.kill(os.getpid(), signal.SIGSEGV)


def _spin(_):
    while True:
        pass


def _answer(x):
    return np.arange(x)


def test_isolated_decoders_survive_crashes_and_hangs(tmp_path):
    np.testing.assert_array_equal(run_isolated(_answer, 5, model=tmp_path / "m", what="test"), np.arange(5))
    with pytest.raises(ModelError, match="crashed on this file .SIGSEGV"):
        run_isolated(_crash, None, model=tmp_path / "m", what="test decoder")
    with pytest.raises(ModelError, match="took more than 0.5 s"):
        run_isolated(_spin, None, model=tmp_path / "m", what="test decoder", timeout=0.5)
    with pytest.raises(ModelError, match="cannot decode this file .ZeroDivisionError"):
        run_isolated(lambda _: 1 / 0, None, model=tmp_path / "m", what="test decoder")


def test_unlit_material_draws_its_base_colour(tmp_path):
    import viewer

    p, doc, blob = plain(tmp_path)
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.0, 0.0, 1.0]},
                         "extensions": {"KHR_materials_unlit": {}}, "doubleSided": True}]
    doc["meshes"][0]["primitives"][0]["material"] = 0
    doc["extensionsUsed"] = ["KHR_materials_unlit"]
    path = save(tmp_path, "unlit.gltf", doc, [({"byteLength": len(blob)}, blob)])
    character = viewer.load(path)
    assert character.model.materials[0].unlit
    assert "KHR_materials_unlit" in character.model.source["extensions"]["supported"]
    image = viewer.render(character, character.pose(clip="none"), (160, 240), yaw=0, pitch=0, grid=False,
                          shadow=False, background=(0, 0, 0), msaa=0)
    drawn = image[image.max(axis=2) > 0]
    assert len(drawn) > 200
    # linear 0.5 on screen is 0.5 ** (1 / 2.2) = 186 / 255 wherever the quad is, whatever the light
    assert np.all(np.abs(drawn[:, 0].astype(int) - 186) <= 2) and drawn[:, 1:].max() <= 2
