"""The retargeted clip's name (issue 25): a BVH's take named as its file is "01_01", not
"01_01/01_01", unless the model has a clip of its own by that name; retargeting again replaces it."""

from __future__ import annotations

import dataclasses

from tests.conftest import ROOT, shared_model
from viewer.io import load
from viewer.playback.motion import add_motion


def test_a_take_named_as_its_file_keeps_one_name_unless_it_clashes():
    bvh = load(shared_model("bvh/01_01.bvh"))
    skater = load(ROOT / "assets" / "skater.glb")
    count = len(skater.clips)
    assert add_motion(skater, bvh)[0].name == "01_01"
    assert add_motion(skater, bvh)[0].name == "01_01" and len(skater.clips) == count + 1  # replaced
    other = load(ROOT / "assets" / "skater.glb")
    other.clips[0] = dataclasses.replace(other.clips[0], name="01_01")  # the model's own clip by that name
    assert add_motion(other, bvh)[0].name == "01_01/01_01"
    assert "01_01" in [c.name for c in other.clips]
