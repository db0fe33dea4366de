"""io/gltf_export.py: morph targets and their animated weights, and eight influences, survive the
export (read back by this viewer's glTF reader; three.js reads the same file in test_export_threejs)."""

from __future__ import annotations

import numpy as np

from tests.audit.defects import chain
from tests.conftest import run_cli, shared_model
from viewer.api import pose_arrays
from viewer.io import load
from viewer.options import defaults, engine_for


def _exported_positions(model_path, tmp_path, fps=20):
    out = tmp_path / "out.glb"
    done = run_cli("export", model_path, "--fps", str(fps), "--out", out)
    assert done.returncode == 0, done.stderr
    original, exported = load(model_path), load(out, up="y")
    engine = engine_for(original, defaults())
    clip = exported.clips[0]
    times = np.linspace(0.0, clip.duration, 7)
    start = engine.span()[0]
    args = defaults()
    args.clip = clip.name
    mine = [pose_arrays(original, engine.pose_at(float(start + t)))["positions"] for t in times]
    again = engine_for(exported, args)
    theirs = [pose_arrays(exported, again.pose_at(float(t)))["positions"] for t in times]
    return original, exported, np.array(mine), np.array(theirs)


def test_morph_targets_and_animated_weights_are_exported(tmp_path):
    path = shared_model("gltf/khronos/AnimatedMorphCube/AnimatedMorphCube.gltf")
    original, exported, mine, theirs = _exported_positions(path, tmp_path)
    (mesh,) = [m for m in exported.meshes if m.target_count]
    assert mesh.target_names == next(m for m in original.meshes if m.target_count).target_names
    assert exported.clips[0].morph_channels  # the weights are keyed, not only the bones
    size = float(np.ptp(mine.reshape(-1, 3), axis=0).max())
    assert np.abs(mine - theirs).max() <= 1e-5 * size
    assert np.abs(mine[0] - mine[3]).max() > 0.01 * size  # the weights do move the surface


def test_eight_influences_are_exported_as_two_sets(tmp_path):
    source = tmp_path / "six.glb"
    chain(joints=8, influences=6).save_glb(source)
    original, exported, mine, theirs = _exported_positions(source, tmp_path)
    prim = exported.meshes[0].primitives[0]
    assert prim.joints.shape[1] == 8 and np.count_nonzero(prim.weights[0]) == 6
    assert np.abs(mine - theirs).max() <= 1e-5
