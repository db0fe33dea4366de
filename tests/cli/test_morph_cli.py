"""`viewer info` lists morph targets per mesh; `viewer pose` writes morph_weights and morphed positions;
--morph sets weights by hand (and a wrong name is one error line)."""

import numpy as np

from tests.conftest import run_cli as viewer
from tests.conftest import shared_model


def test_info_lists_targets_with_their_names():
    r = viewer("info", shared_model("gltf/threejs/RobotExpressive.glb"))
    assert r.returncode == 0
    assert "3 morph targets (default weights): 'Angry' 0, 'Surprised' 0, 'Sad' 0" in r.stdout


def test_pose_writes_morph_weights_and_morphed_positions(tmp_path):
    horse = shared_model("gltf/threejs/Horse.glb")
    out = [tmp_path / f"p{k}.npz" for k in range(3)]
    assert viewer("pose", horse, "--time", "0.3", "--out", out[0]).returncode == 0
    assert viewer("pose", horse, "--time", "0.9", "--out", out[1]).returncode == 0
    assert viewer("pose", horse, "--time", "0.9", "--morph", "mesh0:horse_A_004=1", "--morph", "mesh0:3=0.5",
                  "--out", out[2]).returncode == 0
    a, b, c = (np.load(p) for p in out)
    assert a["morph_weights"].shape == (15,) and list(a["morph_counts"]) == [15]
    assert a["morph_meshes"].tolist() == ["mesh0"]
    assert not np.allclose(a["morph_weights"], b["morph_weights"])
    assert np.abs(a["positions"] - b["positions"]).max() > 1.0  # the gallop moves the legs
    assert c["morph_weights"][3] == 0.5  # the later --morph on the same target wins


def test_a_wrong_target_name_is_one_error_line(tmp_path):
    r = viewer("pose", shared_model("gltf/threejs/Horse.glb"), "--morph", "mesh0:nope=1", "--out",
               tmp_path / "x.npz")
    assert r.returncode == 2
    errors = [line for line in r.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "no morph target 'nope'" in errors[0]
