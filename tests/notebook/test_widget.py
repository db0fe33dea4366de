"""ViewerWidget and viewer.show, without a front end: the traits, the two-way time, the Python-driven
mode sending a palette per time, options changed live, the option names checked."""

from __future__ import annotations

import numpy as np
import pytest

import viewer
from tests.conftest import ROOT
from viewer.errors import UsageError

pytestmark = pytest.mark.usefixtures("bundle")
pytest.importorskip("anywidget", reason="the notebook extra is not installed (pip install -e '.[notebook]')")

SKATER = ROOT / "assets" / "skater.glb"


@pytest.fixture(scope="module")
def character():
    return viewer.load(SKATER)


def test_show_splits_widget_view_and_pose_options(character):
    w = viewer.show(character, "walk", size=(320, 240), skeleton=True, speed=0.5, yaw=90, playing=False)
    assert (w.width, w.height, w.skeleton, w.speed, w.playing) == (320, 240, True, 0.5, False)
    assert w.clip == "walk" and w.clips[0]["name"] == "walk" and w.glb[:4] == b"glTF"
    camera = viewer.api.camera_for(character.model, character.model.clip("walk"), (320, 240), yaw=90)[0]
    np.testing.assert_allclose(w.camera["eye"], camera.eye())
    assert w.loop == "loop" and w.driver == "browser" and w.palette == b""


def test_an_index_picks_a_clip_and_unknown_options_are_refused(character):
    assert viewer.show(character, 2, playing=False).clip == character.clips[2].name
    with pytest.raises(UsageError, match="unknown option"):
        viewer.show(character, playing=False, shaek=1)


def test_the_python_driver_sends_the_pose_of_each_time(character):
    w = viewer.show(character, "walk", driver="python", playing=False)
    for t in (0.2, 0.7):
        w.time = t
        got = np.frombuffer(w.palette, np.float32).reshape(-1, 4, 4).transpose(0, 2, 1)
        np.testing.assert_allclose(got, character.pose("walk", time=t, loop="loop").palette, atol=1e-6)
    before = w.palette
    w.set_options(shake={"amplitude": 0.5})
    assert w.palette != before
    w.clip = "idle"
    np.testing.assert_allclose(np.frombuffer(w.palette, np.float32).reshape(-1, 4, 4).transpose(0, 2, 1),
                               character.pose("idle", time=0.7, loop="loop", shake={"amplitude": 0.5}).palette,
                               atol=1e-6)


def test_playing_in_the_python_driver_advances_time(character):
    import time

    w = viewer.show(character, "walk", driver="python", playing=True, rate=60)
    time.sleep(0.3)
    w.pause()
    assert not w.player.running and w.time > 0.05
    t = w.time
    time.sleep(0.1)
    assert w.time == t
    w.close()


def test_set_options_in_the_browser_driver_bakes_again(character):
    w = viewer.show(character, "idle", playing=False)
    before = w.glb
    w.set_options(shake={"amplitude": 0.5})
    assert w.glb != before and w.clips[0]["name"] == "idle"
