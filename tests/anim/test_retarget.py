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


@pytest.mark.slow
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
    assert abs(m["floor"]["offset_share"]) < 0.05  # stands where the source stands, neither floats nor sinks


@pytest.mark.slow
@pytest.mark.parametrize("target", ["assets/skater.glb", "gltf/khronos/CesiumMan.glb", "gltf/threejs/Xbot.glb",
                                    "gltf/khronos/RiggedFigure.glb", "gltf/threejs/RobotExpressive.glb"])
def test_cmu_walk_stands_on_each_targets_floor(target):
    """CMU 01_01 (its rest hangs about the origin, legs splayed): the target's lowest vertex over the
    clip, as a share of its height, within 5% of the source's lowest joint's (it floated 0.4-0.6 of
    its height up, the hips lifted by the source's standing height)."""
    from viewer.anim.retarget_measures import floor_offset, lowest_and_height
    from viewer.api import attach_motion

    src = load(shared_model("bvh/01_01.bvh"))
    tgt = load(ROOT / target if target.startswith("assets") else shared_model(target))
    clip = tgt.clip(attach_motion(tgt, str(src.path)))
    times = np.linspace(0.0, clip.duration, 200)
    f = floor_offset(lowest_and_height(src, src.clips[0], times + src.clips[0].start),
                     lowest_and_height(tgt, clip, times))
    assert f["source_points"] == "joints" and f["target_points"] == "vertices"
    assert abs(f["source_share"]) < 0.02  # the walk's toes touch the floor
    assert abs(f["offset_share"]) < 0.05, f



def _rig(leg: float, hips_at_origin: bool = False, splay_deg: float = 0.0):
    """A stick humanoid facing +Z (left at +X): hips, spine, chest, neck, head; clavicle, upper arm,
    forearm, hand per side (T-pose); thigh, shin, foot, toe per side, the toes its lowest joints.
    ``hips_at_origin``: the rest hangs about the origin as a BVH's does (its root OFFSET 0 0 0),
    else it stands with its toes on y = 0; ``splay_deg``: the legs' rest turned out sideways (CMU's
    rest legs are, by about 20 degrees), its motion standing them straight."""
    from viewer.anim.skeleton import Skeleton

    ankle = 0.08
    sin, cos = np.sin(np.radians(splay_deg)), np.cos(np.radians(splay_deg))
    joints = [("Hips", -1, (0.0, 0.0 if hips_at_origin else leg * cos + ankle, 0.0)),
              ("Spine", 0, (0, 0.15, 0)), ("Chest", 1, (0, 0.2, 0)), ("Neck", 2, (0, 0.25, 0)),
              ("Head", 3, (0, 0.1, 0))]
    for side, x in (("Left", 1.0), ("Right", -1.0)):
        base = len(joints)
        joints += [(f"{side}Shoulder", 2, (0.05 * x, 0.2, 0)), (f"{side}Arm", base, (0.12 * x, 0, 0)),
                   (f"{side}ForeArm", base + 1, (0.28 * x, 0, 0)), (f"{side}Hand", base + 2, (0.25 * x, 0, 0))]
    for side, x in (("Left", 1.0), ("Right", -1.0)):
        base = len(joints)
        shin = (0.5 * leg * sin * x, -0.5 * leg * cos, 0)
        joints += [(f"{side}UpLeg", 0, (0.1 * x, 0, 0)), (f"{side}Leg", base, shin),
                   (f"{side}Foot", base + 1, shin), (f"{side}Toe", base + 2, (0, -ankle, 0.12))]
    n = len(joints)
    return Skeleton(tuple(j[0] for j in joints), np.array([j[1] for j in joints]),
                    np.array([j[2] for j in joints], float), np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), np.ones((n, 3)))


def _squat_clip(skel, splay_deg: float = 0.0):
    """Legs stood straight (``splay_deg`` undone), knees bending to 60 degrees and back while the hips
    walk along +Z, the hips' height in the clip's world keeping the lowest joint on the floor (y = 0)
    whatever the rest pose's height."""
    from viewer.anim import quat
    from viewer.anim.clip import Channel, build_clip

    t = np.linspace(0.0, 2.0, 41)
    angle = np.radians(30.0) * 0.5 * (1.0 - np.cos(np.pi * t))
    x, z = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
    chans = []
    for side, sign in (("Left", -1.0), ("Right", 1.0)):
        up, knee = skel.index(f"{side}UpLeg"), skel.index(f"{side}Leg")
        straight = quat.from_axis_angle(z, np.full_like(t, sign * np.radians(splay_deg)))
        chans += [Channel(up, "rotation", "LINEAR", t, quat.multiply(quat.from_axis_angle(x, -angle), straight)),
                  Channel(knee, "rotation", "LINEAR", t, quat.from_axis_angle(x, 2.0 * angle))]
    hips = np.stack([np.zeros_like(t), np.zeros_like(t), 0.4 * t], -1)
    bent = evaluate(skel, [], build_clip("bend", chans + [Channel(0, "translation", "LINEAR", t, hips)]), t).world
    hips[:, 1] = -bent[:, :, 1, 3].min(axis=1)  # the lowest joint on the floor
    return build_clip("squat", chans + [Channel(0, "translation", "LINEAR", t, hips)])


def _lowest_share(skel, clip, times) -> float:
    from viewer.anim.retarget import rest_world

    world = evaluate(skel, [], clip, times).world
    return float(world[:, :, 1, 3].min() / np.ptp(rest_world(skel)[:, 1, 3]))


@pytest.mark.parametrize("at_origin, splay", [(False, 0.0), (True, 0.0), (True, 30.0), (False, 30.0)])
def test_retargeted_lowest_point_keeps_the_sources_share_of_height(at_origin, splay):
    """A short-legged source (its rest standing, or at the origin like a BVH's; its rest legs straight or
    splayed) squatting on the floor, onto a long-legged target standing straight in its rest: the
    target's lowest joint over the clip sits at the source's share of height (0), neither floating by
    the source's rest height or by the height its splayed rest legs lack, nor sunk."""
    src, tgt = _rig(0.7, at_origin, splay), _rig(1.0)
    clip = _squat_clip(src, splay)
    baked = retarget(src, clip, tgt, build_map(src, tgt))
    times = np.linspace(0.0, clip.duration, 41)
    want = _lowest_share(src, clip, times)
    assert abs(want) < 1e-9
    assert abs(_lowest_share(tgt, baked, times) - want) < 0.05
