"""Retargeting: a skeleton onto itself is the identity; onto other rigs limb directions agree."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import ROOT, shared_model
from viewer.anim.pose import evaluate
from viewer.anim.retarget import bake_times, retarget, swing
from viewer.io import load
from viewer.playback.bone_map import build_map
from viewer.playback.motion import add_motion, skin_keep


def test_swing_turns_a_onto_b():
    rng = np.random.default_rng(2)
    for _ in range(20):
        a, b = rng.normal(size=3), rng.normal(size=3)
        r = swing(a, b)
        assert np.allclose(r @ (a / np.linalg.norm(a)), b / np.linalg.norm(b), atol=1e-9)
        assert np.allclose(r @ r.T, np.eye(3), atol=1e-9)


def test_onto_itself_reproduces_the_clip():
    model = load(ROOT / "assets" / "skater.glb")
    skel, keep = model.skeleton, skin_keep(model)
    clip = model.clip("walk")
    baked = retarget(skel, clip, skel, build_map(skel, skel, keep, keep))
    times = bake_times(clip)
    want = evaluate(skel, [], clip, times).world
    got = evaluate(skel, [], baked, times - clip.start).world
    mapped = sorted(build_map(skel, skel, keep, keep).pairs)
    assert np.abs(got[:, mapped, :3, 3] - want[:, mapped, :3, 3]).max() < 1e-6


@pytest.mark.parametrize("source", ["bvh/01_01.bvh", "fbx/mixamo.fbx"])
@pytest.mark.parametrize("target", ["assets/skater.glb", "gltf/khronos/CesiumMan.glb", "gltf/threejs/Xbot.glb"])
def test_shared_motion_on_each_target_without_a_hand_written_map(source, target):
    from viewer.cli.retarget_report import measure

    src = load(shared_model(source))
    tgt = load(ROOT / target if target.startswith("assets") else shared_model(target))
    from viewer.api import attach_motion

    name = attach_motion(tgt, str(src.path))
    clip, _ = add_motion(tgt, src)
    assert clip.name == name and tgt.clip(name) is not None
    m = measure(src, tgt, name, frames=600)
    assert m["coverage"] >= 0.9
    assert m["mean_limb_angle_deg"] < 10.0
    for side in m["foot_skate"].values():
        assert side["locked_cm_s"] <= side["raw_cm_s"] / 3.0
