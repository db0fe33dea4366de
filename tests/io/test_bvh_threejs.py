"""01_01.bvh against three.js's BVHLoader (run in node), a second independent BVH reader: every
joint's world position at several times, in the file's units, within 1e-6 of the figure's size.
Times are frame times: between frames three.js's mixer and this clip interpolate alike, but the
check is about reading the file."""

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.io.threejs import run_script
from viewer.cli.pose import pose_arrays
from viewer.io.bvh import load_bvh

pytestmark = pytest.mark.oracle  # three.js in node


def test_01_01_agrees_with_threejs(tmp_path):
    path = shared_model("bvh/01_01.bvh")
    model = load_bvh(path, units=1.0)
    dt = model.source["frame_time"]
    frames = [0, 1, 400, 1377, model.source["frames"] - 2]  # three.js wraps to 0 at the very end
    info, data = run_script("bvh_pose.mjs", [path, *[f * dt for f in frames]], tmp_path)
    names = info["names"]
    assert len(names) == model.skeleton.joint_count
    ours_names = [n if not n.startswith("EndSite_") else "ENDSITE" for n in model.skeleton.names]
    assert names == ours_names  # same depth-first order
    theirs = data.reshape(len(frames), len(names), 3).astype(np.float64)
    for k, f in enumerate(frames):
        ours = pose_arrays(model, model.clips[0], f * dt)["node_world"][:, :3, 3]
        size = np.linalg.norm(np.ptp(ours, axis=0))
        assert np.abs(ours - theirs[k]).max() <= 1e-6 * size, f
