"""The engine and morph weights: the kernel path samples animated weights beside the kernel (and
runs with default weights), hand-set weights hold over both paths."""

import numpy as np
import pytest

from tests.render.models import chain_model, morph_chain_model
from viewer.io import load
from viewer.playback.engine import Engine
from viewer.playback.state import AnimState


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    path = tmp_path_factory.mktemp("m") / "chain.glb"
    morph_chain_model(path, influences=4, interp="LINEAR")
    return load(path)


def test_kernel_path_samples_animated_weights_beside_the_kernel(chain):
    pytest.importorskip("numba")
    engine = Engine(chain, AnimState())
    assert engine.kernel.unsupported(engine.resolve(0.3)) is None
    fast = engine.evaluate(0.3, draw_only=True)
    assert engine.route == "kernel"
    np.testing.assert_allclose(fast.morph_weights, engine.evaluate(0.3).morph_weights, atol=1e-12)


def test_without_weights_channels_the_kernel_runs_and_the_default_weights_hold(tmp_path):
    pytest.importorskip("numba")
    vertices = load_chain(tmp_path).meshes[0].primitives[0].vertex_count
    w = chain_model(6)
    delta = np.tile([[0.05, 0.0, 0.0]], (vertices, 1)).astype(np.float32)
    w.doc.meshes[0].primitives[0].targets = [{"POSITION": w.accessor(delta)}]
    w.doc.meshes[0].weights = [0.4]
    path = tmp_path / "static_weights.glb"
    w.save_glb(path)
    model = load(path)
    engine = Engine(model, AnimState())
    assert engine.kernel.unsupported(engine.resolve(0.3)) is None
    pose = engine.evaluate(0.3, draw_only=True)
    assert engine.route == "kernel"
    np.testing.assert_array_equal(pose.morph_weights, [[0.4]])


def load_chain(tmp_path):
    path = tmp_path / "plain.glb"
    chain_model(6, path=path)
    return load(path)


def test_hand_set_weights_hold_on_both_paths(chain):
    slot = chain.morph_slot(chain.meshes[0].name, "shape2")
    st = AnimState(morph_overrides={slot: 0.9})
    engine = Engine(chain, st)
    for draw_only in (False, True):
        pose = engine.evaluate(0.6, draw_only=draw_only)
        assert pose.morph_weights[0, slot] == 0.9
    free = Engine(chain, AnimState()).evaluate(0.6).morph_weights[0]
    got = engine.evaluate(0.6).morph_weights[0]
    others = np.arange(len(free)) != slot
    np.testing.assert_array_equal(got[others], free[others])
