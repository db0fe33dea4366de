"""Morphed (and skinned) world positions against three.js's GLTFLoader + AnimationMixer in node."""

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.io.threejs import run_script
from viewer.api import Character
from viewer.io import load

pytestmark = pytest.mark.oracle  # three.js in node

REL = 1e-4  # of the model's size (the bar)

CASES = [  # (model, clip index, fractions of the clip's length)
    ("khronos/SimpleMorph/SimpleMorph.gltf", 0, (0.0, 0.3, 0.61, 0.9)),
    ("khronos/AnimatedMorphCube/AnimatedMorphCube.gltf", 0, (0.0, 0.27, 0.5, 0.83)),
    ("threejs/Horse.glb", 0, (0.0, 0.13, 0.42, 0.77, 0.95)),
    ("threejs/RobotExpressive.glb", 0, (0.0, 0.35, 0.8)),
    ("threejs/RobotExpressive.glb", 12, (0.2, 0.6)),
]


def ours(character, clip: int, t: float, **options) -> dict:
    """(node, primitive) -> (V, 3) world positions from the API's pose arrays."""
    pose = character.pose(clip, t, **options)
    parts = np.split(pose.positions, np.cumsum(pose.counts)[:-1])
    keys = [(m.source_node, pi) for m in sorted(character.model.meshes, key=lambda m: m.source_node)
            if m.skin is not None or m.target_count for pi in range(len(m.primitives))]
    assert len(keys) == len(parts)
    return dict(zip(keys, parts, strict=True))


def theirs(path, clip: int, times, tmp_path, extra=()) -> list[dict]:
    info, data = run_script("gltf_pose.mjs", [path, f"#{clip}", *times, *extra], tmp_path)
    out, at = [], 0
    for _ in info["times"]:
        frame = {}
        for m in info["meshes"]:
            n = 3 * m["vertices"]
            frame[(m["node"], m["primitive"])] = data[at:at + n].reshape(-1, 3)
            at += n
        out.append(frame)
    assert at == len(data)
    return out


def size_of(model) -> float:
    p = np.concatenate([prim.positions for m in model.meshes for prim in m.primitives])
    return float(np.linalg.norm(p.max(0) - p.min(0)))


@pytest.mark.parametrize(("rel", "clip", "fractions"), CASES)
def test_morphed_positions_match_threejs(tmp_path, rel, clip, fractions):
    path = shared_model(f"gltf/{rel}")
    character = Character(load(path))
    length = character.model.clips[clip].duration
    times = [round(f * length, 4) for f in fractions]
    reference = theirs(path, clip, times, tmp_path)
    bar = REL * size_of(character.model)
    for t, frame in zip(times, reference, strict=True):
        mine = ours(character, clip, t)
        assert mine
        for key, p in mine.items():
            err = float(np.abs(p - frame[key]).max())
            assert err <= bar, f"{rel} at {t} s, node/primitive {key}: {err:.3g} > {bar:.3g}"
    # the comparison means something: the morphed meshes move far more than the bar over the clip
    first = ours(character, clip, times[0])
    last = ours(character, clip, times[-1])
    assert max(float(np.abs(first[k] - last[k]).max()) for k in first) > 100 * bar


def test_weights_set_by_hand_match_threejs(tmp_path):
    """RobotExpressive's faces (Head: Angry, Surprised, Sad) set by hand over a clip, as the panel does."""
    path = shared_model("gltf/threejs/RobotExpressive.glb")
    character = Character(load(path))
    head = next(m for m in character.model.meshes if m.name == "Head")
    weights = {"Angry": 0.7, "Surprised": 1.0, "Sad": 0.35}
    extra = [f"w:{head.source_node}:{head.target_names.index(k)}:{v}" for k, v in weights.items()]
    (frame,) = theirs(path, 12, [0.9], tmp_path, extra)
    mine = ours(character, 12, 0.9, morph={f"Head:{k}": v for k, v in weights.items()})
    neutral = ours(character, 12, 0.9)
    bar = REL * size_of(character.model)
    for key, p in mine.items():
        assert float(np.abs(p - frame[key]).max()) <= bar, key
    assert max(float(np.abs(mine[k] - neutral[k]).max()) for k in mine) > 100 * bar


@pytest.mark.parametrize("interp", ["CUBICSPLINE", "LINEAR", "STEP"])
def test_skinned_and_morphed_chain_matches_threejs(tmp_path, interp):
    """Morph, then skin: a tube on a bending chain with five targets (three.js skins four influences)."""
    from tests.render.models import morph_chain_model

    path = tmp_path / "chain.glb"
    morph_chain_model(path, influences=4, interp=interp)
    character = Character(load(path))
    times = [0.0, 0.17, 0.55, 0.93]
    reference = theirs(path, 0, times, tmp_path)
    bar = REL * size_of(character.model)
    for t, frame in zip(times, reference, strict=True):
        for key, p in ours(character, 0, t).items():
            err = float(np.abs(p - frame[key]).max())
            assert err <= bar, f"{interp} at {t} s: {err:.3g} > {bar:.3g}"
