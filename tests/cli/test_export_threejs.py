"""three.js's GLTFLoader reads what `viewer export` writes and plays the engine's pose (1e-5 of the size)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import ROOT, run_cli, shared_model
from tests.io.threejs import run_script
from viewer.io import load
from viewer.options import defaults, engine_for

pytestmark = pytest.mark.oracle  # three.js in node


def _check(model_path, tmp_path, motion=None, extra=(), **options):
    out = tmp_path / "out.glb"
    cli = ["export", model_path, "--fps", "15", "--seconds", "1.0", "--out", out, *extra]
    if motion is not None:
        cli += ["--motion", motion]
    r = run_cli(*cli)
    assert r.returncode == 0, r.stderr
    clip = load(out, up="y").clips[0]
    times = [k / 15 for k in (0, 4, 8, 14)]  # exported frames (between them both interpolate keys)
    info, data = run_script("gltf_nodes.mjs", [out, clip.name, *times], tmp_path)
    assert clip.name in info["clips"] and info["found"] == info["nodes"]
    theirs = data.reshape(len(times), info["nodes"], 4, 4).transpose(0, 1, 3, 2)  # column-major -> rows
    model = load(model_path)
    args = defaults()
    for k, v in options.items():
        setattr(args, k, v)
    if motion is not None:
        from viewer.api import attach_motion

        args.clip = attach_motion(model, str(motion))
    engine = engine_for(model, args)
    ours = np.concatenate([engine.pose_at(t).world for t in times])
    size = float(np.ptp(ours[..., :3, 3].reshape(-1, 3), axis=0).max())
    assert np.abs(ours[..., :3, 3] - theirs[..., :3, 3]).max() <= 1e-5 * size


def test_threejs_plays_an_exported_retarget_with_foot_lock(tmp_path):
    _check(shared_model("gltf/threejs/Xbot.glb"), tmp_path, motion=shared_model("fbx/mixamo.fbx"),
           extra=("--foot-lock",), foot_lock=1.0)


def test_threejs_plays_the_bundled_character_with_the_shake(tmp_path):
    _check(ROOT / "assets" / "skater.glb", tmp_path, extra=("--clip", "walk", "--shake", "arm-shake"),
           clip="walk", shake="arm-shake")


def test_threejs_plays_an_exported_blend_space_and_state_switch(tmp_path):
    import json

    graph = tmp_path / "locomotion.json"
    graph.write_text(json.dumps({
        "parameters": {"speed": [[0.0, 0.0], [0.3, 1.5]]},
        "root": {"type": "machine", "start": "idle", "states": {
            "idle": {"type": "clip", "clip": "idle"},
            "move": {"type": "blend1d", "parameter": "speed", "sync": "markers",
                     "samples": [{"clip": "walk", "at": 1.0}, {"clip": "run", "at": 2.0}]}},
            "transitions": [{"from": "idle", "to": "move", "when": [["speed", ">", 0.5]], "duration": 0.25}]}}))
    _check(shared_model("gltf/threejs/Xbot.glb"), tmp_path, extra=("--graph", graph), graph=str(graph))
