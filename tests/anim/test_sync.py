"""Sync groups: own clocks, normalized phase over the weight-averaged cycle, markers with a leader."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.anim.sync import SyncGroup, Track, foot_markers


def test_none_keeps_each_clip_on_its_own_clock():
    g = SyncGroup([Track(0.0, 1.0), Track(0.0, 0.5, rate=2.0)], "none")
    w = np.array([0.5, 0.5])
    g.advance(w, 0.3)
    assert g.times(w) == pytest.approx([0.3, 0.1])  # 0.6 s of a 0.5 s clip: 0.1


def test_phase_cycle_is_the_weight_averaged_duration():
    g = SyncGroup([Track(0.0, 1.0), Track(0.0, 0.6)], "phase")
    w = np.array([0.25, 0.75])
    cycle = 0.25 * 1.0 + 0.75 * 0.6
    assert g.cycle_length(w) == pytest.approx(cycle)
    g.advance(w, cycle / 4)
    assert g.times(w) == pytest.approx([0.25, 0.15])  # both a quarter through
    g.advance(w, cycle)
    assert g.phase(w) == pytest.approx(0.25)


def test_phase_with_one_sample_plays_it_at_its_own_rate():
    g = SyncGroup([Track(0.0, 2.0, rate=0.5), Track(0.0, 1.0)], "phase")
    w = np.array([1.0, 0.0])
    g.advance(w, 1.0)
    assert g.times(w)[0] == pytest.approx(0.5)  # rate 0.5: half a second of clip per second


def marker_pair():
    # A: left down at 0.1, right at 0.6 of 1.0 s; B: right at 0.05, left at 0.45 of 0.8 s
    a = Track(0.0, 1.0, markers=((0.1, "left"), (0.6, "right")))
    b = Track(0.0, 0.8, markers=((0.05, "right"), (0.45, "left")))
    return a, b


def test_markers_place_the_follower_at_the_same_fraction_between_its_markers():
    a, b = marker_pair()
    g = SyncGroup([a, b], "markers")
    w = np.array([0.7, 0.3])  # a leads
    for dt in (0.05, 0.2, 0.31, 0.4):
        g.advance(w, dt)
        ta, tb = g.times(w)
        # a's fraction between its markers equals b's between the same labels
        fa = ((ta - 0.1) % 1.0) / 0.5 if (ta - 0.1) % 1.0 < 0.5 else ((ta - 0.6) % 1.0) / 0.5
        seg_a = "left" if (ta - 0.1) % 1.0 < 0.5 else "right"
        if seg_a == "left":  # b from its left (0.45) to its right (0.05 + 0.8)
            fb = ((tb - 0.45) % 0.8) / 0.4
        else:  # b from right (0.05) to left (0.45)
            fb = ((tb - 0.05) % 0.8) / 0.4
        assert fb == pytest.approx(fa, abs=1e-9)


def test_markers_leader_plays_at_its_pace_scaled_to_the_averaged_cycle():
    a, b = marker_pair()
    g = SyncGroup([a, b], "markers")
    w = np.array([0.6, 0.4])
    cycle = 0.6 * 1.0 + 0.4 * 0.8
    g.advance(w, 0.3)
    assert g.times(w)[0] == pytest.approx(0.3 * 1.0 / cycle)


def test_no_pop_when_the_leader_changes():
    a, b = marker_pair()
    g = SyncGroup([a, b], "markers")
    w, v = np.array([0.6, 0.4]), np.array([0.4, 0.6])
    g.advance(w, 0.37)
    before = g.times(w)
    g.advance(v, 0.0)  # b leads now; no time has passed
    assert g.times(v) == pytest.approx(before, abs=1e-12)
    g.advance(v, 1e-4)
    assert np.abs(np.subtract(g.times(v), before)).max() < 1e-3


def test_a_clip_without_the_pattern_follows_by_phase():
    a, _ = marker_pair()
    idle = Track(0.0, 2.0)  # no markers
    g = SyncGroup([a, idle], "markers")
    assert g.free == [1]
    w = np.array([1.0, 0.0])
    g.advance(w, 0.35)  # a at 0.35: half way from its left (0.1) to its right (0.6)
    ta, ti = g.times(w)
    assert ta == pytest.approx(0.35)
    # segment 0 (left -> right) a fraction 0.5 through: the idle at half its first half
    assert ti == pytest.approx(0.5 * 1.0)


def test_set_phase_places_the_group():
    a, b = marker_pair()
    g = SyncGroup([a, b], "phase")
    w = np.array([0.5, 0.5])
    g.set_phase(0.5, w)
    assert g.times(w) == pytest.approx([0.5, 0.4])


def test_foot_markers_at_the_lowest_point_of_each_contact():
    times = np.arange(120) / 120.0  # one 1 s cycle, its end excluded
    height = 0.1 + 0.1 * np.cos(2 * np.pi * (times - 0.3))  # lowest at 0.8
    ankle = np.stack([np.zeros_like(times), height, np.zeros_like(times)], axis=1)
    ms = foot_markers(ankle, times, 1.0, "left")
    assert len(ms) == 1 and ms[0][1] == "left" and ms[0][0] == pytest.approx(0.8, abs=1 / 120)
    flat = np.zeros((120, 3))
    assert foot_markers(flat, times, 1.0, "left") == []  # never lifted: no markers


def test_markers_start_the_leader_at_its_clip_start():
    a, b = marker_pair()
    g = SyncGroup([a, b], "markers")
    w = np.array([1.0, 0.0])
    assert g.times(w)[0] == pytest.approx(0.0, abs=1e-12)
    assert g.cycles(w) == pytest.approx(0.0)
    g.advance(w, 1.0)
    assert g.cycles(w) == pytest.approx(1.0) and g.times(w)[0] == pytest.approx(0.0, abs=1e-9)


def test_markers_near_are_where_the_leader_reaches_its_markers():
    a, b = marker_pair()
    g = SyncGroup([a, b], "markers")
    w = np.array([1.0, 0.0])  # a alone: its own pace, its markers at 0.1 and 0.6 of each second
    g.advance(w, 0.3)
    near = g.markers_near(w, 1.0, 1.0)
    assert [(round(dt, 9), label) for dt, label in near] == [
        (-0.7, "right"), (-0.2, "left"), (0.3, "right"), (0.8, "left")]
    g2 = SyncGroup([a, b], "markers")
    w2 = np.array([0.5, 0.5])  # the cycle 0.9 s: a's markers come 0.9 x as often apart
    g2.advance(w2, 0.0)
    got = [round(dt, 9) for dt, _ in g2.markers_near(w2, 0.0, 1.0)]
    assert got == [round(0.1 * 0.9, 9), round(0.6 * 0.9, 9), round(1.1 * 0.9, 9)]
    assert SyncGroup([a, b], "phase").markers_near(w, 1.0, 1.0) == []
