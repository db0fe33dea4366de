"""Small hand-made glTF files for reader tests.

A two-joint skin on a quad strip:

    joint0 (root, origin) --- joint1 (1 m up +y)
    vertices at y = 0, 0.5, 1 blended 100/0, 50/50, 0/100
"""

from __future__ import annotations

import numpy as np

from viewer.io.gltf_writer import GltfWriter


def two_joint_skin(joints_dtype=np.uint16, extra: dict | None = None) -> GltfWriter:
    w = GltfWriter()
    pos = np.array([[-0.1, 0, 0], [0.1, 0, 0], [-0.1, 0.5, 0], [0.1, 0.5, 0], [-0.1, 1, 0], [0.1, 1, 0]],
                   np.float32)
    joints = np.zeros((6, 4), joints_dtype)
    joints[:, 1] = 1
    weights = np.array([[1, 0, 0, 0]] * 2 + [[0.5, 0.5, 0, 0]] * 2 + [[0, 1, 0, 0]] * 2, np.float32)
    idx = np.array([0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5], np.uint16)
    attrs = {"POSITION": w.accessor(pos, min_max=True), "JOINTS_0": w.accessor(joints),
             "WEIGHTS_0": w.accessor(weights)}
    attrs.update(extra or {})
    mesh = w.mesh([{"attributes": attrs, "indices": w.accessor(idx)}])
    j1 = w.node("joint1", translation=[0.0, 1.0, 0.0])
    j0 = w.node("joint0", children=[j1])
    ibm = np.stack([np.eye(4), np.eye(4)])
    ibm[1, 1, 3] = -1.0
    skin = w.skin([j0, j1], ibm)
    body = w.node("body", mesh=mesh, skin=skin)
    w.scene([body, j0])
    rot = np.array([[0, 0, 0, 1], [0, 0, np.sin(0.5), np.cos(0.5)]], np.float32)
    w.animation("bend", [(j1, "rotation", np.array([0.0, 1.0]), rot, "LINEAR")])
    return w
