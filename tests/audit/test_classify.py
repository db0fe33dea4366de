"""Reader lines -> finding codes: one real line of each kind, as the readers write them."""

from __future__ import annotations

import pytest

from tests.audit.defects import chain
from viewer.audit.classify import error_code, warning_findings

WARNINGS = [
    ("image 0 not loaded: no such file: Textures/BaseColor_Cube.png; drawn untextured", "warn.texture"),
    ("texture 'Kd' not loaded: 'wal67ar_small.jpg' is not in the model's folder; drawn untextured", "warn.texture"),
    ("BVH units: cmu (guessed: the rest skeleton is 26.07 units tall); 1 unit = 0.0564444 m (--units to change)",
     "warn.units"),
    ("MOTION declares 100 frames but holds 99 complete ones", "warn.truncated"),
    ("animation stack 'Take 001' animates nothing; skipped", "warn.empty-clip"),
    ("SkinWeights 'joint3' names frame 'joint3', which does not exist; ignored", "warn.reference"),
    ("material 'Skin' is not defined; drawn grey", "warn.reference"),
    ("mesh 0 primitive 0 uses mode LINES; only triangles are drawn", "warn.unsupported"),
    ("some nodes do not inherit their parent's scale in the usual way; drawn as FBX defines", "warn.inherit"),
    ("something no rule knows", "warn.other"),
]


@pytest.mark.parametrize("line, code", WARNINGS)
def test_reader_warnings_get_their_codes(line, code):
    assert [f.code for f in warning_findings([line])] == [code]


def test_counted_warnings_are_left_to_the_skin_checks():
    assert warning_findings(["752 vertices had weights not summing to 1; renormalised",
                             "20 skinned vertices had no weight; bound to their skin's first joint"]) == []


def test_load_errors_get_their_codes(tmp_path):
    assert error_code("a.glb: animation 0 channel 1: input times are not strictly increasing (key 2)") == \
        "clip.keys-order"
    assert error_code("a.glb: requires glTF extension EXT_x, which this viewer does not support") == \
        "material.extension"
    assert error_code("a.glb: no such file: a.bin") == "load.error"
    path = tmp_path / "a.glb"
    chain().save_glb(path)  # accessors: POSITION, JOINTS, WEIGHTS, indices, inverse binds, the clip's input, output
    line = "a.glb: accessor {} contains NaN or infinite values (element 0)"
    assert error_code(line.format(0), str(path)) == "load.error"
    assert {error_code(line.format(k), str(path)) for k in (5, 6)} == {"clip.nan"}
