"""01_01.bvh (CMU) posed by this reader against assimp's BVH importer, an independent implementation.

assimp (Debian's assimp-utils; `make test` installs it) exports its scene as JSON: the node
hierarchy and, per joint, position and rotation keys at every frame (ticks = frames). The test
chains those keys itself and compares every joint's world position with `viewer pose` at several
frames, in the file's own units. Skipped where assimp is absent.
"""

import json
import shutil
import subprocess

import numpy as np
import pytest

from tests.conftest import shared_model
from viewer.cli.pose import pose_arrays
from viewer.io.bvh import load_bvh

pytestmark = [pytest.mark.oracle,
              pytest.mark.skipif(shutil.which("assimp") is None, reason="assimp (assimp-utils) is not installed")]


def assimp_scene(tmp_path, model):
    out = tmp_path / "scene.json"
    subprocess.run(["assimp", "export", str(model), str(out), "-fassjson"], check=True,
                   capture_output=True, timeout=120)
    return json.loads(out.read_text())


def rotation_matrix(w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def assimp_world_positions(scene, frame):
    channels = {c["name"]: c for c in scene["animations"][0]["channels"]}
    out = {}

    def walk(node, parent):
        m = np.array(node["transformation"], float).reshape(4, 4)
        c = channels.get(node["name"])
        if c is not None:
            m = np.eye(4)
            rot, pos = c["rotationkeys"], c["positionkeys"]  # a constant track has one key
            m[:3, :3] = rotation_matrix(*rot[min(frame, len(rot) - 1)][1])
            m[:3, 3] = pos[min(frame, len(pos) - 1)][1]
        world = parent @ m
        out[node["name"]] = world[:3, 3]
        for child in node.get("children", []):
            walk(child, world)

    walk(scene["rootnode"], np.eye(4))
    return out


def test_01_01_joint_positions_agree_with_assimp(tmp_path):
    path = shared_model("bvh/01_01.bvh")
    scene = assimp_scene(tmp_path, path)
    model = load_bvh(path, units=1.0)
    clip = model.clips[0]
    frame_time = model.source["frame_time"]
    assert scene["animations"][0]["duration"] == model.source["frames"] - 1
    names = model.skeleton.names
    compared = 0
    for frame in (0, 1, 400, 1377, model.source["frames"] - 1):
        theirs = assimp_world_positions(scene, frame)
        ours = pose_arrays(model, clip, frame * frame_time)["node_world"][:, :3, 3]
        assert set(theirs) == set(names)
        ref = np.array([theirs[n] for n in names])
        size = np.linalg.norm(np.ptp(ref, axis=0))
        assert np.abs(ours - ref).max() <= 1e-6 * size, frame
        compared += len(names)
    assert compared == 5 * 38
