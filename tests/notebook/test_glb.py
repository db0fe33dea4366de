"""glb.split / join / merge_animations: the merged file reads back (viewer's glTF reader and pygltflib)
with every clip, each keyed as it was alone."""

from __future__ import annotations

import numpy as np
import pygltflib
import pytest

import viewer
from tests.conftest import ROOT
from viewer.notebook import glb
from viewer.notebook.bake import bake


def test_split_join_round_trip():
    doc, blob = glb.split(glb.join({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 5}]}, b"12345"))
    assert doc["asset"]["version"] == "2.0" and blob == b"12345\0\0\0"
    with pytest.raises(ValueError):
        glb.split(b"glTF" + b"\0" * 8)


def test_merged_clips_read_back_as_they_were_baked(tmp_path):
    character = viewer.load(ROOT / "assets" / "skater.glb")
    baked = bake(character, None, {"loop": "loop"})
    path = tmp_path / "all.glb"
    path.write_bytes(baked.glb)
    names = [c.name for c in character.clips]
    assert [c["name"] for c in baked.clips] == names
    doc = pygltflib.GLTF2().load(str(path))
    assert [a.name for a in doc.animations] == names and len(doc.buffers) == 1
    again = viewer.load(path)
    assert [c.name for c in again.clips] == names
    for info in baked.clips:  # each clip alone through the exporter poses as in the merged file
        alone = bake(character, info["name"], {"loop": "loop"}, names=[info["name"]])
        (tmp_path / "one.glb").write_bytes(alone.glb)
        one = viewer.load(tmp_path / "one.glb")
        t = info["start"] + 0.4 * info["length"]
        a = again.pose(info["name"], time=t).world
        b = one.pose(info["name"], time=t).world
        np.testing.assert_allclose(a, b, atol=1e-6)
