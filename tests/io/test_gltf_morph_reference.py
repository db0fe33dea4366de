"""Morphed, skinned positions against the naive evaluator (tests/gltf_reference.py: json + struct,
one vertex at a time, every influence set): the check that needs no node, and the one that sees
influences 5-8 exactly (three.js skins four)."""

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.gltf_reference import Reference
from tests.render.models import morph_chain_model
from viewer.api import Character
from viewer.io import load

REL = 1e-4


def compare(path, clip, times, overrides=None, morph=None):
    character, ref = Character(load(path)), Reference(path)
    p = np.concatenate([prim.positions for m in character.model.meshes for prim in m.primitives])
    bar = REL * float(np.linalg.norm(p.max(0) - p.min(0)))
    for t in times:
        mine = character.pose(clip, t, **({"morph": morph} if morph else {})).positions
        theirs = ref.posed_positions(clip, t, overrides)
        assert mine.shape == theirs.shape
        err = float(np.abs(mine - theirs).max())
        assert err <= bar, f"{path.name} at {t} s: {err:.3g} > {bar:.3g}"


@pytest.mark.parametrize(("rel", "times"), [
    ("khronos/SimpleMorph/SimpleMorph.gltf", (0.0, 1.3, 2.9)),
    ("khronos/AnimatedMorphCube/AnimatedMorphCube.gltf", (0.0, 1.1, 3.7)),
    ("threejs/Horse.glb", (0.0, 0.21, 0.66, 1.3)),
])
def test_shared_morph_models(rel, times):
    compare(shared_model(f"gltf/{rel}"), 0, times)


def test_robot_faces_by_hand():
    path = shared_model("gltf/threejs/RobotExpressive.glb")
    ref = Reference(path)  # the node drawing the mesh "Head" (a bone is called Head too)
    head = next(i for i, n in enumerate(ref.nodes) if "mesh" in n and ref.j["meshes"][n["mesh"]].get("name") == "Head")
    compare(path, 12, (0.4,), overrides={head: {0: 0.6, 1: 1.0}}, morph={"Head:Angry": 0.6, "Head:Surprised": 1})


@pytest.mark.parametrize("interp", ["STEP", "LINEAR", "CUBICSPLINE"])
def test_eight_influences_and_morphs_on_a_bending_chain(tmp_path, interp):
    path = tmp_path / "chain.glb"
    morph_chain_model(path, influences=8, interp=interp)
    compare(path, 0, (0.0, 0.27, 0.64, 1.0))
