"""The viewer session without a window (viewer/session.py): a morph-animated model framed the same at
load and on F (F ignored morph targets before the one deformer); bad files leave the model; the compare
engines follow the state and keep their own; the declared requests are carried out; undo / redo; a
session saved and restored; reset to defaults."""

from __future__ import annotations

import dataclasses
import json
import os

import numpy as np
import pytest

from tests.render.models import morph_chain_model
from tests.ui.inprocess_app import windowless_session
from tests.xwindow import BUNDLED
from viewer.anim.clip import MorphChannel, build_clip
from viewer.io import load
from viewer.playback.schedule import play
from viewer.playback.state import AnimState
from viewer.ui.requests import Requests


def _held(model, weight: float):
    """``model`` playing a clip 'hold' that keeps its mesh's targets at ``weight`` (one key: a still pose)."""
    mesh = model.meshes[0]
    clip = build_clip("hold", [], [MorphChannel(mesh.node, "STEP", np.zeros(1), np.full((1, mesh.target_count),
                                                                                         weight))])
    return dataclasses.replace(model, clips=[clip])


@pytest.fixture(scope="module")
def chain_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("session") / "chain.glb"
    morph_chain_model(path)
    return path


def test_a_morph_animated_model_frames_the_same_at_load_and_on_f(monkeypatch, tmp_path, chain_path):
    model = _held(load(chain_path), 1.0)  # the targets lean the tube sideways
    session = windowless_session(monkeypatch, tmp_path, model, AnimState(actions=play("hold"), playing=False))
    loaded = (session.camera.target.copy(), session.camera.distance)
    session.camera.yaw = 25.0  # as reset_camera leaves it: F aims, it does not turn
    session.carry_out(Requests(frame_camera=True))
    np.testing.assert_allclose(session.camera.target, loaded[0], atol=1e-9)
    assert session.camera.distance == pytest.approx(loaded[1], rel=1e-9)
    lo, hi = session.pose_bounds()
    np.testing.assert_allclose((lo, hi), session.bounds, atol=1e-9)
    plain = windowless_session(monkeypatch, tmp_path, _held(load(chain_path), 0.0),
                               AnimState(actions=play("hold"), playing=False))
    assert hi[0] > plain.pose_bounds()[1][0] + 0.1  # the morph moved what F frames


def test_a_bad_file_leaves_the_model_with_one_error(monkeypatch, tmp_path, capsys):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("walk")))
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00\xff\xff\x00\x00" + b"\x00" * 16)
    assert not session.open(str(broken))
    assert session.model.path == BUNDLED and session.engine.state.actions[0].clip == "walk"
    assert "error: broken.glb: truncated GLB" in capsys.readouterr().out
    assert any("truncated GLB" in n[1] for n in session.view.notices)
    fifo = tmp_path / "pipe.x"  # hostile input (issue 9): reading it would block the window forever
    os.mkfifo(fifo)
    assert not session.open(str(fifo))  # returns (the window's frame goes on): not blocked on the pipe
    out = capsys.readouterr().out
    assert "error: pipe.x: " in out and "not a regular file" in out
    assert session.model.path == BUNDLED


def test_opening_a_model_tells_the_window_and_keeps_the_settings(monkeypatch, tmp_path):
    from tests.render.models import twisted_pair

    other = tmp_path / "twist.glb"
    twisted_pair(other)
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("walk"), speed=0.5))
    events = []
    session.closing.append(lambda: events.append("closing"))
    session.opened.append(lambda model: events.append(model.path))
    session.history.undo_stack.append("a step of the skater's")
    assert session.open(str(other))
    assert events == ["closing", other] and session.model.path == other
    assert session.engine.state.speed == 0.5 and session.engine.state.time == 0.0  # the settings carry over
    assert session.history.undo_stack == []  # the skater's steps name its clips and joints
    assert session.view.recent_files[0] == str(other.resolve())


def test_the_compare_engines_follow_the_state_and_keep_their_own(monkeypatch, tmp_path):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("walk")))
    session.view.compare = True
    assert len(session.tick(1 / 60)) == 3  # baked | procedural | both
    baked, procedural, both = session.compare_engines
    assert both is session.engine
    session.engine.state.noise.amplitude = 0.7
    session.engine.state.shake_enabled = True
    session.tick(1 / 60)
    assert session.compare_engines[0] is baked and session.compare_engines[1] is procedural  # not rebuilt
    assert procedural.state.noise.amplitude == 0.7 and procedural.state.actions == []
    assert not baked.state.shake_enabled and baked.state.actions == session.engine.state.actions


def test_requests_undo_redo_and_reset(monkeypatch, tmp_path):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("walk")))
    for _ in range(4):
        session.after_frame(editing=False)  # past the first frames' settling
    session.engine.state.shake.amplitude = 0.6
    session.after_frame(editing=False)
    session.carry_out(Requests(undo=True))
    assert session.engine.state.shake.amplitude != 0.6 and session.view.notices[-1][1] == "undone"
    session.carry_out(Requests(redo=True))
    assert session.engine.state.shake.amplitude == 0.6 and session.view.notices[-1][1] == "redone"
    session.carry_out(Requests(view_axis="right"))
    assert (session.camera.yaw, session.camera.pitch) == (90.0, 0.0)
    session.view.skeleton = True
    session.carry_out(Requests(reset_defaults=True))
    assert not session.view.skeleton and session.camera.yaw == 25.0 and session.engine.state.shake.amplitude != 0.6


def test_the_saved_session_comes_back(monkeypatch, tmp_path):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("ride")))
    session.engine.state.shake.amplitude = 0.77
    session.view.skeleton, session.camera.yaw = True, 61.0
    session.view.selected_joint = session.model.skeleton.index("chest")
    data = json.loads(json.dumps(session.snapshot()))  # as written to disk
    assert data["window"] == [1280, 720]
    again = windowless_session(monkeypatch, tmp_path, load(BUNDLED))
    again.restore(data, True)
    assert again.engine.state.actions[0].clip == "ride" and again.engine.state.shake.amplitude == 0.77
    assert again.view.skeleton and again.camera.yaw == 61.0
    assert again.view.selected_joint == again.model.skeleton.index("chest")
    partial = windowless_session(monkeypatch, tmp_path, load(BUNDLED))
    partial.restore(data, False)  # a model named on the command line: the view, not the playback
    assert partial.view.skeleton and partial.camera.yaw != 61.0 and partial.engine.state.shake.amplitude != 0.77


def test_the_up_axis_request_reloads_turned(monkeypatch, tmp_path, capsys):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED))
    session.carry_out(Requests(up_axis="z"))
    assert session.up == "z" and "Z (--up)" in session.model.source["up"]
    assert f"opened {BUNDLED}" in capsys.readouterr().out


def _graph_state():
    from viewer.options import blend_space_graph

    doc = blend_space_graph("walk@0,ride@1")
    return AnimState(actions=play("walk"), graph=doc, params={"x": 0.5})


def test_the_procedural_compare_view_plays_no_graph(monkeypatch, tmp_path):
    """"Procedural only, over the rest pose": a blend space's clips are not played there either."""
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), _graph_state())
    session.view.compare = True
    session.tick(1 / 60)
    baked, procedural, both = session.compare_engines
    assert procedural.state.graph is None and procedural.mixer().base(0.3) == []
    assert baked.state.graph is not None and both.state.graph is not None


def test_opening_another_model_drops_the_graph_that_named_the_old_ones_clips(monkeypatch, tmp_path):
    from tests.render.models import twisted_pair

    other = tmp_path / "twist.glb"
    twisted_pair(other)
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), dataclasses.replace(_graph_state(), speed=0.5))
    assert session.open(str(other))
    assert session.engine.state.graph is None and session.engine.state.params == {}
    assert session.engine.state.speed == 0.5  # what does not name clips still carries over
