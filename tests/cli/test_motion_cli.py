"""The motion commands and options end to end: map, retarget-report, --motion on pose / shot / render-anim."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.conftest import ROOT, run_cli, shared_model

SKATER = ROOT / "assets" / "skater.glb"


def test_map_json_is_a_usable_bone_map_file(tmp_path):
    bvh = shared_model("bvh/01_01.bvh")
    r = run_cli("map", bvh, SKATER, "--json")
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["coverage"] == 1.0 and data["map"]["lowerarm_l"] == "LeftForeArm"
    assert all(0.0 < p["confidence"] <= 1.0 for p in data["pairs"])
    edited = dict(data["map"], head=None)
    (tmp_path / "map.json").write_text(json.dumps(edited))
    r = run_cli("map", bvh, SKATER, "--bone-map", tmp_path / "map.json", "--json")
    assert r.returncode == 0 and "head" not in json.loads(r.stdout)["map"]


@pytest.mark.slow
def test_retarget_report_json_meets_the_issue(tmp_path):
    r = run_cli("retarget-report", shared_model("fbx/mixamo.fbx"), SKATER, "--json", "--frames", "400")
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout)
    assert m["coverage"] == 1.0 and m["mean_limb_angle_deg"] < 10.0
    for side in m["foot_skate"].values():
        assert side["locked_cm_s"] <= side["raw_cm_s"] / 3.0


@pytest.mark.slow
def test_retarget_report_gives_the_floor_offset_beside_skate_and_angles():
    """The target's lowest point against the source's (shares of their heights, and in metres), in the
    JSON and in the text: CMU's walk on the bundled character stands on the floor (it floated ~1 m)."""
    bvh = shared_model("bvh/01_01.bvh")
    r = run_cli("retarget-report", bvh, SKATER, "--json", "--frames", "200")
    assert r.returncode == 0, r.stderr
    f = json.loads(r.stdout)["floor"]
    assert f["source_points"] == "joints" and f["target_points"] == "vertices"
    assert 1.2 < f["source_height_m"] < 1.8 and 1.6 < f["target_height_m"] < 2.0
    assert abs(f["offset_share"]) < 0.05 and abs(f["offset_m"]) < 0.05 * f["target_height_m"]
    assert np.isclose(f["offset_share"], f["target_share"] - f["source_share"])
    assert np.isclose(f["target_share"], f["target_lowest_m"] / f["target_height_m"])
    r = run_cli("retarget-report", bvh, SKATER, "--frames", "200")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    floor = next(line for line in lines if line.strip().startswith("floor:"))
    assert "offset" in floor and " m)" in floor and "of its height" in floor
    assert any("limb directions" in line for line in lines) and any("skate" in line for line in lines)


def test_motion_on_pose_moves_the_character_like_the_source(tmp_path):
    bvh = shared_model("bvh/01_01.bvh")
    out0, out1 = tmp_path / "a.npz", tmp_path / "b.npz"
    assert run_cli("pose", SKATER, "--motion", bvh, "--time", "2", "--out", out0).returncode == 0
    r = run_cli("pose", SKATER, "--motion", f"{bvh}:01_01", "--time", "6", "--foot-lock", "--out", out1)
    assert r.returncode == 0, r.stderr
    a, b = np.load(out0), np.load(out1)
    assert str(a["clip"]) == "01_01"  # the BVH's take is named as its file: once
    hips = list(a["joint_names"]).index("pelvis")
    assert np.linalg.norm(b["world"][hips, [0, 2], 3] - a["world"][hips, [0, 2], 3]) > 0.5  # it walked


@pytest.mark.slow
def test_motion_on_shot_and_render_anim(tmp_path):
    mixamo = shared_model("fbx/mixamo.fbx")
    r = run_cli("shot", SKATER, "--motion", mixamo, "--time", "3", "--size", "160x120", "--out", tmp_path / "s.png")
    assert r.returncode == 0, r.stderr
    r = run_cli("render-anim", SKATER, "--motion", mixamo, "--root-motion", "world", "--follow", "--frames", "3",
                "--fps", "10", "--size", "160x120", "--out", tmp_path / "frames")
    assert r.returncode == 0, r.stderr
    assert len(list((tmp_path / "frames").glob("*.png"))) == 3


def test_bad_motion_files_are_one_error_line(tmp_path):
    for motion in (shared_model("gltf/khronos/BoxAnimated.glb"), tmp_path / "missing.bvh"):
        r = run_cli("pose", SKATER, "--motion", motion, "--out", tmp_path / "p.npz")
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and r.stderr.startswith("error:")
    (tmp_path / "bad.json").write_text("[1, 2]")
    r = run_cli("pose", SKATER, "--motion", shared_model("bvh/01_01.bvh"), "--bone-map", tmp_path / "bad.json",
                "--out", tmp_path / "p.npz")
    assert r.returncode == 2 and "bone map bad.json" in r.stderr
