"""The state machine after Godot's tests/scene/test_animation_state_machine.cpp: states A, B, C, each a
2 s clip played once, the machine in A, stepped by hand in 0.1 s steps; the exact state and the time
in it after each step. Then cross-fades, the switch modes' times, conditions, nesting, determinism."""

from __future__ import annotations

import pytest

from viewer.anim.clip import Clip
from viewer.playback.graph import Graph, parse
from viewer.playback.graph_run import GraphRun
from viewer.playback.state_machine import MachinePlayer, builder

STEP = 0.1
CLIPS = {name: Clip(name, 2.0, ()) for name in ("A", "B", "C")}


def machine(transitions, lengths=None, loop=False):
    clips = dict(CLIPS)
    for name, length in (lengths or {}).items():
        clips[name] = Clip(name, length, ())
    doc = {"root": {"type": "machine", "start": "A",
                    "states": {n: {"type": "clip", "clip": n, "loop": loop} for n in ("A", "B", "C")},
                    "transitions": transitions}}
    graph = parse(doc)
    build = builder(lambda name: clips[name], lambda clip, given: ())
    return build(graph.root)


def advance(m: MachinePlayer, seconds: float, params: dict | None = None):
    for _ in range(int(round(seconds / STEP))):
        m.advance(STEP, params or {})


def where(m: MachinePlayer) -> tuple[str, float]:
    return m.current, round(m.player.time(), 9)


def tr(src, dst, switch, priority, *when, duration=0.0):
    return {"from": src, "to": dst, "switch": switch, "priority": priority, "when": list(when),
            "duration": duration}


def test_a_waiting_at_end_transition_does_not_block_a_lower_priority_one():
    m = machine([tr("A", "B", "at_end", 1), tr("A", "C", "immediate", 2, "go")])
    advance(m, 0.6)
    assert where(m) == ("A", 0.6)
    advance(m, 0.2, {"go": True})
    assert where(m) == ("C", 0.2)  # switched at 0.6, then two steps in C


def test_at_end_still_waits_for_the_end_of_the_state():
    m = machine([tr("A", "B", "at_end", 1), tr("A", "C", "immediate", 2, "go")])
    advance(m, 1.5)
    assert where(m) == ("A", 1.5)
    advance(m, 0.4)
    assert where(m) == ("A", 1.9)
    advance(m, 0.1)
    assert where(m) == ("B", 0.0)  # A ended at exactly 2.0
    advance(m, 0.5)
    assert where(m) == ("B", 0.5)


@pytest.mark.parametrize("preferred_first", [True, False])
def test_priority_not_declaration_order_decides(preferred_first):
    b, c = tr("A", "B", "immediate", 1, "go"), tr("A", "C", "immediate", 2, "go")
    m = machine([b, c] if preferred_first else [c, b])
    advance(m, 0.6)
    assert where(m) == ("A", 0.6)
    advance(m, 0.2, {"go": 1})
    assert where(m) == ("B", 0.2)


def test_equal_priority_picks_the_last_declared():
    m = machine([tr("A", "B", "immediate", 1, "go"), tr("A", "C", "immediate", 1, "go")])
    advance(m, 0.1, {"go": True})
    assert where(m) == ("C", 0.1)


def test_a_ready_sync_transition_is_not_blocked_and_starts_at_the_old_phase():
    m = machine([tr("A", "B", "at_end", 1), tr("A", "C", "sync", 2, "go")])
    advance(m, 0.6)
    advance(m, 0.2, {"go": True})
    assert where(m) == ("C", 0.8)  # entered at A's phase 0.3 (0.6 of 2 s), then 0.2 on


def test_at_end_mid_step_switches_at_the_exact_moment():
    m = machine([tr("A", "B", "at_end", 1)], lengths={"A": 0.25})
    advance(m, 0.2)
    assert where(m) == ("A", 0.2)
    advance(m, 0.1)
    assert m.current == "B" and m.player.time() == pytest.approx(0.05, abs=1e-12)


def test_at_end_on_a_looping_state_waits_for_the_cycle_to_end():
    m = machine([tr("A", "B", "at_end", 1, "go")], loop=True)
    advance(m, 0.5, {"go": True})  # ready only when A's cycle ends, at 2.0
    assert where(m) == ("A", 0.5)
    advance(m, 1.5, {"go": True})
    assert where(m) == ("B", 0.0)


def test_cross_fade_weights_each_step_and_the_old_state_plays_on():
    m = machine([tr("A", "B", "immediate", 1, "go", duration=0.4)])
    advance(m, 0.5)
    expected = [(0.25, 0.6), (0.5, 0.7), (0.75, 0.8)]
    for wb, ta in expected:
        m.advance(STEP, {"go": True})
        weights = {c.name: (t, w) for c, t, w in m.entries({})}
        assert weights["B"][1] == pytest.approx(wb) and weights["A"][1] == pytest.approx(1 - wb)
        assert weights["A"][0] == pytest.approx(ta)
        assert m.transition is not None and m.progress() == pytest.approx(wb)
    m.advance(STEP, {})
    assert [(c.name, w) for c, t, w in m.entries({})] == [("B", 1.0)] and m.transition is None


def test_a_switch_during_a_fade_fades_out_what_is_audible():
    m = machine([tr("A", "B", "immediate", 1, "go", duration=0.4),
                 tr("B", "C", "immediate", 1, "on", duration=0.2)])
    m.advance(STEP, {"go": True})  # B at 0.25
    m.advance(STEP, {"on": True})  # switch to C: A 0.75, B 0.25 fade out from there
    w = {c.name: x for c, _, x in m.entries({})}
    assert w["C"] == pytest.approx(0.5) and w["A"] == pytest.approx(0.375) and w["B"] == pytest.approx(0.125)
    assert sum(w.values()) == pytest.approx(1.0)


def test_conditions_compare_parameters():
    m = machine([tr("A", "B", "immediate", 1, ["speed", ">", 0.5], ["jump", "==", 0])])
    advance(m, 0.1, {"speed": 0.5, "jump": 0})
    assert m.current == "A"
    advance(m, 0.1, {"speed": 0.6, "jump": 1})
    assert m.current == "A"
    advance(m, 0.1, {"speed": 0.6, "jump": 0})
    assert where(m) == ("B", 0.1)


def test_from_any_state():
    m = machine([tr("A", "B", "immediate", 1, "go"), tr("*", "C", "immediate", 1, "hit")])
    advance(m, 0.1, {"go": 1})
    advance(m, 0.1, {"hit": 1})
    assert where(m) == ("C", 0.1)
    advance(m, 0.1, {"hit": 1})  # already in C: "*" does not re-enter it
    assert where(m) == ("C", 0.2)


def nested_graph(transitions):
    inner = {"type": "machine", "start": "B", "states": {"B": {"type": "clip", "clip": "B", "loop": False},
                                                          "C": {"type": "clip", "clip": "C", "loop": False}},
             "transitions": [tr("B", "C", "at_end", 1)]}
    return {"parameters": {"go": [[0.0, 0], [0.5, 0], [0.5001, 1]]},
            "root": {"type": "machine", "start": "A",
                     "states": {"A": {"type": "clip", "clip": "A", "loop": False}, "inner": inner},
                     "transitions": transitions}}


def test_a_nested_machine_runs_its_own_transitions():
    doc = nested_graph([tr("A", "inner", "immediate", 1, "go")])
    graph = parse(doc)
    build = builder(lambda name: CLIPS[name], lambda clip, given: ())
    m = build(graph.root)
    advance(m, 0.3)
    advance(m, 0.1, {"go": 1})
    assert m.current == "inner" and m.player.current == "B"
    advance(m, 2.0)
    assert m.player.current == "C" and m.player.player.time() == pytest.approx(0.1, abs=1e-9)


def run_of(doc) -> GraphRun:
    graph: Graph = parse(doc)
    return GraphRun(graph, graph.parameters, builder(lambda name: CLIPS[name], lambda clip, given: ()))


def entries(run, t):
    return [(c.name, round(x, 12), round(w, 12)) for c, x, w in run.at(t)[0]]


def test_the_deterministic_run_is_a_function_of_t():
    doc = nested_graph([tr("A", "inner", "immediate", 1, "go", duration=0.3)])
    times = [0.0, 0.49, 0.6, 0.7123, 1.0, 2.6, 3.3]
    fresh = {t: entries(run_of(doc), t) for t in times}
    run = run_of(doc)
    assert {t: entries(run, t) for t in reversed(times)} == fresh  # any order, the same
    assert {t: entries(run, t) for t in times} == fresh
    # the keyed "go" turns on at 0.5001: the step starting at 30/60 s reads it 0, the next (31/60) 1
    assert entries(run, 0.51) == [("A", 0.51, 1.0)]
    into = 0.52 - 31 / 60
    assert entries(run, 0.52) == [("B", round(into, 12), round(into / 0.3, 12)),
                                  ("A", 0.52, round(1 - into / 0.3, 12))]
