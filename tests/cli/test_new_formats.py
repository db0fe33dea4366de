"""Every command on FBX and BVH files, with the animation options (blend, layers, additive, the
shake, springs, noise, DQS): they run, and their output shows the option did something."""

import json

import numpy as np
import pytest
from PIL import Image

from tests.conftest import run_cli, shared_model

MIXAMO, MOCAP = "fbx/mixamo.fbx", "bvh/01_01.bvh"


def pose(tmp_path, rel, *options, name="p.npz"):
    out = tmp_path / name
    result = run_cli("pose", shared_model(rel), "--time", "2", "--out", out, *options)
    assert result.returncode == 0, result.stderr
    with np.load(out) as arrays:
        return dict(arrays)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """``base(rel)``: the file's pose at 2 s with no option, made once for the module's comparisons."""
    made = {}

    def get(rel):
        if rel not in made:
            made[rel] = pose(tmp_path_factory.mktemp("base"), rel, name="base.npz")
        return made[rel]

    return get


SLOW = pytest.mark.slow  # mixamo.fbx: seconds a load


@pytest.mark.parametrize("rel, options", [
    pytest.param(MIXAMO, ["--shake", "arm-shake"], marks=SLOW),
    pytest.param(MIXAMO, ["--spring", "mixamorig:Spine2"], marks=SLOW),
    pytest.param(MIXAMO, ["--layer", "mixamo.com:mixamorig:LeftArm:0.5", "--additive", "mixamo.com:0.3"], marks=SLOW),
    (MOCAP, ["--shake", "head-bob"]),
    (MOCAP, ["--noise", "0.2"]),
    (MOCAP, ["--then", "01_01", "--transition", "0.5"]),
])
def test_pose_options_change_the_pose(tmp_path, base, rel, options):
    plain = base(rel)
    changed = pose(tmp_path, rel, *options)
    assert plain["world"].shape == changed["world"].shape
    if options[0] == "--then":  # 2 s into A of a longer A-then-B timeline: unchanged
        np.testing.assert_allclose(plain["world"], changed["world"], atol=1e-9)
    else:
        assert np.abs(plain["world"] - changed["world"]).max() > 1e-4, options
    if rel == MIXAMO:
        assert len(changed["positions"]) == changed["counts"].sum() > 60000


def test_blend_of_a_clip_with_itself_is_the_clip(tmp_path, base):
    blended = pose(tmp_path, MOCAP, "--blend", "01_01:0.5")
    np.testing.assert_allclose(base(MOCAP)["world"], blended["world"], atol=1e-9)


@pytest.mark.slow
def test_shots_lbs_dqs_and_render_anim(tmp_path):
    for rel in (MIXAMO, MOCAP):
        shots = []
        for skinning in ("lbs", "dqs"):
            out = tmp_path / f"{skinning}.png"
            r = run_cli("shot", shared_model(rel), "--time", "1.5", "--size", "160x120", "--skinning", skinning,
                        "--out", out, timeout=300)
            assert r.returncode == 0, r.stderr
            shots.append(np.asarray(Image.open(out).convert("RGB")).astype(int))
        background = np.array([0.15, 0.16, 0.19]) * 255
        lit = (np.abs(shots[0] - background).max(axis=2) > 40).mean()
        assert lit > 0.005, f"{rel}: almost nothing drawn"
        # DQS and LBS agree closely on rigid bones (the BVH figure) and mostly on a character
        assert (np.abs(shots[0] - shots[1]).max(axis=2) > 40).mean() < 0.02
    r = run_cli("render-anim", shared_model(MOCAP), "--frames", "3", "--fps", "10", "--size", "96x64",
                "--out", tmp_path / "anim", timeout=300)
    assert r.returncode == 0, r.stderr
    assert len(list((tmp_path / "anim").glob("*.png"))) == 3


@pytest.mark.slow
@pytest.mark.parametrize("rel", [MIXAMO, MOCAP])
def test_bench_cpu_and_parse(rel):
    r = run_cli("bench", shared_model(rel), "--frames", "5", "--warmup", "1", "--json", "--backend", "numpy")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["joints"] > 30
    r = run_cli("bench", shared_model(rel), "--parse", "--frames", "2", "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["load_s_median"] > 0 and ("worker_parse_s_median" in result) == rel.endswith(".fbx")


def test_info_json_on_bvh():
    r = run_cli("info", shared_model(MOCAP), "--json", "--units", "cm")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["format"] == "bvh" and info["nodes"] == 38 and info["clips"][0]["name"] == "01_01"
    assert info["up"].startswith("Y")
