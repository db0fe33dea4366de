"""Triggers fire the shake being tuned (a copy of it, at the moment of the click) as well as
the presets, and what is scheduled can be cleared (the panel over a session, in process)."""

from __future__ import annotations

import dataclasses

import numpy as np

from tests.xwindow import BUNDLED
from viewer import resources
from viewer.io import load
from viewer.playback.engine import Engine, envelope
from viewer.playback.schedule import play
from viewer.playback.state import AnimState, ShakeParams, Trigger


def test_a_tuned_trigger_is_the_tuned_shake_under_the_envelope():
    model = load(resources.bundled_character())
    tuned = ShakeParams(speed=17.0, amplitude=0.8, attenuation=-0.1, trans=(0.5, 0.0, 0.2), rot=(0.1, 0.2, 0.0),
                        bone="chest")
    t0, t = 0.3, 0.5
    fired = Engine(model, AnimState(actions=play("walk"), triggers=[Trigger("custom", t0, 1.5, 1.0, shake=tuned)]))
    fired.validate()
    e = envelope(t - t0, 1.0)
    # the same shake, switched on, at the trigger's own time, scaled by strength and envelope (via fade)
    by_hand = dataclasses.replace(tuned, amplitude=tuned.amplitude * 1.5, fade=1.0 - e)
    on = Engine(model, AnimState(actions=play("walk"), shake_enabled=True, shake=by_hand))
    a = fired.local_matrices(t)
    plain = Engine(model, AnimState(actions=play("walk"))).local_matrices(t)
    assert not np.allclose(a, plain)
    b_local = on.local_pose(t)
    from viewer.anim.hierarchy import local_matrices

    b = local_matrices(model.skeleton, b_local.translation, b_local.rotation, b_local.scale)
    on._apply_shake(b, by_hand, t - t0, 1.0 - by_hand.fade)
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_trigger_fires_the_shake_being_tuned_and_clear_empties_the_schedule(gui, monkeypatch, tmp_path):
    """The panel's Trigger, Rough terrain and Clear triggers on a session in process (once a window test)."""
    from tests.ui.inprocess_app import HeadlessUi, windowless_session

    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED), AnimState(actions=play("walk"),
                                                                                 playing=False))
    ui = HeadlessUi(session)
    try:
        st = session.engine.state
        st.shake.speed, st.shake.amplitude = 21.0, 0.9  # what the sliders set
        ui.frame(press=("Trigger",))  # "(the shake above)" is the default choice
        ui.frame(press=("Rough terrain",))
        s = session.snapshot()["state"]
        first = s["triggers"][0]
        assert first["shake"]["speed"] == 21.0 and abs(first["shake"]["amplitude"] - 0.9) < 1e-6
        assert len(s["triggers"]) > 5 and not s["shake_enabled"]  # fired without switching the shake on
        ui.frame(press=("Clear triggers",))
        assert session.snapshot()["state"]["triggers"] == []
    finally:
        ui.close()
