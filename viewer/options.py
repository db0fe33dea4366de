"""The animation options: their command-line definition (pose, shot, render-anim, export, bench, crowd,
the window), one typed record of them (``AnimationOptions``: filled from a parsed command line by
``from_args``, where every CLI spelling is parsed once, or from the Python API's values by
``from_keywords``, never through text) and the engine's AnimState made from it (``state_from_options``,
``engine_for``)."""

from __future__ import annotations

import argparse
import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

from .errors import UsageError
from .playback.state import ShakeParams, Trigger


def add_animation_arguments(p):
    g = p.add_argument_group("animation")
    g.add_argument("--speed", type=float, default=1.0, help="playback speed (negative: backwards)")
    g.add_argument("--loop", default=None, choices=["loop", "once", "pingpong"],
                   help="loop mode (default: once for pose and shot, so a time past the end holds the last "
                        "frame; loop for render-anim and the window)")
    g.add_argument("--blend", metavar="CLIP_B:W", help="mix CLIP_B at weight W, --clip at 1 - W")
    g.add_argument("--then", metavar="CLIP_B", help="CLIP_B follows --clip (time on the combined timeline)")
    g.add_argument("--transition", type=float, default=0.3, metavar="D",
                   help="seconds of A blending into B for --then (default 0.3)")
    g.add_argument("--crossfade", metavar="CLIP_B", help="cross-fade from --clip to CLIP_B")
    g.add_argument("--at", type=float, default=0.0, metavar="T0", help="cross-fade start time")
    g.add_argument("--duration", type=float, default=0.5, metavar="D", help="cross-fade length")
    g.add_argument("--warp", action="store_true", help="phase-sync the cross-fade (walk/run in step)")
    g.add_argument("--layer", action="append", default=[], metavar="CLIP:SUBTREE[:W]",
                   help="override the subtree with CLIP at weight W (repeatable)")
    g.add_argument("--additive", action="append", default=[], metavar="CLIP[:W]",
                   help="add CLIP minus its first frame, at weight W (repeatable)")
    g.add_argument("--shake", metavar="PRESET|FILE.json",
                   help="the procedural shake: arm-shake, shiver, head-bob, hit-react or a JSON file")
    g.add_argument("--shake-set", action="append", default=[], metavar="KEY=VALUE",
                   help="set a shake parameter (speed, amplitude, attenuation, trans, rot, fade, bone); "
                        "vectors as x,y,z")
    g.add_argument("--trigger", action="append", default=[], metavar="PRESET@T0[:STRENGTH[:DURATION]]",
                   help="an event-triggered shake starting at T0 (repeatable)")
    g.add_argument("--bumps", type=int, default=None, metavar="SEED",
                   help="trigger shakes from a ride over rough terrain (seeded)")
    g.add_argument("--noise", type=float, default=None, metavar="AMPLITUDE",
                   help="band-limited noise shake, radians at the subtree root")
    g.add_argument("--noise-frequency", type=float, default=1.5)
    g.add_argument("--noise-seed", type=int, default=0)
    g.add_argument("--noise-bone", default=None)
    g.add_argument("--morph", action="append", default=[], metavar="MESH:TARGET=W",
                   help="set a morph target's weight by hand, over the clips (TARGET: name or index; "
                        "repeatable; `viewer info` lists them)")
    g.add_argument("--spring", metavar="CHAIN_ROOT", help="damped-spring secondary motion on a chain")
    g.add_argument("--spring-stiffness", type=float, default=120.0)
    g.add_argument("--spring-damping", type=float, default=8.0)
    g.add_argument("--spring-gravity", type=float, default=0.0)
    add_motion_arguments(g)
    add_graph_arguments(g)


def add_graph_arguments(g):
    """Blend spaces and state machines (playback/graph.py): one blend space from the command line, or a
    graph file with its parameters set."""
    g.add_argument("--blend-space", metavar="CLIP@X[,...] | CLIP@X:Y[,...]", default=None,
                   help="blend clips placed at points of a 1-D (CLIP@X) or 2-D (CLIP@X:Y) space by the --param "
                        "input (replaces --clip)")
    g.add_argument("--param", metavar="X[:Y]", default=None,
                   help="the blend space's input per axis: a number, or keys T0=V0,T1=V1,... over time")
    g.add_argument("--sync", default=None, choices=["none", "phase", "markers"],
                   help="keep the blended clips in step: each on its own clock, by normalized time (default), "
                        "or by the feet's contacts")
    g.add_argument("--graph", metavar="FILE.json", default=None,
                   help="an animation graph (blend spaces, state machines; README: Locomotion)")
    g.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="set a graph parameter: a number, true / false, or keys T0=V0,T1=V1,... (repeatable)")


def add_motion_arguments(g):
    """Motion from another file (retargeted), root motion, foot locking and look-at."""
    g.add_argument("--motion", metavar="FILE[:CLIP]", default=None,
                   help="play CLIP (default: the first) of another file (BVH, FBX, glTF, .x) retargeted "
                        "onto this character; it becomes the default --clip")
    g.add_argument("--bone-map", metavar="FILE.json", default=None,
                   help="override the automatic bone map: {\"target joint\": \"source joint\" | null}")
    g.add_argument("--root-motion", default="clip", choices=["clip", "in-place", "world"],
                   help="the hips as keyed, held in place, or moving on through the world across loops")
    g.add_argument("--foot-lock", type=float, nargs="?", const=1.0, default=0.0, metavar="W",
                   help="lock the feet where the clip's contacts are detected (two-bone IK), weight W (1)")
    g.add_argument("--look-at", metavar="X,Y,Z", default=None, help="aim the head and eyes at a world point")
    g.add_argument("--look-weight", type=float, default=1.0)
    g.add_argument("--follow", action="store_true", help="the camera follows the hips (render-anim, window)")


def defaults() -> argparse.Namespace:
    """Every animation option at its command-line default (the API starts from these)."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--clip", default=None)
    p.add_argument("--time", type=float, default=0.0)
    p.add_argument("--interp", default="auto", choices=["auto", "nearest", "linear", "cubic"])
    add_animation_arguments(p)
    return p.parse_args([])


_DEFAULTS = vars(defaults())  # every option's name (the API's keywords) and its command-line default
KEYWORDS = frozenset(_DEFAULTS)




@dataclass(frozen=True)
class Layer:
    """--layer CLIP:SUBTREE[:W]: the subtree under SUBTREE played from CLIP at ``weight``."""

    clip: str
    subtree: str
    weight: float = 1.0


@dataclass(frozen=True)
class Additive:
    """--additive CLIP[:W]: CLIP minus its first frame, added at ``weight``."""

    clip: str
    weight: float = 1.0


@dataclass(frozen=True)
class MorphWeight:
    """--morph MESH:TARGET=W: a morph target's weight by hand (TARGET: name or index text)."""

    mesh: str
    target: str
    weight: float
    spelled: str = ""  # as the user wrote it, for the error line naming it


@dataclass
class MixOptions:
    """What the mixer plays over --clip: a follower, a cross-fade, a blend, override and additive layers."""

    blend: tuple[str, float] | None = None
    then: str | None = None
    transition: float = 0.3
    crossfade: str | None = None
    at: float = 0.0
    duration: float = 0.5
    warp: bool = False
    layers: list[Layer] = field(default_factory=list)
    additives: list[Additive] = field(default_factory=list)


@dataclass
class ShakeOptions:
    """The procedural shake (``params`` None: off), event-triggered shakes and the rough-terrain seed."""

    params: ShakeParams | None = None
    triggers: list[Trigger] = field(default_factory=list)
    bumps: int | None = None


@dataclass(frozen=True)
class NoiseOptions:
    amplitude: float
    frequency: float = 1.5
    seed: int = 0
    bone: str | None = None


@dataclass(frozen=True)
class SpringOptions:
    chain: str
    stiffness: float = 120.0
    damping: float = 8.0
    gravity: float = 0.0


@dataclass
class MotionOptions:
    """A retargeted motion file (attached by viewer.api / cli.common) and the motion layers."""

    file: str | None = None  # FILE[:CLIP]
    bone_map: str | None = None
    root_motion: str = "clip"
    foot_lock: float = 0.0
    look_at: tuple[float, float, float] | None = None
    look_weight: float = 1.0
    follow: bool = False


@dataclass
class GraphOptions:
    """A blend space or a graph file as its document (playback/graph.py), and its parameters."""

    document: dict
    params: dict = field(default_factory=dict)
    file: str | None = None  # the graph file it was read from (its errors name it)


@dataclass
class AnimationOptions:
    """Every animation option, parsed: what ``viewer pose / shot / render-anim / export / bench / crowd``, the
    window and ``viewer.api`` play. ``from_args`` reads an argparse Namespace (every CLI spelling parsed
    here, once); ``from_keywords`` the API's Python values (tuples, dicts, lists), never turned into
    text; ``state_from_options`` makes the engine's AnimState."""

    clip: str | None = None  # a clip's name or index text; "none": the rest pose
    time: float = 0.0
    interp: str = "auto"
    speed: float = 1.0
    loop: str | None = None  # None: the command's default mode
    mix: MixOptions = field(default_factory=MixOptions)
    shake: ShakeOptions = field(default_factory=ShakeOptions)
    noise: NoiseOptions | None = None
    spring: SpringOptions | None = None
    morph: list[MorphWeight] = field(default_factory=list)
    motion: MotionOptions = field(default_factory=MotionOptions)
    graph: GraphOptions | None = None

    @classmethod
    def from_args(cls, args) -> AnimationOptions:
        """The options of a parsed command line (a Namespace of add_animation_arguments and --clip /
        --time / --interp); a missing one is at its default. UsageError with one line on bad text."""
        flat = dict(_DEFAULTS)
        flat.update({k: getattr(args, k) for k in KEYWORDS if hasattr(args, k)})
        return _from_flat(flat)

    @classmethod
    def from_keywords(cls, clip=None, time: float = 0.0, **options) -> AnimationOptions:
        """The options of the Python API's keywords (viewer.api: ``Character.pose`` / ``engine``): typed values
        (blend=("idle", 0.3), shake={"amplitude": 0.3}, look_at=(0, 1.6, 2), morph={"Head:Surprised": 1},
        set={"speed": 1.5}, ...); a text value is read as the command line spells it."""
        unknown = sorted(set(options) - KEYWORDS)
        if unknown:
            raise UsageError(f"unknown option(s) {', '.join(unknown)} (known: {', '.join(sorted(KEYWORDS))})")
        flat = dict(_DEFAULTS)
        flat.update(options, clip=None if clip is None else (clip if isinstance(clip, str) else str(int(clip))),
                    time=float(time))
        return _from_flat(flat)




def _from_flat(flat: dict) -> AnimationOptions:
    """One option per keyword (the Namespace's names) into the typed record, checked in the CLI's order."""
    mix = _mix_options(flat)
    graph = _graph_options(flat, mix)
    noise = None if flat["noise"] is None else NoiseOptions(
        float(flat["noise"]), float(flat["noise_frequency"]), int(flat["noise_seed"]), flat["noise_bone"])
    spring = SpringOptions(flat["spring"], float(flat["spring_stiffness"]), float(flat["spring_damping"]),
                           float(flat["spring_gravity"])) if flat["spring"] else None
    return AnimationOptions(clip=flat["clip"], time=float(flat["time"]), interp=flat["interp"],
                            speed=float(flat["speed"]), loop=flat["loop"], mix=mix, shake=_shake_options(flat),
                            noise=noise, spring=spring, morph=_morphs(flat["morph"]),
                            motion=_motion_options(flat), graph=graph)


def _items(value) -> list:
    """A repeatable option's entries: one text or record alone, or a list / tuple of them."""
    if value is None:
        return []
    return list(value) if isinstance(value, (list, tuple)) else [value]


def _split_weight(text: str) -> tuple[str, float | None]:
    """("name", weight) from "name:weight"; weight None when the text has no numeric suffix."""
    head, sep, tail = text.rpartition(":")
    if sep:
        try:
            return head, float(tail)
        except ValueError:
            pass
    return text, None


def _record(kind, value, where: str, expected: str):
    """``kind(*value)`` for a tuple / list from the API (numbers checked), UsageError otherwise."""
    try:
        fields = list(value)
        names = [f for f in kind.__dataclass_fields__ if f != "spelled"]
        return kind(*(float(v) if names[k] == "weight" else v for k, v in enumerate(fields)))
    except (TypeError, ValueError, IndexError):
        raise UsageError(f"{where} {value!r}: expected {expected}") from None


def _mix_options(flat: dict) -> MixOptions:
    """--blend, --then / --transition, --crossfade / --at / --duration / --warp, --layer and --additive."""
    m = MixOptions(then=flat["then"], transition=float(flat["transition"]), crossfade=flat["crossfade"],
                   at=float(flat["at"]), duration=float(flat["duration"]), warp=bool(flat["warp"]))
    if m.then and m.transition < 0:
        raise UsageError("--transition must be >= 0")
    if m.crossfade and m.duration < 0:
        raise UsageError("--duration must be >= 0")
    blend = flat["blend"]
    if isinstance(blend, str) and blend:
        name, w = _split_weight(blend)
        if w is None:
            raise UsageError(f"--blend {blend!r}: expected CLIP_B:WEIGHT")
        m.blend = (name, w)
    elif blend:
        if not isinstance(blend, (tuple, list)) or len(blend) != 2:
            raise UsageError(f"blend {blend!r}: expected (CLIP_B, WEIGHT)")
        pair = _record(Additive, blend, "blend", "(CLIP_B, WEIGHT)")
        m.blend = (pair.clip, pair.weight)
    for spec in _items(flat["layer"]):
        m.layers.append(_layer(spec))
    for spec in _items(flat["additive"]):
        if isinstance(spec, str):
            clip, w = _split_weight(spec)
            spec = Additive(clip, 1.0 if w is None else w)
        m.additives.append(spec if isinstance(spec, Additive) else
                           _record(Additive, spec, "additive", "(CLIP[, WEIGHT])"))
    return m


def _layer(spec) -> Layer:
    if isinstance(spec, Layer):
        return spec
    if not isinstance(spec, str):
        return _record(Layer, spec, "layer", "(CLIP, SUBTREE[, WEIGHT])")
    rest, w = _split_weight(spec)
    clip, sep, subtree = rest.partition(":")
    if not sep or not subtree:
        raise UsageError(f"--layer {spec!r}: expected CLIP:SUBTREE[:WEIGHT]")
    return Layer(clip, subtree, 1.0 if w is None else w)


def _morphs(value) -> list[MorphWeight]:
    """--morph MESH:TARGET=W texts, or the API's {"MESH:TARGET": W} / MorphWeight records."""
    if isinstance(value, dict):
        out = []
        for key, w in value.items():
            mesh, colon, target = str(key).rpartition(":")
            if not colon or isinstance(w, bool) or not isinstance(w, (int, float)):
                raise UsageError(f"morph {key!r}: {w!r}: expected {{\"MESH:TARGET\": WEIGHT}}")
            out.append(MorphWeight(mesh, target, w))
        return out
    return [spec if isinstance(spec, MorphWeight) else _morph(spec) if isinstance(spec, str) else
            _record(MorphWeight, spec, "morph", "(MESH, TARGET, WEIGHT)") for spec in _items(value)]


def _morph(spec: str) -> MorphWeight:
    """A mesh name may hold ':' (the last one splits)."""
    names, sep, value = str(spec).rpartition("=")
    mesh, colon, target = names.rpartition(":")
    try:
        weight = float(value)
    except ValueError:
        weight = None
    if not sep or not colon or weight is None:
        raise UsageError(f"--morph {spec!r}: expected MESH:TARGET=WEIGHT")
    return MorphWeight(mesh, target, weight, spec)


def _shake_options(flat: dict) -> ShakeOptions:
    """--shake PRESET|FILE (the API: also a dict of parameters or a ShakeParams), --shake-set, --trigger,
    --bumps."""
    from .playback.state import set_shake_param

    shake, sets = flat["shake"], flat["shake_set"]
    out = ShakeOptions(triggers=[_trigger(spec) for spec in _items(flat["trigger"])],
                       bumps=None if flat["bumps"] is None else int(flat["bumps"]))
    pairs = _shake_pairs(sets) + (list(shake.items()) if isinstance(shake, dict) else [])
    if not (pairs or (shake and not isinstance(shake, dict))):
        return out
    out.params = _shake_base(shake)
    for key, value in pairs:
        try:
            set_shake_param(out.params, key, value, "--shake-set")
        except ValueError as e:
            raise UsageError(str(e)) from None
    return out


def _shake_pairs(sets) -> list[tuple[str, object]]:
    if isinstance(sets, dict):
        return list(sets.items())
    out = []
    for kv in _items(sets):
        key, sep, value = kv.partition("=")
        if not sep:
            raise UsageError(f"--shake-set {kv!r}: expected KEY=VALUE")
        out.append((key.strip(), value.strip()))
    return out


def _shake_base(shake) -> ShakeParams:
    from .playback.state import load_shake, preset_names, shake_from_preset

    if isinstance(shake, ShakeParams):
        return copy.deepcopy(shake)
    if not shake or isinstance(shake, dict):
        return ShakeParams()
    try:
        if shake in preset_names():
            return shake_from_preset(shake)
        if str(shake).endswith(".json") or Path(shake).exists():
            return load_shake(shake)
    except ValueError as e:
        raise UsageError(f"--shake: {e}") from None
    raise UsageError(f"--shake {shake!r}: not a preset ({', '.join(preset_names())}) or a JSON file")


def _trigger(spec) -> Trigger:
    """PRESET@T0[:STRENGTH[:DURATION]], or the API's (PRESET, T0[, STRENGTH[, DURATION]]) / Trigger."""
    from .playback.state import preset_names

    if isinstance(spec, Trigger):
        return spec
    if isinstance(spec, str):
        preset, sep, rest = spec.partition("@")
        parts = rest.split(":") if sep else []
    else:
        items = list(spec) if isinstance(spec, (tuple, list)) else []
        preset, sep, parts = (items[0], "@", items[1:]) if items else ("", "", [])
    try:
        vals = [float(v) for v in parts]
    except (TypeError, ValueError):
        vals = []
    if not sep or not 1 <= len(vals) <= 3 or preset not in preset_names():
        raise UsageError(f"--trigger {spec!r}: expected PRESET@T0[:STRENGTH[:DURATION]] with PRESET "
                         f"one of {', '.join(preset_names())}")
    return Trigger(preset, *vals)


def _motion_options(flat: dict) -> MotionOptions:
    m = MotionOptions(file=flat["motion"], bone_map=flat["bone_map"], root_motion=flat["root_motion"] or "clip",
                      foot_lock=float(flat["foot_lock"] or 0.0), look_weight=float(flat["look_weight"]),
                      follow=bool(flat["follow"]))
    if not 0.0 <= m.foot_lock <= 1.0:
        raise UsageError("--foot-lock must be between 0 and 1")
    look = flat["look_at"]
    if look is not None:
        try:
            vals = [float(v) for v in (look.split(",") if isinstance(look, str) else look)]
        except (TypeError, ValueError):
            vals = []
        if len(vals) != 3:
            raise UsageError(f"--look-at {look!r}: expected X,Y,Z")
        m.look_at = tuple(vals)
    return m


def _graph_options(flat: dict, mix: MixOptions) -> GraphOptions | None:
    """--blend-space / --param / --sync or --graph / --set: the graph's document and its parameters."""
    from .playback.graph import GraphError, load_graph, parse

    space, graph, param, sync = flat["blend_space"], flat["graph"], flat["param"], flat["sync"]
    sets = flat["set"] or []
    if space is None and graph is None:
        if param is not None or sets or sync is not None:
            raise UsageError("--param and --sync need --blend-space, --set needs --graph or --blend-space")
        return None
    if graph is not None and sync is not None:
        raise UsageError("--sync is for --blend-space: a graph file gives each blend space its \"sync\"")
    if space is not None and graph is not None:
        raise UsageError("--blend-space and --graph: give one (a graph file holds its blend spaces)")
    if mix.then or mix.crossfade or mix.blend:
        raise UsageError("--blend-space / --graph make the base pose: not with --then, --crossfade or --blend")
    if flat["root_motion"] == "world":  # a graph's clips loop inside its own cycle: none is counted yet
        raise UsageError("--root-motion world does not follow a graph's cycles yet: use clip or in-place")
    try:
        if space is not None:
            doc = blend_space_graph(space, sync or "phase")
            out = GraphOptions(doc, _axis_params(param, len(doc["root"].get("parameters", ["x"]))))
        elif isinstance(graph, dict):
            parse(graph)
            out = GraphOptions(graph)
        else:
            out = GraphOptions(load_graph(graph), file=str(graph))
        values = _set_params(sets)
        _check_set_names(out.document, values, str(graph) if isinstance(graph, (str, Path)) else None)
        out.params.update(values)
    except GraphError as e:
        raise UsageError(str(e)) from None
    return out


def _check_set_names(document: dict, sets: dict, file: str | None) -> None:
    """--set of a name the graph neither declares nor reads would set nothing: refused, naming them."""
    from .playback.graph import parameters_read, parse

    known = dict.fromkeys([*document.get("parameters", {}), *(n for _, n in parameters_read(parse(document)))])
    for name in sets:
        if name not in known:
            where = f"{file}: " if file else ""
            raise UsageError(f"--set {name}: {where}the graph has no parameter {name!r} "
                             f"(parameters: {', '.join(known) or 'none'})")


def state_from_options(options: AnimationOptions, model, default_mode: str = "once"):
    """The engine's AnimState for parsed options (a fresh copy of every mutable part: the options stay as
    they are); clip and joint names are checked by ``engine_for``, morph targets here."""
    from .playback.state import AnimState

    o = options
    st = AnimState(time=o.time, interp=o.interp, speed=o.speed, mode=o.loop or default_mode)
    st.actions = _actions(o, model)
    if o.graph is not None:
        st.graph, st.params = copy.deepcopy(o.graph.document), copy.deepcopy(o.graph.params)
    if o.shake.params is not None:
        st.shake_enabled, st.shake = True, copy.deepcopy(o.shake.params)
    st.triggers = [copy.deepcopy(t) for t in o.shake.triggers]
    if o.shake.bumps is not None:
        from .playback.events import rough_terrain_triggers

        st.triggers += rough_terrain_triggers(seed=o.shake.bumps, duration=max(o.time, 10.0) + 10.0)
    st.morph_overrides = _morph_slots(o.morph, model)
    if o.noise is not None:
        n = st.noise
        n.enabled, n.amplitude, n.frequency, n.seed, n.bone = (True, o.noise.amplitude, o.noise.frequency,
                                                               o.noise.seed, o.noise.bone)
    if o.spring is not None:
        s = st.spring
        s.enabled, s.chain, s.stiffness, s.damping, s.gravity = (True, o.spring.chain, o.spring.stiffness,
                                                                 o.spring.damping, o.spring.gravity)
    m, om = st.motion, o.motion
    m.root_motion, m.foot_lock, m.look_at = om.root_motion, om.foot_lock, om.look_at
    m.look_weight, m.follow = om.look_weight, om.follow
    return st


def state_from_args(args, model, default_mode: str = "once"):
    """``state_from_options`` of a parsed command line."""
    return state_from_options(AnimationOptions.from_args(args), model, default_mode)


def _actions(o: AnimationOptions, model) -> list:
    """The mixer schedule for --clip, --then, --crossfade, --blend, --layer and --additive."""
    from .playback import schedule

    m = o.mix
    actions = schedule.play(o.clip)
    if m.then:
        actions = schedule.then(model, o.clip, m.then, m.transition)
    if m.crossfade:
        actions = schedule.crossfade(model, actions, m.crossfade, m.at, m.duration, m.warp)
    if m.blend is not None:
        actions = schedule.blend(actions, *m.blend)
    for layer in m.layers:
        actions.append(schedule.override_layer(layer.clip, layer.subtree, layer.weight))
    for add in m.additives:
        actions.append(schedule.additive_layer(add.clip, add.weight))
    return actions


def _morph_slots(morphs: list[MorphWeight], model) -> dict[int, float]:
    """{slot: weight}, the later of two on one target winning."""
    out = {}
    for mw in morphs:
        try:
            out[model.morph_slot(mw.mesh, mw.target)] = mw.weight
        except KeyError as e:
            raise UsageError(f"--morph {mw.spelled or f'{mw.mesh}:{mw.target}={mw.weight}'!r}: {e.args[0]}") from None
    return out


def engine_for(model, options, default_mode: str = "once"):
    """An Engine for the options (AnimationOptions, or a parsed command line), with every clip and joint
    name checked now (one-line errors)."""
    from .errors import ModelError
    from .playback.engine import Engine, EngineError

    if not isinstance(options, AnimationOptions):
        options = AnimationOptions.from_args(options)
    if options.graph is not None:
        _check_graph_clips(options.graph, model)
    try:
        engine = Engine(model, state_from_options(options, model, default_mode))
        engine.validate()
    except EngineError as e:
        graph = options.graph.file if options.graph is not None else None
        if graph is not None and str(e).startswith("graph: "):  # the graph file's problem
            raise UsageError(f"{graph}: {str(e)[len('graph: '):]} in {Path(model.path).name}") from None
        raise ModelError(model.path, str(e)) from None
    return engine


def _check_graph_clips(graph: GraphOptions, model) -> None:
    """Every clip the graph plays, checked now: one line naming the graph's place (or the file)."""
    from .errors import ModelError
    from .playback.graph import GraphError, check_clips, parse

    try:
        check_clips(parse(graph.document), model)
    except GraphError as e:
        if graph.file is not None:
            raise UsageError(f"{graph.file}: {e} in {Path(model.path).name}") from None
        raise ModelError(model.path, f"graph: {e}") from None


def blend_space_graph(spec: str, sync: str = "phase") -> dict:
    """The graph document of --blend-space CLIP@X,... (1-D, parameter "x") or CLIP@X:Y,... (2-D, "x", "y")."""
    samples = []
    for part in spec.split(","):
        clip, sep, at = part.strip().rpartition("@")
        try:
            coords = [float(v) for v in at.split(":")]
        except ValueError:
            coords = []
        if not sep or not clip or len(coords) not in (1, 2):
            raise UsageError(f"--blend-space {spec!r}: expected CLIP@X[,CLIP@X...] or CLIP@X:Y[,...]")
        samples.append({"clip": clip, "at": coords[0] if len(coords) == 1 else coords})
    dims = {1 if isinstance(s["at"], float) else 2 for s in samples}
    if len(dims) != 1:
        raise UsageError(f"--blend-space {spec!r}: every sample needs the same number of coordinates")
    root = {"type": "blend1d", "parameter": "x"} if dims == {1} else {"type": "blend2d", "parameters": ["x", "y"]}
    root.update(samples=samples, sync=sync)
    return {"parameters": {name: 0.0 for name in root.get("parameters", [root.get("parameter")])}, "root": root}


def _axis_params(value, dims: int) -> dict:
    """--param X[:Y] text, or the API's number (1-D) / (x, y) pair (2-D); each a number or keys."""
    if value is None:
        return {}
    if isinstance(value, str):
        parts = value.split(":")
    else:
        parts = [value] if dims == 1 or not isinstance(value, (tuple, list)) else list(value)
    if len(parts) != dims:
        raise UsageError(f"--param {value!r}: expected {'X' if dims == 1 else 'X:Y'} for this blend space")
    parts = [float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in parts]
    return {name: _param_value(v, "--param") for name, v in zip(("x", "y"), parts, strict=False)}


def _set_params(sets) -> dict:
    items = sets.items() if isinstance(sets, dict) else [str(kv).partition("=")[::2] for kv in sets]
    out = {}
    for name, value in items:
        if not name:
            raise UsageError(f"--set {name}={value}: expected NAME=VALUE")
        out[str(name).strip()] = _param_value(value, f"--set {name}")
    return out


def _param_value(value, where: str):
    """A number, true / false, or keys T0=V0,T1=V1,... (a list [[t, v], ...] from the API)."""
    if isinstance(value, (bool, int, float)) or isinstance(value, list):
        from .playback.graph import GraphError, check_value

        try:
            check_value(value, where)
        except GraphError as e:
            raise UsageError(str(e)) from None
        return value
    text = str(value).strip()
    if text.lower() in ("true", "false"):
        return text.lower() == "true"
    try:
        if "=" not in text:
            number = float(text)
            if not math.isfinite(number):
                raise ValueError
            return number
        keys = [[float(a), float(b)] for a, _, b in (k.partition("=") for k in text.split(","))]
        if not all(math.isfinite(x) for k in keys for x in k):
            raise ValueError
    except ValueError:
        raise UsageError(f"{where} {text!r}: expected a number, true / false, or T0=V0,T1=V1,...") from None
    if any(b[0] < a[0] for a, b in zip(keys, keys[1:], strict=False)):
        raise UsageError(f"{where} {text!r}: key times must not decrease")
    return keys
