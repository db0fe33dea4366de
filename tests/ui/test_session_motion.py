"""The session keeps the motion retargeted onto the model (01_01 on Xbot): its file, the bone-map
edits, the hip offset and snap, retargeted again on restore. A bare `viewer` warned "the saved
session's animation does not fit Xbot.glb (no clip named '01_01' ...)"."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.ui.inprocess_app import windowless_session
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.playback.retarget_edit import retarget_again


def _session(monkeypatch, tmp_path):
    return windowless_session(monkeypatch, tmp_path, load(shared_model("gltf/threejs/Xbot.glb")))


def _hips(model, clip, t=0.5):
    j = model.skeleton.index("mixamorig:Hips")
    return evaluate(model.skeleton, [], clip, np.array([t])).world[0, j, :3, 3]


@pytest.mark.slow
def test_a_retargeted_motion_comes_back_with_its_edits(monkeypatch, tmp_path, capsys):
    bvh = shared_model("bvh/01_01.bvh")
    session = _session(monkeypatch, tmp_path)
    session.load_motion(str(bvh))
    assert session.engine.state.actions[0].clip == "01_01"
    retarget_again(session.model, "01_01", {"mixamorig:LeftHand": None}, 0.1, True)
    data = json.loads(json.dumps(session.snapshot()))  # as written to disk
    assert data["motions"][0]["path"] == str(bvh.resolve())
    assert data["motions"][0]["overrides"] == {"mixamorig:LeftHand": None}
    before = session.model.clip("01_01")

    again = _session(monkeypatch, tmp_path)  # a bare `viewer`: the session's model, then its state
    again.restore(data, True)
    assert "does not fit" not in capsys.readouterr().out
    assert again.engine.state.actions[0].clip == "01_01"
    clip = again.model.clip("01_01")
    np.testing.assert_allclose(_hips(again.model, clip), _hips(session.model, before), atol=1e-5)  # lifted alike
    _, bm = again.model.source["bone_maps"]["01_01"]
    assert again.model.skeleton.index("mixamorig:LeftHand") not in bm.pairs  # the edit kept
    spec = again.model.source["motion_specs"]["01_01"]
    assert spec["offset"] == 0.1 and spec["snap"] is True


def test_a_motion_file_gone_is_a_warning_not_an_error(monkeypatch, tmp_path, capsys):
    session = _session(monkeypatch, tmp_path)
    session.restore({"motions": [{"name": "x", "path": str(tmp_path / "gone.bvh"), "clip": "x"}],
                          "state": {}}, True)
    assert "the saved session's motion" in capsys.readouterr().out
