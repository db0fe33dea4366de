"""The runtime's bound on how far a model's poses reach (io/model_checks.py): tight enough that deep
chains open, still refusing what would overflow.

The worst case multiplies each level's largest scale into its children, so it must not inflate a
level that does not scale (a deep FBX rig's unit scale keys once doubled per level: a 30-node chain
was "beyond 1e10 units"); where it is loose anyway, the model's actual extents at its keys decide.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.io.fbx_ascii import fbx74_rotating_chain
from viewer.anim.pose import evaluate
from viewer.errors import ModelError
from viewer.io import load
from viewer.io.gltf_writer import GltfWriter
from viewer.io.model_checks import MAX_EXTENT, _world_bounds


@pytest.mark.parametrize("depth", [30, 60])
def test_a_deep_fbx_chain_with_keys_on_every_node_opens(tmp_path, depth):
    path = tmp_path / "chain.fbx"
    path.write_text(fbx74_rotating_chain(depth))
    model = load(path)
    assert {t.path for t in model.clips[0].tracks} == {"translation", "rotation", "scale"}
    scale, translation = _world_bounds(model)
    assert scale.max() == pytest.approx(1.0)  # unit scale keys bound themselves: no doubling per level
    world = evaluate(model.skeleton, [], model.clips[0], np.linspace(0, 2, 9)).world
    reach = np.linalg.norm(world[..., :3, 3], axis=-1).max()
    # depth steps of 10 m (the default unit: 100 cm), the pivots' swing and a cubic's allowance on top
    assert reach <= translation.max() <= 1.5 * depth * 10


def scale_chain(path, pairs: int, interpolation: str, up: float = 10.0):
    """``pairs`` of nodes 1 m apart, a triangle on the last: in each pair the first scales 1 -> up
    and the second 1 -> 1 / up at t = 1, so the keys' poses never scale the chain."""
    w = GltfWriter()
    tri = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]], np.float32)
    mesh = w.mesh([{"attributes": {"POSITION": w.accessor(tri, min_max=True)},
                    "indices": w.accessor(np.array([0, 1, 2], np.uint16))}])
    child, channels = w.node("leaf", mesh=mesh, translation=[0, 1, 0]), []
    for k in reversed(range(2 * pairs)):
        child = w.node(f"n{k}", children=[child], translation=[0, 1, 0])
        s = up if k % 2 == 0 else 1 / up
        channels.append((child, "scale", np.array([0.0, 1.0]), np.array([[1, 1, 1], [s, s, s]], np.float32),
                         interpolation))
    w.scene([child])
    w.animation("counter", channels)
    w.save_glb(path)
    return path


def test_a_chain_whose_worst_case_is_loose_opens_on_its_actual_extents(tmp_path):
    model = load(scale_chain(tmp_path / "step.glb", 12, "STEP"))  # worst case ~16^12: beyond 1e10
    scale, translation = _world_bounds(model)
    assert (translation + scale).max() > MAX_EXTENT
    world = evaluate(model.skeleton, [], model.clips[0], [0.0, 0.5, 1.0, 2.0]).world
    assert np.abs(world).max() < 1000  # each pair undoes its scale: about 11 m a pair, 12 pairs


def test_a_chain_that_really_goes_beyond_is_refused(tmp_path):
    # linear: halfway, each pair scales by 5.5 x 0.55, about 3; 24 pairs: 3^24 ~ 3e11 at t = 0.5
    with pytest.raises(ModelError, match="beyond 1e"):
        load(scale_chain(tmp_path / "linear.glb", 24, "LINEAR"))
