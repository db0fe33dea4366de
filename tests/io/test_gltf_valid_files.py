"""Valid glTF files the spec allows and the reader once refused: a document with nothing in it, a
buffer nothing reads, a percent-encoded data URI, integers written as 2.0, GLB chunks padded
otherwise than the buffer's byteLength says. Each is read as the spec allows, posing as the plain
file does."""

from __future__ import annotations

import base64
import json
import struct
import urllib.parse

import numpy as np
import pytest

from tests.conftest import run_cli
from tests.io.synthetic import two_joint_skin
from tests.io.test_bad_input import assert_one_line_error
from viewer.anim.pose import evaluate
from viewer.errors import ModelError
from viewer.io import load
from viewer.io.gltf_document import CHUNK_BIN, CHUNK_JSON


def posed(path) -> np.ndarray:
    """The skin's vertices' joints' world matrices half-way through the clip: what a reader decides."""
    model = load(path)
    return evaluate(model.skeleton, model.skins, model.clips[0], [0.5]).palettes[0]


@pytest.fixture
def reference(tmp_path):
    path = tmp_path / "plain.glb"
    two_joint_skin().save_glb(path)
    return posed(path)


def gltf_doc(tmp_path) -> dict:
    """The two-joint skin as .gltf JSON, its buffer a base64 data URI."""
    path = tmp_path / "doc.gltf"
    two_joint_skin().save_gltf(path, embed=True)
    return json.loads(path.read_text())


def write(tmp_path, doc: dict, name="m.gltf"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


# -- a document with no scene and no nodes --------------------------------------------------------

def test_an_empty_document_is_described_and_has_nothing_to_show(tmp_path):
    path = write(tmp_path, {"asset": {"version": "2.0"}}, "empty.gltf")
    info = run_cli("info", path)
    assert info.returncode == 0, info.stderr
    assert "nodes: 0" in info.stdout and info.stderr == ""
    described = json.loads(run_cli("info", "--json", path).stdout)
    assert (described["nodes"], described["scenes"], described["meshes"]) == (0, [], [])
    for command in (("pose", "--out", tmp_path / "p.npz"), ("shot", "--out", tmp_path / "s.png", "--size", "32x32")):
        assert_one_line_error(run_cli(command[0], path, *command[1:]), "empty.gltf", "nothing to show")


def test_the_api_says_an_empty_document_has_nothing_to_show(tmp_path):
    import viewer

    character = viewer.load(write(tmp_path, {"asset": {"version": "2.0"}, "scenes": [{}], "scene": 0}))
    assert character.joint_names == [] and character.clips == []
    with pytest.raises(ModelError, match="nothing to show"):
        character.pose()


# -- buffers ---------------------------------------------------------------------------------------

def test_a_buffer_without_uri_that_nothing_reads_is_fine(tmp_path, reference):
    doc = gltf_doc(tmp_path)
    doc["buffers"].append({"byteLength": 64})  # a .gltf has no binary chunk for it: valid while unread
    np.testing.assert_array_equal(posed(write(tmp_path, doc)), reference)


def test_reading_a_buffer_without_data_is_one_error_line(tmp_path):
    doc = gltf_doc(tmp_path)
    doc["buffers"].append({"byteLength": 4096})
    doc["bufferViews"][0]["buffer"] = 1
    assert_one_line_error(run_cli("info", write(tmp_path, doc)), "m.gltf", "reads buffer 1, which has no uri")


def test_a_percent_encoded_data_uri_is_read(tmp_path, reference):
    """RFC 2397: without ;base64 the data are URL-encoded octets."""
    doc = gltf_doc(tmp_path)
    data = base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1])
    for media in ("application/octet-stream", "application/gltf-buffer", ""):
        doc["buffers"][0]["uri"] = f"data:{media}," + urllib.parse.quote_from_bytes(data)
        np.testing.assert_array_equal(posed(write(tmp_path, doc)), reference)


# -- numbers ---------------------------------------------------------------------------------------

def floats_for_ints(value):
    """Every integer of the JSON written as a float (2 -> 2.0), as some writers print numbers."""
    if isinstance(value, bool):
        return value
    if isinstance(value, int):
        return float(value)
    if isinstance(value, list):
        return [floats_for_ints(v) for v in value]
    if isinstance(value, dict):
        return {k: floats_for_ints(v) for k, v in value.items()}
    return value


def test_integers_written_as_floats_are_integers(tmp_path, reference):
    doc = floats_for_ints(gltf_doc(tmp_path))
    assert doc["accessors"][0]["componentType"] == 5126.0
    np.testing.assert_array_equal(posed(write(tmp_path, doc)), reference)


def test_a_fraction_where_an_integer_is_required_is_refused(tmp_path):
    doc = gltf_doc(tmp_path)
    doc["accessors"][0]["count"] = 2.5
    assert_one_line_error(run_cli("info", write(tmp_path, doc)), "m.gltf", "accessors[0].count", "expected an integer")


# -- GLB chunks ------------------------------------------------------------------------------------

def split_glb(data: bytes) -> tuple[dict, bytes]:
    json_len = struct.unpack_from("<I", data, 12)[0]
    bin_len = struct.unpack_from("<I", data, 20 + json_len)[0]
    return json.loads(data[20:20 + json_len]), data[28 + json_len:28 + json_len + bin_len]


def glb(doc: dict, blob: bytes, pad_json: bool = True) -> bytes:
    """A GLB of ``doc`` and ``blob`` as they are: the binary chunk unpadded, the JSON padded or not."""
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4) if pad_json else b""
    body = struct.pack("<II", len(text), CHUNK_JSON) + text + struct.pack("<II", len(blob), CHUNK_BIN) + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


@pytest.mark.parametrize("extra", [1, 2, 3, 4, 9])
def test_a_binary_chunk_longer_than_the_buffer_is_read(tmp_path, reference, extra):
    doc, blob = split_glb(two_joint_skin().glb_bytes())
    path = tmp_path / "long.glb"
    path.write_bytes(glb(doc, blob + b"\0" * extra))
    np.testing.assert_array_equal(posed(path), reference)


@pytest.mark.parametrize("short", [1, 2, 3])
def test_a_byte_length_that_counts_padding_the_chunk_lacks_is_read(tmp_path, reference, short):
    doc, blob = split_glb(two_joint_skin().glb_bytes())
    doc["buffers"][0]["byteLength"] = len(blob) + short
    path = tmp_path / "short.glb"
    path.write_bytes(glb(doc, blob))
    np.testing.assert_array_equal(posed(path), reference)


def test_a_binary_chunk_short_by_more_than_padding_is_truncated(tmp_path):
    doc, blob = split_glb(two_joint_skin().glb_bytes())
    doc["buffers"][0]["byteLength"] = len(blob) + 4
    path = tmp_path / "t.glb"
    path.write_bytes(glb(doc, blob))
    assert_one_line_error(run_cli("info", path), "t.glb", "buffer 0 is truncated")


@pytest.mark.parametrize("pad", range(4))
def test_an_unpadded_json_chunk_is_read(tmp_path, reference, pad):
    doc, blob = split_glb(two_joint_skin().glb_bytes())
    doc["asset"]["generator"] = "x" * pad  # every JSON length modulo 4
    path = tmp_path / "unpadded.glb"
    path.write_bytes(glb(doc, blob, pad_json=False))
    np.testing.assert_array_equal(posed(path), reference)
