"""The animation graph as plain data: a JSON document parsed into specs, validated with one line per problem.

A graph is one motion, the ``root``, with default ``parameters``. A motion is one of

  {"type": "clip", "clip": "walk", "rate": 1.0, "loop": true}
  {"type": "blend1d", "parameter": "speed", "axis": {"min": 0, "max": 4, "snap": 0, "wrap": false,
   "smoothing": 0}, "sync": "none|phase|markers", "samples": [{"clip": "walk", "at": 1.5, "rate": 1}],
   "markers": {"walk": [[0.45, "left"], [0.0, "right"]]}}
  {"type": "blend2d", "parameters": ["x", "y"], "axes": [{...}, {...}], "samples": [{"clip": ..., "at": [x, y]}],
   "mode": "cartesian|directional"}
  {"type": "machine", "start": "idle", "states": {"idle": MOTION, ...},
   "transitions": [{"from": "idle", "to": "move", "when": [["speed", ">", 0.1], "moving"],
                    "duration": 0.25, "switch": "immediate|sync|at_end", "priority": 1}]}

A parameter's value is a number (true / false count as 1 / 0) or keys over playback time
[[t0, v0], [t1, v1], ...] (linear between, held outside). Conditions are all required; a bare name
is "that parameter is not 0"; where the graph declares ``parameters``, every name it reads must be one
of them (a misspelled name would read 0 for ever), and without them a name read but never set reads 0.
Keys a motion does not take are refused (a misspelled "smoothng" would be ignored), except "comment".
Priorities as Godot's: the lower number wins, then the transition declared last. "markers" missing for a clip: its foot
contacts are found from the clip.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..anim.blend_space import Axis, BlendSpace1D, BlendSpace2D, DirectionalBlendSpace, Sample
from ..anim.sync import SYNCS

SWITCHES = ("immediate", "sync", "at_end")
OPS = (">", ">=", "<", "<=", "==", "!=")
MODES_2D = ("cartesian", "directional")


class GraphError(ValueError):
    """A graph that cannot be used; ``str()`` is one line naming where in the graph."""


@dataclass(frozen=True)
class ClipSpec:
    clip: str
    rate: float = 1.0
    loop: bool = True


@dataclass(frozen=True)
class SampleSpec:
    clip: str
    at: tuple[float, ...]
    rate: float = 1.0


@dataclass(frozen=True)
class BlendSpec:
    samples: tuple[SampleSpec, ...]
    axes: tuple[Axis, ...]
    parameters: tuple[str, ...]
    sync: str = "phase"
    markers: dict = field(default_factory=dict)  # clip -> ((time, label), ...), given in the graph
    mode: str = "cartesian"  # 2-D: cartesian (Delaunay) | directional (Unity's freeform directional)

    @property
    def dims(self) -> int:
        return len(self.axes)


@dataclass(frozen=True)
class Condition:
    parameter: str
    op: str = "!="
    value: float = 0.0

    def holds(self, params: dict) -> bool:
        x = float(params.get(self.parameter, 0.0))
        return {">": x > self.value, ">=": x >= self.value, "<": x < self.value, "<=": x <= self.value,
                "==": x == self.value, "!=": x != self.value}[self.op]


@dataclass(frozen=True)
class TransitionSpec:
    src: str  # a state name, or "*": from any state
    dst: str
    when: tuple[Condition, ...] = ()
    duration: float = 0.0
    switch: str = "immediate"
    priority: int = 1
    order: int = 0  # declaration order: breaks priority ties (the last declared wins)


@dataclass(frozen=True)
class MachineSpec:
    states: dict  # name -> ClipSpec | BlendSpec | MachineSpec
    start: str
    transitions: tuple[TransitionSpec, ...] = ()


@dataclass(frozen=True)
class Graph:
    root: object
    parameters: dict  # name -> default value (a number or keys)


def load_graph(path: str | Path) -> dict:
    """The graph document of a JSON file; GraphError "FILE: problem" when it is not one."""
    from .state import read_json

    path = Path(path)
    try:
        data = read_json(path, str(path))
    except ValueError as e:
        raise GraphError(str(e)) from None
    try:
        parse(data)
    except GraphError as e:
        raise GraphError(f"{path}: {e}") from None
    return data


KEYS = {  # what each object of a graph may hold
    "graph": ("parameters", "root"),
    "clip": ("type", "clip", "rate", "loop"),
    "blend1d": ("type", "parameter", "axis", "sync", "samples", "markers", "mode"),
    "blend2d": ("type", "parameters", "axes", "sync", "samples", "markers", "mode"),
    "machine": ("type", "start", "states", "transitions"),
    "sample": ("clip", "at", "rate"),
    "axis": ("min", "max", "snap", "wrap", "smoothing"),
    "transition": ("from", "to", "when", "duration", "switch", "priority"),
}


def _only(node: dict, kind: str, where: str) -> None:
    extra = [k for k in node if k not in KEYS[kind] and k != "comment"]
    if extra:
        raise GraphError(f"{where}: unknown key {extra[0]!r} (expected: {', '.join(KEYS[kind])})")


def parse(data) -> Graph:
    """The specs of a graph document (a dict as JSON gives it); GraphError naming the place."""
    if not isinstance(data, dict) or "root" not in data:
        raise GraphError("a graph is a JSON object with a \"root\" motion")
    _only(data, "graph", "the graph")
    params = data.get("parameters", {})
    if not isinstance(params, dict):
        raise GraphError("\"parameters\" must be an object of name: value")
    for name, value in params.items():
        check_value(value, f"parameter {name!r}")
    graph = Graph(_motion(data["root"], "root"), dict(params))
    if "parameters" in data:
        for where, name in parameters_read(graph):
            if name not in params:
                raise GraphError(f"{where}: parameter {name!r} is not declared (parameters: "
                                 f"{', '.join(params) or 'none'})")
    return graph


def _walk(spec, where: str, clips: list, params: list) -> None:
    if isinstance(spec, ClipSpec):
        clips.append((where, spec.clip))
    elif isinstance(spec, BlendSpec):
        clips += [(f"{where}, sample {k}", s.clip) for k, s in enumerate(spec.samples)]
        params += [(where, p) for p in spec.parameters]
    else:
        for name, state in spec.states.items():
            _walk(state, f"{where}, state {name!r}", clips, params)
        params += [(f"{where}, transition {k}", c.parameter) for k, t in enumerate(spec.transitions) for c in t.when]


def parameters_read(graph: Graph) -> list[tuple[str, str]]:
    """(where, name) for every parameter a blend space or a condition of the graph reads."""
    clips, params = [], []
    _walk(graph.root, "root", clips, params)
    return params


def check_clips(graph: Graph, model) -> None:
    """GraphError at the first clip the graph plays that ``model`` lacks, naming its place (a state
    entered late would otherwise fail mid-run)."""
    from .schedule import clip_of
    from .state import EngineError

    clips: list = []
    _walk(graph.root, "root", clips, [])
    for where, name in clips:
        try:
            clip_of(model, name)
        except EngineError as e:  # its text lists the model's clips
            raise GraphError(f"{where}: {e}") from None


def check_value(value, where: str):
    """A parameter value: a finite number / bool, a pair (2-D), or keys [[t, v], ...]; else GraphError."""
    if isinstance(value, bool) or _number(value):
        return
    if isinstance(value, list) and value and all(isinstance(k, list) and len(k) == 2 and _number(k[0])
                                                 and (_number(k[1]) or isinstance(k[1], bool)) for k in value):
        if any(b[0] < a[0] for a, b in zip(value, value[1:], strict=False)):
            raise GraphError(f"{where}: key times must not decrease")
        return
    raise GraphError(f"{where}: expected a number or keys [[t, v], ...], got {json.dumps(value, default=str)[:60]}")


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _motion(node, where: str):
    if not isinstance(node, dict) or "type" not in node:
        raise GraphError(f"{where}: a motion is an object with a \"type\" (clip, blend1d, blend2d, machine)")
    kind = node["type"]
    if kind in ("clip", "blend1d", "blend2d", "machine"):
        _only(node, kind, where)
    if kind == "clip":
        return ClipSpec(_str(node, "clip", where), _num(node, "rate", where, 1.0), bool(node.get("loop", True)))
    if kind in ("blend1d", "blend2d"):
        return _blend(node, where, 1 if kind == "blend1d" else 2)
    if kind == "machine":
        return _machine(node, where)
    raise GraphError(f"{where}: unknown motion type {kind!r} (clip, blend1d, blend2d, machine)")


def _str(node, key, where, default=None) -> str:
    value = node.get(key, default)
    if not isinstance(value, str) or not value:
        raise GraphError(f"{where}: \"{key}\" must be a name")
    return value


def _num(node, key, where, default) -> float:
    value = node.get(key, default)
    if not _number(value):
        raise GraphError(f"{where}: \"{key}\" must be a finite number")
    return float(value)


def _axis(node, where: str, positions: list[float]) -> Axis:
    node = node if isinstance(node, dict) else {}
    _only(node, "axis", where)
    lo = min(positions) if positions else 0.0
    hi = max(positions) if positions else 1.0
    try:
        return Axis(_num(node, "min", where, lo), _num(node, "max", where, hi if hi > lo else lo + 1.0),
                    _num(node, "snap", where, 0.0), bool(node.get("wrap", False)),
                    _num(node, "smoothing", where, 0.0))
    except GraphError:
        raise
    except ValueError as e:  # Axis's own checks (a range, a negative snap)
        raise GraphError(f"{where}: {e}") from None


def _blend(node, where: str, dims: int) -> BlendSpec:
    samples = node.get("samples")
    if not isinstance(samples, list) or not samples:
        raise GraphError(f"{where}: \"samples\" must be a non-empty list")
    specs = []
    for k, s in enumerate(samples):
        w = f"{where}, sample {k}"
        if not isinstance(s, dict):
            raise GraphError(f"{w}: expected {{\"clip\": ..., \"at\": ...}}")
        _only(s, "sample", w)
        at = s.get("at")
        at = [at] if dims == 1 and _number(at) else at
        if not isinstance(at, list) or len(at) != dims or not all(_number(v) for v in at):
            raise GraphError(f"{w}: \"at\" must be {'a number' if dims == 1 else '[x, y]'}")
        rate = _num(s, "rate", w, 1.0)
        if rate <= 0:
            raise GraphError(f"{w}: \"rate\" must be positive")
        specs.append(SampleSpec(_str(s, "clip", w), tuple(float(v) for v in at), rate))
    if dims == 1:
        params = (_str(node, "parameter", where),)
        axes = (_axis(node.get("axis"), f"{where}, axis", [s.at[0] for s in specs]),)
    else:
        params = node.get("parameters")
        if not (isinstance(params, list) and len(params) == 2 and all(isinstance(p, str) and p for p in params)):
            raise GraphError(f"{where}: \"parameters\" must be two names [x, y]")
        axes_node = node.get("axes", [{}, {}])
        if not isinstance(axes_node, list) or len(axes_node) != 2:
            raise GraphError(f"{where}: \"axes\" must be two axes")
        axes = tuple(_axis(axes_node[d], f"{where}, axis {d}", [s.at[d] for s in specs]) for d in (0, 1))
        params = tuple(params)
    seen = {}
    for k, s in enumerate(specs):
        if s.at in seen:
            raise GraphError(f"{where}: samples {seen[s.at]} and {k} at the same point {list(s.at)}")
        seen[s.at] = k
    sync = node.get("sync", "phase")
    if sync not in SYNCS:
        raise GraphError(f"{where}: sync {sync!r}: expected one of {', '.join(SYNCS)}")
    mode = node.get("mode", "cartesian")
    if mode not in MODES_2D or (dims == 1 and mode != "cartesian"):
        raise GraphError(f"{where}: mode {mode!r}: expected {' or '.join(MODES_2D)} (2-D only)")
    spec = BlendSpec(tuple(specs), axes, params, sync, _markers(node.get("markers", {}), where), mode)
    try:  # built once here, so a space that cannot be (points too close) fails at load, not on entering its state
        blend_space(spec)
    except ValueError as e:
        raise GraphError(f"{where}: {e}") from None
    return spec


def blend_space(spec: BlendSpec):
    """The blend space of a spec, its samples keyed by their index in the spec."""
    samples = [Sample(k, s.at, s.rate) for k, s in enumerate(spec.samples)]
    if spec.dims == 1:
        return BlendSpace1D(samples, spec.axes[0])
    if spec.mode == "directional":
        return DirectionalBlendSpace(samples, spec.axes)
    return BlendSpace2D(samples, spec.axes)


def _markers(node, where: str) -> dict:
    if not isinstance(node, dict):
        raise GraphError(f"{where}: \"markers\" must be an object clip: [[time, label], ...]")
    out = {}
    for clip, ms in node.items():
        if not (isinstance(ms, list) and all(isinstance(m, list) and len(m) == 2 and _number(m[0])
                                              and isinstance(m[1], str) for m in ms)):
            raise GraphError(f"{where}: markers of {clip!r} must be [[time, label], ...]")
        out[clip] = tuple((float(t), label) for t, label in ms)
    return out


def _machine(node, where: str) -> MachineSpec:
    states = node.get("states")
    if not isinstance(states, dict) or not states:
        raise GraphError(f"{where}: \"states\" must be an object name: motion")
    parsed = {name: _motion(m, f"{where}, state {name!r}") for name, m in states.items()}
    start = node.get("start", next(iter(parsed)))
    if start not in parsed:
        raise GraphError(f"{where}: start state {start!r} is not one of the states")
    transitions = node.get("transitions", [])
    if not isinstance(transitions, list):
        raise GraphError(f"{where}: \"transitions\" must be a list")
    out = [_transition(t, f"{where}, transition {k}", parsed, k) for k, t in enumerate(transitions)]
    return MachineSpec(parsed, start, tuple(out))


def _transition(node, where: str, states: dict, order: int) -> TransitionSpec:
    if not isinstance(node, dict):
        raise GraphError(f"{where}: expected an object with \"from\" and \"to\"")
    _only(node, "transition", where)
    src, dst = _str(node, "from", where), _str(node, "to", where)
    for name in (src, dst):
        if name not in states and not (name == src == "*"):
            raise GraphError(f"{where}: no state named {name!r}")
    switch = node.get("switch", "immediate")
    if switch not in SWITCHES:
        raise GraphError(f"{where}: switch {switch!r}: expected one of {', '.join(SWITCHES)}")
    duration = _num(node, "duration", where, 0.0)
    if duration < 0:
        raise GraphError(f"{where}: \"duration\" must be >= 0")
    priority = node.get("priority", 1)
    if not isinstance(priority, int) or isinstance(priority, bool):
        raise GraphError(f"{where}: \"priority\" must be an integer")
    when = node.get("when", [])
    if not isinstance(when, list):
        raise GraphError(f"{where}: \"when\" must be a list of conditions")
    return TransitionSpec(src, dst, tuple(_condition(c, where) for c in when), duration, switch, priority, order)


def _condition(c, where: str) -> Condition:
    if isinstance(c, str) and c:
        return Condition(c)
    if isinstance(c, list) and len(c) == 3 and isinstance(c[0], str) and c[1] in OPS \
            and (_number(c[2]) or isinstance(c[2], bool)):
        return Condition(c[0], c[1], float(c[2]))
    raise GraphError(f"{where}: condition {json.dumps(c, default=str)[:60]}: expected a name or [name, op, value] "
                     f"with op one of {' '.join(OPS)}")


def value_at(value, t: float) -> float:
    """A parameter's value at playback time t (keys: linear between, held outside)."""
    if isinstance(value, bool) or _number(value):
        return float(value)
    times = [float(k[0]) for k in value]
    vals = [float(k[1]) for k in value]
    if t <= times[0]:
        return vals[0]
    for (t0, v0), (t1, v1) in zip(zip(times, vals, strict=True), zip(times[1:], vals[1:], strict=True), strict=False):
        if t < t1:
            return v0 + (v1 - v0) * (t - t0) / (t1 - t0) if t1 > t0 else v1
    return vals[-1]


def is_constant(value) -> bool:
    return isinstance(value, bool) or _number(value)
