"""Feedback (ui.notify, ui.presets, plots.fit_range): errors as dismissible notices that never
push the panel down, "Save preset" confirms and writes rounded values, the heat map says
what it needs, the shake plot's y axis fits what it shows."""

from __future__ import annotations

import json

import numpy as np

from tests.xwindow import BUNDLED
from viewer.playback.state import ShakeParams
from viewer.ui.plots import fit_range
from viewer.ui.presets import rounded_shake


def test_presets_round_float32_noise_away():
    noisy = ShakeParams(speed=float(np.float32(40.1)), amplitude=float(np.float32(0.3)),
                        trans=tuple(float(np.float32(v)) for v in (0.1, 1.0, -0.7)))
    assert noisy.amplitude != 0.3
    r = rounded_shake(noisy)
    assert (r.speed, r.amplitude, r.trans) == (40.1, 0.3, (0.1, 1.0, -0.7))


def test_the_shake_plot_fits_its_values():
    assert fit_range(np.array([0.0, 0.02])) == (-0.05, 0.05)
    lo, hi = fit_range(np.array([-1.5, 2.0]))
    assert lo < -1.5 and hi > 2.0 and hi - lo < 4.5


def test_a_models_warnings_name_its_file_and_go_with_it():
    from viewer.ui.notify import model_warnings, notify
    from viewer.view_state import ViewState

    view = ViewState()
    notify(view, "info", "saved the shake preset")
    model_warnings(view, "dance.fbx", ["texture 'skin' not loaded; drawn untextured", "warning: odd scale"])
    texts = [n[1] for n in view.notices]
    assert "warning: dance.fbx: texture 'skin' not loaded; drawn untextured" in texts
    assert "warning: dance.fbx: odd scale" in texts and "saved the shake preset" in texts
    model_warnings(view, "walk.bvh", ["BVH units: cmu (guessed)"])
    assert [n[1] for n in view.notices if "warning" in n[1]] == ["warning: walk.bvh: BVH units: cmu (guessed)"]
    model_warnings(view, "skater.glb", [])
    assert [n[1] for n in view.notices] == ["saved the shake preset"]


def test_opening_a_model_replaces_the_last_ones_warnings(monkeypatch, tmp_path):
    """ViewerSession.open in process (no window): a BVH's warning names the file, and opening the
    bundled character clears it."""
    from tests.conftest import shared_model
    from tests.ui.inprocess_app import windowless_session
    from viewer.io import load

    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED))
    bvh = shared_model("bvh/01_01.bvh")
    session.open(str(bvh))
    assert session.model.path.name == "01_01.bvh" and session.model.warnings
    warned = [n[1] for n in session.view.notices if n[0] != "info"]
    assert warned and all(w.startswith("warning: 01_01.bvh: ") for w in warned)
    session.open(str(BUNDLED))
    assert session.model.path == BUNDLED and not [n for n in session.view.notices if "01_01.bvh" in n[1]]


# An error as a notice over the scene that leaves the panel in place, dismissed by its close button, in
# the real window: tests/test_app.py::test_a_broken_file_leaves_the_window_and_the_model (one window start
# for the app's file checks); its error line and notice in process: tests/test_session.py.


def test_save_preset_confirms_and_writes_what_the_user_typed(gui, monkeypatch, tmp_path):
    """The panel over a session in process (once a window test): the heat map's hint, then Save preset."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_session
    from viewer.io import load
    from viewer.playback.state import AnimState

    monkeypatch.chdir(tmp_path)  # the preset's default path is relative, as in the window
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(playing=False))
    session.view.heat_map = True  # --heat-map
    ui = HeadlessUi(session)
    try:
        ui.frame()
        assert "heat map hint" in ui.shown()  # no bone selected: it says so
        sh = session.engine.state.shake
        sh.amplitude, sh.speed = float(np.float32(0.3)), float(np.float32(12.7))  # as the float32 sliders set them
        ui.frame(press=("Save preset",))
        saved = tmp_path / "shake.json"
        data = json.loads(saved.read_text())
        assert data["amplitude"] == 0.3 and data["speed"] == 12.7
        assert any(f"saved the shake preset to {saved}" in n[1] for n in session.view.notices)
    finally:
        ui.close()
