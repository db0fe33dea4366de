"""Automatic humanoid bone mapping: names, sides, geometry on the bundled character and the shared rigs."""

from __future__ import annotations

import pytest

from tests.conftest import ROOT, shared_model
from viewer.io import load
from viewer.playback.bone_map import SLOTS, analyse, build_map, name_side, name_slot, normalise
from viewer.playback.motion import skin_keep


@pytest.mark.parametrize("name, side, slot", [
    ("mixamorig:LeftForeArm", "left", "lowerarm"), ("RightUpLeg", "right", "upperleg"),
    ("thigh_l", "left", "upperleg"), ("upperarm_r", "right", "upperarm"), ("Foot.L", "left", "foot"),
    ("LHipJoint", "left", None), ("J_Bip_L_Hand", "left", "hand"), ("clavicle_r", "right", "shoulder"),
    ("Hips", None, "hips"), ("neck_joint_1", None, "neck"), ("DEF-shin.R", "right", "lowerleg"),
])
def test_names_say_side_and_slot(name, side, slot):
    assert name_side(name) == side
    assert name_slot(name) == slot


def test_normalise_drops_namespaces_and_separators():
    assert normalise("mixamorig:LeftHandIndex1") == normalise("LeftHand_Index1") == "lefthandindex1"


def test_bundled_character_fills_every_slot_by_geometry_and_names():
    model = load(ROOT / "assets" / "skater.glb")
    h = analyse(model.skeleton, skin_keep(model))
    names = {slot: model.skeleton.names[j] for slot, j in h.joints.items()}
    assert set(names) == set(SLOTS)
    assert names["left_lowerarm"] == "lowerarm_l" and names["right_foot"] == "foot_r" and names["hips"] == "pelvis"
    assert all(c == 1.0 for c in h.confidence.values())


@pytest.mark.parametrize("rel, hips, left_hand", [
    ("bvh/01_01.bvh", "Hips", "LeftHand"), ("fbx/mixamo.fbx", "mixamorig:Hips", "mixamorig:LeftHand"),
    ("gltf/khronos/CesiumMan.glb", "Skeleton_torso_joint_1", "Skeleton_arm_joint_L__2_"),
    ("gltf/threejs/Xbot.glb", "mixamorig:Hips", "mixamorig:LeftHand"),
])
def test_shared_rigs(rel, hips, left_hand):
    model = load(shared_model(rel))
    h = analyse(model.skeleton, skin_keep(model))
    assert model.skeleton.names[h.joints["hips"]] == hips
    assert model.skeleton.names[h.joints["left_hand"]] == left_hand
    assert h.forward[2] > 0.99  # every one faces +Z once loaded Y up


def test_overrides_replace_and_remove_pairs():
    model = load(ROOT / "assets" / "skater.glb")
    skel = model.skeleton
    bm = build_map(skel, skel, overrides={"hand_l": "hand_r", "head": None})
    assert bm.pairs[skel.index("hand_l")] == skel.index("hand_r") and bm.slot[skel.index("hand_l")] == "file"
    assert skel.index("head") not in bm.pairs
    with pytest.raises(KeyError, match="no source joint named 'nope'"):
        build_map(skel, skel, overrides={"head": "nope"})


@pytest.mark.parametrize("yaw_deg", [0.0, 90.0, 180.0, -135.0])
def test_anonymous_turned_rig_is_mapped_by_geometry_alone(yaw_deg):
    """The bundled skeleton with every name replaced and turned about +Y: the slots (and which side is
    left) come from the geometry, the toes saying where forward is."""
    import dataclasses

    import numpy as np

    from viewer.anim import quat

    model = load(ROOT / "assets" / "skater.glb")
    skel = model.skeleton
    yaw = quat.from_axis_angle(np.array([0.0, 1.0, 0.0]), np.radians(yaw_deg))
    roots = skel.parents < 0
    rot, trans = skel.rest_rotation.copy(), skel.rest_translation.copy()
    rot[roots] = quat.multiply(yaw, rot[roots])
    trans[roots] = quat.rotate(np.broadcast_to(yaw, (roots.sum(), 4)), trans[roots])
    anon = dataclasses.replace(skel, names=tuple(f"bone{j:02d}" for j in range(skel.joint_count)),
                               rest_rotation=rot, rest_translation=trans)
    h = analyse(anon, skin_keep(model))
    for slot, name in (("left_hand", "hand_l"), ("right_foot", "foot_r"), ("left_lowerarm", "lowerarm_l"),
                       ("hips", "pelvis"), ("head", "head"), ("right_toes", "toe_r")):
        assert h.joints[slot] == skel.index(name), slot
    want = quat.rotate(yaw, np.array([0.0, 0.0, 1.0]))
    assert np.allclose(h.forward, want, atol=0.05)
    assert all(0.69 < c < 0.71 for c in h.confidence.values())  # names say nothing
