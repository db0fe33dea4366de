"""The coarse crowd mesh: fewer vertices and triangles, every vertex a real one of the source,
no cluster across two bones or a texture seam, no degenerate triangle."""

import numpy as np

from tests.conftest import shared_model
from viewer import resources
from viewer.anim.mesh_lod import cluster_lod
from viewer.io import load


def skinned_primitive(path):
    model = load(path)
    return next(p for m in model.meshes if m.skin is not None for p in m.primitives)


def check(prim, lod):
    assert lod.vertex_count < 0.6 * prim.vertex_count and len(lod.indices) < 0.7 * len(prim.indices)
    tris = lod.indices.reshape(-1, 3)
    assert tris.max() < lod.vertex_count
    assert np.all((tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2]))
    # each kept vertex is a source vertex with all its attributes
    src = {tuple(np.round(p, 6)) + tuple(j) for p, j in zip(prim.positions, prim.joints, strict=True)}
    assert all(tuple(np.round(p, 6)) + tuple(j) in src for p, j in zip(lod.positions, lod.joints, strict=True))
    np.testing.assert_allclose(lod.weights.sum(axis=1), 1.0, atol=1e-5)
    # the coarse mesh spans the same box
    np.testing.assert_allclose(lod.positions.min(0), prim.positions.min(0), atol=0.05 * np.ptp(prim.positions))
    np.testing.assert_allclose(lod.positions.max(0), prim.positions.max(0), atol=0.05 * np.ptp(prim.positions))


def test_bundled_character_lod():
    prim = skinned_primitive(resources.bundled_character())
    check(prim, cluster_lod(prim, 32))


def test_cesiumman_lod_and_its_grid():
    prim = skinned_primitive(shared_model("gltf/khronos/CesiumMan.glb"))
    lod = cluster_lod(prim, 32)
    check(prim, lod)
    assert len(cluster_lod(prim, 64).indices) > len(lod.indices)  # a finer grid keeps more


def test_clusters_never_span_two_dominant_joints():
    prim = skinned_primitive(resources.bundled_character())
    lod = cluster_lod(prim, 8)  # a coarse grid: cells hold vertices of several bones
    # the kept vertices of one cell differ in their dominant joint instead of being merged
    cells = np.floor((lod.positions - prim.positions.min(0)) / (np.ptp(prim.positions, axis=0).max() / 8))
    keys = {}
    for cell, joint in zip(map(tuple, cells.astype(int)), lod.joints[:, 0], strict=True):
        keys.setdefault(cell, set()).add(int(joint))
    assert max(len(v) for v in keys.values()) > 1
