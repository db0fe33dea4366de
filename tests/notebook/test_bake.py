"""bake: every clip with the widget's options, through the exporter; the chosen clip first; what plays
(the shake here) is in the keys."""

from __future__ import annotations

import numpy as np

import viewer
from tests.conftest import ROOT
from viewer.notebook.bake import bake

SKATER = ROOT / "assets" / "skater.glb"


def test_the_chosen_clip_comes_first_and_spans_its_schedule():
    character = viewer.load(SKATER)
    baked = bake(character, "walk", {"loop": "loop"})
    assert baked.clips[0]["name"] == "walk" and len(baked.clips) == len(character.clips)
    walk = character.model.clip("walk")
    info = baked.clips[0]
    assert abs(info["end"] - walk.duration) < 1e-6 and abs(info["length"] - (info["end"] - info["start"])) < 1e-12


def test_the_baked_clip_carries_the_options(tmp_path):
    character = viewer.load(SKATER)
    options = {"loop": "loop", "shake": {"amplitude": 0.5}}
    path = tmp_path / "shaken.glb"
    path.write_bytes(bake(character, "idle", options, names=["idle"]).glb)
    baked = viewer.load(path)
    t = 1.0
    want = character.pose("idle", time=t, **options).world
    plain = character.pose("idle", time=t, loop="loop").world
    got = baked.pose("idle", time=t).world
    assert np.abs(want - plain).max() > 1e-3  # the shake moves something
    np.testing.assert_allclose(got, want, atol=2e-2)  # keys at 30 fps, linear between


def test_a_model_without_clips_is_the_model_alone(tmp_path):
    character = viewer.load(SKATER)
    character.model.clips = []
    baked = bake(character, None, {})
    assert baked.clips == [] and baked.glb[:4] == b"glTF"


def test_a_clip_that_starts_late_says_its_start_end_and_length():
    # Xbot's sad_pose keys 0.033 to 0.067: Clip.duration (the last key) is its end, not its length
    from tests.conftest import shared_model

    character = viewer.load(shared_model("gltf/threejs/Xbot.glb"))
    clip = character.model.clip("sad_pose")
    info = bake(character, "sad_pose", {"loop": "loop"}, names=["sad_pose"]).clips[0]
    assert abs(info["start"] - clip.start) < 1e-6 and clip.start > 0.03
    assert abs(info["end"] - clip.duration) < 1e-6
    assert abs(info["length"] - (clip.duration - clip.start)) < 1e-6
    assert "duration" not in info  # one word, one meaning: Clip.duration is a time, not a span
