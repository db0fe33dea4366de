"""ViewerWidget and viewer.show, without a front end: the traits, the two-way time, the Python-driven
mode sending a palette per time, options changed live, the option names checked; the player's thread
ending with its widget (dropped, closed, its comm closed, no view left) and serialised with the time."""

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


def _python_widget(character, **kw):
    return viewer.show(character, "walk", driver="python", playing=True, rate=100, **kw)


def test_a_dropped_widget_stops_playing(character, monkeypatch):
    # the player's thread holds the widget weakly: once nothing else does, the thread ends (ipywidgets
    # keeps every widget in its registry, and the comm manager its comm, until close(): dropped from
    # both here, as weak registries would)
    import gc
    import weakref

    import comm
    from ipywidgets.widgets import widget as registry

    w = _python_widget(character)
    ref, thread = weakref.ref(w), w.player._thread
    assert thread.is_alive()
    registry._instances.pop(w.model_id, None)
    manager = comm.get_comm_manager()
    manager.comms.pop(w.comm.comm_id)
    monkeypatch.setattr(manager, "unregister_comm", lambda c: manager.comms.pop(c.comm_id, None))  # __del__
    del w
    for _ in range(20):  # a step in flight holds it for that step: collect again once it is done
        gc.collect()
        thread.join(timeout=0.05)
        if ref() is None and not thread.is_alive():
            break
    assert ref() is None and not thread.is_alive()


def test_the_player_follows_the_front_ends_views_and_comm(character):
    import time

    w = _python_widget(character)
    w._handle_custom_msg({"event": "view", "id": "a", "open": True}, [])
    w._handle_custom_msg({"event": "view", "id": "b", "open": True}, [])
    w._handle_custom_msg({"event": "view", "id": "a", "open": False}, [])
    assert w.player.running  # one view still shows it
    w._handle_custom_msg({"event": "view", "id": "b", "open": False}, [])  # the cell re-run: no view
    assert not w.player.running and w.playing
    t = w.time
    time.sleep(0.05)
    assert w.time == t
    w._handle_custom_msg({"event": "view", "id": "c", "open": True}, [])
    assert w.player.running
    w.comm._closed = True  # the front end closed the comm
    w.player._thread.join(timeout=1.0)
    assert not w.player.running
    w.comm._closed = False
    w.close()


def test_a_time_set_while_playing_is_not_lost(character, monkeypatch):
    # speed 0: each step writes back the time it read; a slow step (the wrap) widens the window in which
    # an unserialised step would overwrite the time a cell just set
    import time

    from viewer.notebook import widget as module

    wrapped = module.wrapped

    def slow(*args):
        time.sleep(0.003)
        return wrapped(*args)

    monkeypatch.setattr(module, "wrapped", slow)
    w = _python_widget(character, speed=0.0)
    lost = []
    for i in range(20):
        target = 0.01 + 0.03 * i
        w.time = target
        time.sleep(0.005)
        if abs(w.time - target) > 1e-9:
            lost.append((target, w.time))
    w.close()
    assert lost == []


def test_set_options_while_playing_sends_the_new_options(character):
    import time

    w = _python_widget(character)
    for amplitude in (0.1, 0.3, 0.5):
        w.set_options(shake={"amplitude": amplitude})
        time.sleep(0.02)
    w.pause()
    t = w.time
    w.close()
    want = character.pose("walk", time=t, loop="loop", shake={"amplitude": 0.5}).palette
    got = np.frombuffer(w.palette, np.float32).reshape(-1, 4, 4).transpose(0, 2, 1)
    np.testing.assert_allclose(got, want, atol=1e-5)


def test_the_python_player_keeps_a_late_clip_within_its_start_and_end():
    from tests.conftest import shared_model

    w = viewer.show(shared_model("gltf/threejs/Xbot.glb"), "sad_pose", driver="python", playing=False)
    info = w.clip_info()
    seen = []
    for _ in range(10):
        w.step(0.01)
        seen.append(w.time)
    w.close()
    assert info["start"] <= min(seen) and max(seen) <= info["end"] + 1e-9
    assert max(seen) - min(seen) > 0.02  # it went round the span (0.033 s), not past it
