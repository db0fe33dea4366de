"""The retarget workspace (issue 25's feature): the bone map edited in the window, a hip height offset
and snap-to-floor applied by retargeting again, the map saved as the JSON --bone-map reads, and the
source's skeleton drawn beside the character."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from imgui_bundle import imgui

from tests.conftest import shared_model
from tests.ui.inprocess_app import windowless_session
from tests.xwindow import BUNDLED
from viewer.anim.pose import evaluate
from viewer.anim.retarget import bake_times
from viewer.io import load
from viewer.playback.motion import bone_map_for, read_overrides
from viewer.playback.retarget_edit import lowest
from viewer.render.camera import OrbitCamera
from viewer.ui import layout, retarget_workspace
from viewer.ui.bones import bone_mask
from viewer.ui.host import Host
from viewer.ui.requests import Requests


def _session(monkeypatch, tmp_path):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED))
    session.load_motion(str(shared_model("bvh/01_01.bvh")))
    return session, "01_01"


def test_apply_retargets_with_the_edits_the_offset_and_the_floor(monkeypatch, tmp_path):
    session, name = _session(monkeypatch, tmp_path)
    source, bm = session.model.source["bone_maps"][name]
    elbow = session.model.skeleton.index("lowerarm_l")
    assert elbow in bm.pairs
    retarget_workspace.open_for(name)
    retarget_workspace._WS["edits"]["lowerarm_l"] = None  # left at rest, as the table's dropdown sets it
    overrides = retarget_workspace.edited_map(session.model, source, bm)
    session.carry_out(Requests(retarget=(name, dict(retarget_workspace._WS["edits"]), 0.05, True)))
    _, bm2 = session.model.source["bone_maps"][name]
    assert elbow not in bm2.pairs and len(bm2.pairs) == len(bm.pairs) - 1
    assert {t: bm2.slot[t] for t in bm2.pairs} == {t: bm.slot[t] for t in bm2.pairs}  # not all "file" 1.00
    assert {t: bm2.confidence[t] for t in bm2.pairs} == {t: bm.confidence[t] for t in bm2.pairs}
    assert abs(lowest(session.model, session.model.clip(name), bm2) - 0.05) < 1e-6  # on the floor, then 5 cm up
    assert [c.name for c in session.model.clips].count(name) == 1 and session.engine.state.actions[0].clip == name
    path = tmp_path / "maps" / "skater_01_01.json"
    session.carry_out(Requests(save_bone_map=(str(path), overrides)))
    saved = read_overrides(path)  # what --bone-map reads
    assert saved == overrides and saved["lowerarm_l"] is None
    assert bone_map_for(source, session.model, saved).pairs == bm2.pairs
    assert any("saved the bone map" in text for _, text, _ in session.view.notices)


def test_the_snap_finds_the_lowest_point_over_every_frame(monkeypatch, tmp_path):
    session, name = _session(monkeypatch, tmp_path)
    _, bm = session.model.source["bone_maps"][name]
    clip = session.model.clip(name)
    world = evaluate(session.model.skeleton, [], clip, bake_times(clip)).world  # every frame at its rate
    assert lowest(session.model, clip, bm) == pytest.approx(float(world[:, list(bm.target.soles), 1, 3].min()))


def test_the_workspace_lists_the_map_and_draws_the_source(gui, monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    session, name = _session(monkeypatch, tmp_path)
    source, bm = session.model.source["bone_maps"][name]
    retarget_workspace.open_for(name)
    host = Host.around(session.engine, session.view)
    cam = OrbitCamera().frame(np.array([-1.0, 0, -1]), np.array([3.0, 2, 1]), aspect=1.5)
    world = session.engine.evaluate(0.5).world[0]
    real = imgui.button
    monkeypatch.setattr(imgui, "button", lambda label, *a: label == "Apply" or real(label, *a))
    layout.enable(True)
    try:
        imgui.new_frame()
        requests = Requests()
        retarget_workspace.draw_workspace(host, requests)
        retarget_workspace.draw_source(session.model, 0.5, world, cam.view_projection(1.5), (0, 0, 900, 600))
        imgui.render()
    finally:
        layout.enable(False)
    assert layout._shown["retarget workspace"] == name
    assert layout._shown["workspace rows"] == int(bone_mask(session.model).sum()) > len(bm.pairs)  # every bone
    assert layout._shown["workspace headers"] == "target (slot) | source"
    assert layout._shown["workspace source"] == int((source.skeleton.parents >= 0).sum())
    assert requests.retarget == (name, {}, 0.0, False)  # the user's edits only: none yet
    saved_to = Path(layout._shown["workspace map path"])
    assert saved_to == tmp_path / "config" / "viewer" / "bone_maps" / "skater.01_01.json"  # not the cwd
    retarget_workspace._WS["clip"] = None


def test_the_workspace_opens_from_the_motion_section(gui, monkeypatch, tmp_path):
    """The Motion section, the workspace and Save map over a session in process, its overlays drawn by
    App (once a window test)."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_app

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.chdir(tmp_path)
    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED))
    app.session.load_motion(str(shared_model("bvh/01_01.bvh")))  # as --motion does
    app.session.engine.state.playing = False
    ui = HeadlessUi(app.session, app)
    try:
        ui.frame()
        assert "motion 01_01" in layout._rects  # the Motion section lists it
        ui.frame(open_trees=("01_01:",))
        assert "workspace 01_01" in layout._rects
        ui.frame(open_trees=("01_01:",), press=("retarget workspace...",))
        ui.frame()
        assert ui.shown().get("retarget workspace") == "01_01"
        assert ui.shown()["workspace source"] > 10  # the source drawn beside
        ui.frame(press=("Save map",))
        saved = tmp_path / "config" / "viewer" / "bone_maps" / "skater.01_01.json"  # the default: not the cwd
        assert json.loads(saved.read_text())["pelvis"] == "Hips" and not (tmp_path / "bone_map.json").exists()
    finally:
        ui.close()
        retarget_workspace._WS["clip"] = None
