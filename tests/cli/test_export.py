"""viewer export: the exported file's pose equals the engine's at every frame (1e-5 of the model's size)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, run_cli, shared_model
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.options import defaults, engine_for


def _round_trip(model_path: Path, tmp_path: Path, *options: str, engine_options: dict) -> None:
    out = tmp_path / "out.glb"
    r = run_cli("export", model_path, *options, "--fps", "20", "--out", out)
    assert r.returncode == 0, r.stderr
    exported = load(out, up="y")
    assert len(exported.clips) == 1
    model = load(model_path)
    args = defaults()
    for k, v in engine_options.items():
        setattr(args, k, v)
    if args.motion:
        from viewer.api import attach_motion

        args.clip = attach_motion(model, args.motion)
    engine = engine_for(model, args)
    clip = exported.clips[0]
    times = np.linspace(0.0, clip.duration, int(round(clip.duration * 20)) + 1)
    start = engine.span()[0]
    ours = np.concatenate([engine.pose_at(float(start + t)).world for t in times])
    theirs = evaluate(exported.skeleton, exported.skins, clip, times).world
    size = float(np.ptp(ours[..., :3, 3].reshape(-1, 3), axis=0).max())
    err = np.abs(ours[..., :3, 3] - theirs[..., :3, 3]).max()
    assert err <= 1e-5 * size, (err, size)
    assert np.abs(ours[..., :3, :3] - theirs[..., :3, :3]).max() < 1e-4


def test_bundled_character_with_the_shake_round_trips(tmp_path):
    _round_trip(ROOT / "assets" / "skater.glb", tmp_path, "--clip", "walk", "--shake", "arm-shake",
                engine_options={"clip": "walk", "shake": "arm-shake"})


@pytest.mark.slow
def test_retargeted_motion_with_foot_lock_round_trips(tmp_path):
    bvh = shared_model("bvh/01_01.bvh")
    _round_trip(ROOT / "assets" / "skater.glb", tmp_path, "--motion", bvh, "--foot-lock", "--seconds", "1.5",
                engine_options={"motion": str(bvh), "foot_lock": 1.0})


def test_bad_fps_is_one_error_line(tmp_path):
    r = run_cli("export", ROOT / "assets" / "skater.glb", "--fps", "0", "--out", tmp_path / "x.glb")
    assert r.returncode == 2 and r.stderr.strip().startswith("error:") and len(r.stderr.strip().splitlines()) == 1


def test_x_file_with_several_roots_exports_under_one_root(tmp_path):
    """glTF wants a skin's joints under one root: a .x with several root frames gets an export_root."""
    src = shared_model("x/anim_test.x")
    out = tmp_path / "x.glb"
    r = run_cli("export", src, "--fps", "10", "--out", out)
    assert r.returncode == 0, r.stderr
    exported, model = load(out, up="y"), load(src)
    assert "export_root" in exported.skeleton.names
    engine = engine_for(model, defaults())
    clip = exported.clips[0]
    times = np.linspace(0.0, clip.duration, int(round(clip.duration * 10)) + 1)
    start = engine.span()[0]
    ours = np.concatenate([engine.pose_at(float(start + t)).world for t in times])
    theirs = evaluate(exported.skeleton, exported.skins, clip, times).world
    index = [exported.skeleton.names.index(n) for n in model.skeleton.names]
    size = float(np.ptp(ours[..., :3, 3].reshape(-1, 3), axis=0).max())
    assert np.abs(ours[..., :3, 3] - theirs[:, index][..., :3, 3]).max() <= 1e-5 * size


@pytest.mark.parametrize("options, name", [
    (["--blend-space", "walk@0,run@1", "--param", "0.5"], "blend space"),
    (["--clip", "walk"], "walk"),
])
def test_a_blend_is_exported_under_its_own_name_not_a_clips(tmp_path, options, name):
    out = tmp_path / "b.glb"
    r = run_cli("export", shared_model("gltf/threejs/Xbot.glb"), *options, "--seconds", "0.2", "--out", out)
    assert r.returncode == 0, r.stderr
    assert f"clip {name!r}" in r.stdout
