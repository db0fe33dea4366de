"""Which skeleton nodes the panel calls bones: skin joints, nodes a clip animates, and the nodes above
them. A node that only carries a mesh (a skinned mesh's own node, a static prop) is not one:
RobotExpressive's "Head" mesh node sat in the bone list beside its "Head" bone."""

from __future__ import annotations

import numpy as np


def bone_mask(model) -> np.ndarray:
    """(J,) bool: the nodes listed as bones. A model with no skin and no clip keeps every node."""
    skel = model.skeleton
    mask = np.zeros(skel.joint_count, bool)
    for skin in model.skins:
        mask[np.asarray(skin.joints, int)] = True
    for clip in model.clips:
        for track in clip.tracks:
            mask[np.asarray(track.targets, int)] = True
    mesh_nodes = {m.node for m in model.meshes}
    mask |= np.array([j not in mesh_nodes for j in range(skel.joint_count)]) & ~_has_mesh_below(skel, mesh_nodes)
    for j in range(skel.joint_count - 1, -1, -1):  # parents come first: a bone's ancestors are bones too
        p = int(skel.parents[j])
        if mask[j] and p >= 0:
            mask[p] = True
    return mask if mask.any() else np.ones(skel.joint_count, bool)


def _has_mesh_below(skel, mesh_nodes) -> np.ndarray:
    """(J,) bool: the node or one of its descendants draws a mesh (a group of props, not a bone)."""
    below = np.zeros(skel.joint_count, bool)
    below[list(mesh_nodes)] = True
    for j in range(skel.joint_count - 1, -1, -1):
        p = int(skel.parents[j])
        if below[j] and p >= 0:
            below[p] = True
    return below
