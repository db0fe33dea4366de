"""PaletteStream: the bytes are the engine's palettes (column-major, skin after skin); wrapped; Player
steps the widget at its rate."""

from __future__ import annotations

import time

import numpy as np

import viewer
from tests.conftest import ROOT
from viewer.notebook.stream import PaletteStream, Player, wrapped


def test_palette_bytes_are_the_engine_palettes_transposed():
    character = viewer.load(ROOT / "assets" / "skater.glb")
    stream = PaletteStream(character, {"loop": "loop"})
    palette, morph = stream.frame("walk", 0.3)
    got = np.frombuffer(palette, np.float32).reshape(-1, 4, 4).transpose(0, 2, 1)
    want = character.pose("walk", time=0.3, loop="loop").palette
    np.testing.assert_allclose(got, want, atol=1e-6)
    assert stream.skins() == [[int(j) for j in character.model.skins[0].joints]]
    assert morph == b""


def test_wrapped():
    assert wrapped(2.5, 0.0, 2.0, "loop") == 0.5
    assert wrapped(2.5, 0.0, 2.0, "once") == 2.0
    assert wrapped(-1.0, 0.5, 2.0, "once") == 0.5
    assert wrapped(3.0, 1.0, 0.0, "loop") == 1.0


class _Counting:
    speed = 1.0

    def __init__(self):
        self.steps = []

    def step(self, dt):
        self.steps.append(dt)


def test_the_player_steps_at_its_rate_until_stopped():
    widget = _Counting()
    player = Player(widget, rate=50)
    player.start()
    time.sleep(0.4)
    player.stop()
    n = len(widget.steps)
    assert 10 <= n <= 25 and not player.running
    assert all(abs(dt - 0.02) < 1e-12 for dt in widget.steps)
    time.sleep(0.05)
    assert len(widget.steps) == n


def test_the_player_holds_its_widget_weakly_and_ends_with_it():
    import gc

    widget = _Counting()
    player = Player(widget, rate=100)
    player.start()
    thread = player._thread
    time.sleep(0.05)
    del widget
    gc.collect()
    thread.join(timeout=1.0)
    assert not thread.is_alive() and not player.running


def test_the_player_ends_when_its_widget_stops_streaming():
    widget = _Counting()
    widget.streaming = lambda: len(widget.steps) < 3
    player = Player(widget, rate=100)
    player.start()
    player._thread.join(timeout=1.0)
    assert not player.running and len(widget.steps) == 3
