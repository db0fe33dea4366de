"""A graph played over time: deterministic at any t (stepped from 0), or stepped live by the window's clock.

``Engine.evaluate(t)`` without a clock must be a function of t, as it is for springs: the graph is
simulated from playback time 0 in fixed STEP steps (parameters read at each step's start), the
last part-step added, with a snapshot every second and the furthest and the last step kept, so
evaluating forward costs a step or two and any t at most a second of steps. Live (``step_live``), the window's
clock steps one run by each frame's dt with the parameters as they are now (a slider moves it on
from where it is, not the whole history); a jump in time re-seeds it from the deterministic run.
"""

from __future__ import annotations

import math

import numpy as np

from ..anim.clip import Clip
from ..anim.hierarchy import local_matrices, local_to_world
from ..anim.sampling import sample
from ..anim.sync import foot_markers
from .graph import Graph, GraphError, is_constant, parse, value_at
from .state_machine import Entry, builder

STEP = 1.0 / 60.0  # the step the deterministic run takes (as springs do)
SNAPSHOT = 60  # steps between kept snapshots
MARKER_RATE = 240.0  # samples per second the foot contacts are found at
LIVE_JUMP = 0.5  # seconds: a live step larger than this (or backwards) is a seek


class GraphRun:
    """One graph with fixed parameter values (constants or keys over time), evaluated at any t."""

    def __init__(self, graph: Graph, values: dict, build):
        self.graph, self.values, self.build = graph, dict(values), build
        self._snaps = {0: build(graph.root)}
        self._head = (0, self._snaps[0].clone())
        self._last = self._head
        self._cache: tuple[float, list[Entry], object] | None = None

    def params_at(self, t: float) -> dict:
        return {name: value_at(v, t) for name, v in self.values.items()}

    def player_at(self, t: float):
        """The root's run at playback time t (a copy the caller may keep; do not step it)."""
        t = max(float(t), 0.0)
        k = int(math.floor(t / STEP + 1e-9))
        # the nearest run at or before step k: the furthest, the last asked for (a replay from 0, as
        # springs do, walks forward again), or a snapshot
        starts = [(i, q) for i, q in (self._head, self._last) if i <= k]
        j = max(i for i in self._snaps if i <= k)
        starts.append((j, self._snaps[j]))
        j, p = max(starts, key=lambda item: item[0])
        p = p.clone()
        for i in range(j, k):
            p.advance(STEP, self.params_at(i * STEP))
            if (i + 1) % SNAPSHOT == 0 and (i + 1) not in self._snaps:
                self._snaps[i + 1] = p.clone()
        if k >= self._head[0]:
            self._head = (k, p.clone())
        self._last = (k, p.clone())
        rest = t - k * STEP
        if rest > 0:
            p.advance(rest, self.params_at(k * STEP))
        return p

    def at(self, t: float) -> tuple[list[Entry], object]:
        """(what plays at t, the root's run at t)."""
        if self._cache is None or self._cache[0] != t:
            p = self.player_at(t)
            self._cache = (t, p.entries(self.params_at(max(t, 0.0))), p)
        return self._cache[1], self._cache[2]

    def span(self) -> tuple[float, float]:
        """From 0 to the last key of a keyed parameter, or one cycle of what plays at 0."""
        ends = [float(v[-1][0]) for v in self.values.values() if not is_constant(v)]
        if ends and max(ends) > 0:
            return (0.0, max(ends))
        p = self.player_at(0.0)
        seconds = p.to_end(self.params_at(0.0))
        return (0.0, seconds if math.isfinite(seconds) and seconds > 0 else 1.0)


class GraphPlayback:
    """The Engine's graph: parsed from AnimState.graph, a GraphRun per parameter set, the live run."""

    def __init__(self, engine, document: dict):
        self.engine = engine
        self.graph = parse(document)
        self._markers: dict[int, tuple] = {}
        self.build = builder(engine.clip_required, self.markers_of)
        try:
            self.build(self.graph.root)  # every clip resolved now: an unknown name fails here
        except ValueError as e:  # a blend space's own refusal (points too close to tell apart)
            raise GraphError(str(e)) from None
        self._run: GraphRun | None = None
        self._run_key = None
        self.live = None  # (t, run at t) while the window's clock steps it
        self.live_t: float | None = None
        self.clocked = False  # set by each Engine.evaluate: True when a clock (spring_dt) drives it

    def values(self) -> dict:
        return {**self.graph.parameters, **self.engine.state.params}

    def run(self) -> GraphRun:
        values = self.values()
        key = repr(sorted(values.items()))
        if self._run is None or key != self._run_key:
            self._run, self._run_key = GraphRun(self.graph, values, self.build), key
        return self._run

    def entries(self, t: float) -> list[Entry]:
        """What plays at t: the live run where the last evaluation was the clock's (``clocked``), else
        the deterministic run from 0, so an exact evaluation is a function of t whatever the window did."""
        if self.clocked and self.live is not None and self.live_t == t:
            return self.live.entries(self.run().params_at(t))
        return self.run().at(t)[0]

    def player(self, t: float):
        """The root's run at t (the live one when the clock steps it): the pad reads it."""
        if self.live is not None and self.live_t == t:
            return self.live
        return self.run().at(t)[1]

    def step_live(self, t: float) -> None:
        """The window's clock moved to t: step the live run on by the difference (re-seed on a jump)."""
        run = self.run()
        if self.live is None or self.live_t is None or not 0.0 <= t - self.live_t <= LIVE_JUMP:
            self.live = run.player_at(t)
        elif t > self.live_t:
            self.live.advance(t - self.live_t, run.params_at(self.live_t))
        self.live_t = t

    def markers_of(self, clip: Clip, given) -> tuple:
        """The graph's markers for the clip, or each foot's contacts found from it (cached)."""
        if given is not None:
            return tuple(given)
        if id(clip) not in self._markers:
            self._markers[id(clip)] = tuple(contact_markers(self.engine, clip))
        return self._markers[id(clip)]


def contact_markers(engine, clip: Clip) -> list[tuple[float, str]]:
    """Markers "left" / "right" where each foot of the engine's humanoid is down (anim/sync.foot_markers);
    none without legs."""
    human = engine.motion.human
    feet = {side: human.joints.get(f"{side}_foot") for side in ("left", "right")}
    length = clip.duration - clip.start
    if length <= 0 or any(j is None for j in feet.values()):
        return []
    n = max(int(math.ceil(length * MARKER_RATE)), 8)
    times = clip.start + length * np.arange(n) / n
    skel = engine.model.skeleton
    pose = sample(clip, skel, times)
    world = local_to_world(skel, local_matrices(skel, pose.translation, pose.rotation, pose.scale))
    out = []
    for side, j in feet.items():
        out += foot_markers(world[:, j, :3, 3], times, human.leg_length, side)
    return sorted(out)
