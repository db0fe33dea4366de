"""The one deformer (anim/deform.py): morph, then skin, written out here by hand (the weighted sum
of the deltas, then the weighted sum of the palette matrices), for skinned and rigid meshes, with
normals and tangents; the subsampling, the influence limit and DQS against the skinning reference;
and the up-axis guess and the bounds seeing the morph (they ignored it before)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.render.models import tangent_chain_model
from viewer.anim.bounds import animated_bounds
from viewer.anim.clip import MorphChannel, build_clip
from viewer.anim.deform import Deformer
from viewer.anim.pose import evaluate
from viewer.anim.skinning import cpu_skin_dqs, dual_quaternions, limit_influences
from viewer.io import load
from viewer.io.up_axis import rest_points


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    """A tube skinned to a chain (8 influences), 5 morph targets with normal and tangent deltas."""
    path = tmp_path_factory.mktemp("deform") / "chain.glb"
    tangent_chain_model(path)
    return load(path)


def _weights(model, mesh, pose):
    return pose.morph_weights[:, model.skeleton.morph.slots(mesh.node)]


def _by_hand_morph(base, deltas, w):
    """base + sum_t w_t d_t, one row of weights per pose."""
    return np.asarray(base, float)[None] + sum(w[:, t, None, None] * np.asarray(deltas[t], float)
                                               for t in range(len(deltas)))


def _by_hand_blend(model, mesh, prim, pose):
    """Per pose and vertex sum_i w_i palette[j_i]."""
    pal = np.asarray(pose.palettes[mesh.skin], float)  # (N, K, 4, 4)
    return np.einsum("vi,nvirc->nvrc", prim.weights.astype(float), pal[:, prim.joints])


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_a_skinned_mesh_is_morphed_then_skinned(chain):
    mesh, prim = chain.meshes[0], chain.meshes[0].primitives[0]
    pose = evaluate(chain.skeleton, chain.skins, chain.clip("bend"), [0.2, 0.7])
    got = Deformer(chain, pose).primitive(mesh, prim, normals=True, tangents=True)
    w = _weights(chain, mesh, pose)
    assert np.ptp(w, axis=0).max() > 0.05  # two poses, two sets of weights
    m = _by_hand_blend(chain, mesh, prim, pose)
    p = _by_hand_morph(prim.positions, prim.targets.positions, w)
    np.testing.assert_allclose(got.positions, np.einsum("nvij,nvj->nvi", m[..., :3, :3], p) + m[..., :3, 3],
                               atol=1e-5)
    n = _by_hand_morph(prim.normals, prim.targets.normals, w)
    inv_t = np.swapaxes(np.linalg.inv(m[..., :3, :3]), -1, -2)  # the normal matrix
    np.testing.assert_allclose(got.normals, _unit(np.einsum("nvij,nvj->nvi", inv_t, n)), atol=1e-5)
    t = _by_hand_morph(prim.tangents[:, :3], prim.targets.tangents, w)
    np.testing.assert_allclose(got.tangents[..., :3], _unit(np.einsum("nvij,nvj->nvi", m[..., :3, :3], t)),
                               atol=1e-5)
    np.testing.assert_array_equal(got.tangents[..., 3], np.broadcast_to(prim.tangents[:, 3], (2, prim.vertex_count)))


def test_a_rigid_mesh_is_morphed_then_moved_by_its_node(chain):
    mesh = dataclasses.replace(chain.meshes[0], skin=None)
    prim = mesh.primitives[0]
    pose = evaluate(chain.skeleton, chain.skins, chain.clip("bend"), [0.3])
    pose.world[0, mesh.node] = np.diag([2.0, 1.0, -1.0, 1.0])  # scaled and mirrored
    pose.world[0, mesh.node, :3, 3] = (1.0, 2.0, 3.0)
    deformer = Deformer(chain, pose)
    got = deformer.primitive(mesh, prim, normals=True, tangents=True)
    w = _weights(chain, mesh, pose)
    m = pose.world[0, mesh.node]
    p = _by_hand_morph(prim.positions, prim.targets.positions, w)[0]
    np.testing.assert_allclose(got.positions[0], p @ m[:3, :3].T + m[:3, 3], atol=1e-6)
    n = _by_hand_morph(prim.normals, prim.targets.normals, w)[0]
    # the inverse transpose (the cofactor, turned back where the matrix mirrors)
    np.testing.assert_allclose(got.normals[0], _unit(n @ np.linalg.inv(m[:3, :3])), atol=1e-6)
    assert np.all(got.tangents[0, :, 3] == -prim.tangents[:, 3])  # mirrored: the handedness flips
    local = deformer.primitive(mesh, prim, node_space=True)  # the renderer draws it with the node's matrix
    np.testing.assert_allclose(local.positions[0], p, atol=1e-6)


def test_subsampling_the_influence_limit_and_dual_quaternions(chain):
    mesh, prim = chain.meshes[0], chain.meshes[0].primitives[0]
    pose = evaluate(chain.skeleton, chain.skins, chain.clip("bend"), [0.5])
    full = Deformer(chain, pose).primitive(mesh, prim)
    np.testing.assert_array_equal(Deformer(chain, pose).primitive(mesh, prim, step=3).positions,
                                  full.positions[:, ::3])
    dqs = Deformer(chain, pose, skinning="dqs", max_influences=2).primitive(mesh, prim, normals=True)
    joints, weights = limit_influences(prim.joints, prim.weights, 2)
    morphed = _by_hand_morph(prim.positions, prim.targets.positions, _weights(chain, mesh, pose))[0]
    p, _ = cpu_skin_dqs(morphed, joints, weights, dual_quaternions(pose.palettes[0][0]))
    np.testing.assert_allclose(dqs.positions[0], p, atol=1e-5)
    assert np.abs(dqs.positions - full.positions).max() > 1e-3  # two influences of eight: not the same


def _held_lean(model, weight: float):
    """``model`` with a clip 'hold' that keeps every target of its mesh at ``weight`` (a single key)."""
    mesh = model.meshes[0]
    values = np.full((1, mesh.target_count), weight)
    clip = build_clip("hold", [], [MorphChannel(mesh.node, "STEP", np.zeros(1), values)])
    return dataclasses.replace(model, clips=[clip])


def test_the_up_axis_guess_and_the_bounds_see_the_morph(chain):
    plain, leaning = _held_lean(chain, 0.0), _held_lean(chain, 1.0)
    wide = rest_points(leaning)[:, 0].max()
    assert wide > rest_points(plain)[:, 0].max() + 0.3  # the targets lean the tube sideways
    pose = evaluate(leaning.skeleton, leaning.skins, leaning.clips[0], [0.0])
    lo, hi = Deformer(leaning, pose).extents(2000)
    np.testing.assert_allclose(animated_bounds(leaning, leaning.clips[0]), (lo[0], hi[0]))
    assert hi[0, 0] == pytest.approx(wide, abs=0.05)
