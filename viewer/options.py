"""The animation options, one definition for the command line (pose, shot, render-anim, bench,
the window) and the Python API (viewer.api), which both turn them into an AnimState here."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from .errors import UsageError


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


def _split_weight(text: str) -> tuple[str, float | None]:
    """("name", weight) from "name:weight"; weight None when the text has no numeric suffix."""
    head, sep, tail = text.rpartition(":")
    if sep:
        try:
            return head, float(tail)
        except ValueError:
            pass
    return text, None


def state_from_args(args, model, default_mode: str = "once"):
    """An AnimState from parsed options; every clip and joint name is checked by ``engine_for``."""
    from .playback.state import AnimState

    st = AnimState(time=args.time, interp=args.interp, speed=args.speed, mode=args.loop or default_mode)
    st.actions = _actions(args, model)
    _graph_options(args, st)
    _shake_options(args, st)
    _trigger_options(args, st)
    st.morph_overrides = _morph_options(args.morph, model)
    if args.noise is not None:
        st.noise.enabled = True
        st.noise.amplitude = args.noise
        st.noise.frequency = args.noise_frequency
        st.noise.seed = args.noise_seed
        st.noise.bone = args.noise_bone
    if args.spring:
        st.spring.enabled = True
        st.spring.chain = args.spring
        st.spring.stiffness = args.spring_stiffness
        st.spring.damping = args.spring_damping
        st.spring.gravity = args.spring_gravity
    _motion_options(args, st)
    return st


def _motion_options(args, st):
    m = st.motion
    m.root_motion = getattr(args, "root_motion", "clip")
    m.foot_lock = float(getattr(args, "foot_lock", 0.0) or 0.0)
    if not 0.0 <= m.foot_lock <= 1.0:
        raise UsageError("--foot-lock must be between 0 and 1")
    look = getattr(args, "look_at", None)
    if look is not None:
        try:
            vals = [float(v) for v in (look.split(",") if isinstance(look, str) else look)]
        except (TypeError, ValueError):
            vals = []
        if len(vals) != 3:
            raise UsageError(f"--look-at {look!r}: expected X,Y,Z")
        m.look_at = tuple(vals)
    m.look_weight = float(getattr(args, "look_weight", 1.0))
    m.follow = bool(getattr(args, "follow", False))


def _actions(args, model) -> list:
    """The mixer schedule for --clip, --then, --crossfade, --blend, --layer and --additive."""
    from .playback import schedule

    if args.then and args.transition < 0:
        raise UsageError("--transition must be >= 0")
    if args.crossfade and args.duration < 0:
        raise UsageError("--duration must be >= 0")
    blend_clip = None
    if args.blend:
        blend_clip, w = _split_weight(args.blend)
        if w is None:
            raise UsageError(f"--blend {args.blend!r}: expected CLIP_B:WEIGHT")
    actions = schedule.play(args.clip)
    if args.then:
        actions = schedule.then(model, args.clip, args.then, args.transition)
    if args.crossfade:
        actions = schedule.crossfade(model, actions, args.crossfade, args.at, args.duration, args.warp)
    if blend_clip is not None:
        actions = schedule.blend(actions, blend_clip, w)
    for spec in args.layer:
        rest, w = _split_weight(spec)
        clip, sep, subtree = rest.partition(":")
        if not sep or not subtree:
            raise UsageError(f"--layer {spec!r}: expected CLIP:SUBTREE[:WEIGHT]")
        actions.append(schedule.override_layer(clip, subtree, 1.0 if w is None else w))
    for spec in args.additive:
        clip, w = _split_weight(spec)
        actions.append(schedule.additive_layer(clip, 1.0 if w is None else w))
    return actions


def _morph_options(specs: list[str], model) -> dict[int, float]:
    """--morph MESH:TARGET=W as {slot: weight}; a mesh name may hold ':' (the last one splits)."""
    out = {}
    for spec in specs:
        names, sep, value = spec.rpartition("=")
        mesh, colon, target = names.rpartition(":")
        try:
            weight = float(value)
        except ValueError:
            weight = None
        if not sep or not colon or weight is None:
            raise UsageError(f"--morph {spec!r}: expected MESH:TARGET=WEIGHT")
        try:
            out[model.morph_slot(mesh, target)] = weight
        except KeyError as e:
            raise UsageError(f"--morph {spec!r}: {e.args[0]}") from None
    return out


def _shake_options(args, st):
    from .playback.state import load_shake, preset_names, set_shake_param, shake_from_preset

    if not (args.shake or args.shake_set):
        return
    st.shake_enabled = True
    if args.shake:
        try:
            if args.shake in preset_names():
                st.shake = shake_from_preset(args.shake)
            elif args.shake.endswith(".json") or Path(args.shake).exists():
                st.shake = load_shake(args.shake)
            else:
                raise UsageError(f"--shake {args.shake!r}: not a preset ({', '.join(preset_names())}) "
                                 "or a JSON file")
        except ValueError as e:
            raise UsageError(f"--shake: {e}") from None
    for kv in args.shake_set:
        key, sep, value = kv.partition("=")
        if not sep:
            raise UsageError(f"--shake-set {kv!r}: expected KEY=VALUE")
        try:
            set_shake_param(st.shake, key.strip(), value.strip(), "--shake-set")
        except ValueError as e:
            raise UsageError(str(e)) from None


def _trigger_options(args, st):
    from .playback.state import Trigger, preset_names

    for spec in args.trigger:
        preset, sep, rest = spec.partition("@")
        parts = rest.split(":") if sep else []
        try:
            vals = [float(v) for v in parts]
        except ValueError:
            vals = []
        if not sep or not 1 <= len(vals) <= 3 or preset not in preset_names():
            raise UsageError(f"--trigger {spec!r}: expected PRESET@T0[:STRENGTH[:DURATION]] with PRESET "
                             f"one of {', '.join(preset_names())}")
        st.triggers.append(Trigger(preset, *vals))
    if args.bumps is not None:
        from .playback.events import rough_terrain_triggers

        st.triggers += rough_terrain_triggers(seed=args.bumps, duration=max(args.time, 10.0) + 10.0)


def engine_for(model, args, default_mode: str = "once"):
    """An Engine for the options, with every clip and joint name checked now (one-line errors)."""
    from .errors import ModelError
    from .playback.engine import Engine, EngineError

    try:
        engine = Engine(model, state_from_args(args, model, default_mode))
        engine.validate()
    except EngineError as e:
        graph = getattr(args, "graph", None)
        if isinstance(graph, (str, Path)) and str(e).startswith("graph: "):  # the graph file's problem
            raise UsageError(f"{graph}: {str(e)[len('graph: '):]} in {Path(model.path).name}") from None
        raise ModelError(model.path, str(e)) from None
    return engine


def _graph_options(args, st):
    """--blend-space / --param / --sync or --graph / --set into AnimState.graph and .params."""
    from .playback.graph import GraphError, load_graph, parse

    space, graph = getattr(args, "blend_space", None), getattr(args, "graph", None)
    param, sets = getattr(args, "param", None), getattr(args, "set", None) or []
    if space is None and graph is None:
        if param is not None or sets or getattr(args, "sync", None) is not None:
            raise UsageError("--param and --sync need --blend-space, --set needs --graph or --blend-space")
        return
    if graph is not None and getattr(args, "sync", None) is not None:
        raise UsageError("--sync is for --blend-space: a graph file gives each blend space its \"sync\"")
    if space is not None and graph is not None:
        raise UsageError("--blend-space and --graph: give one (a graph file holds its blend spaces)")
    if args.then or args.crossfade or args.blend:
        raise UsageError("--blend-space / --graph make the base pose: not with --then, --crossfade or --blend")
    try:
        if space is not None:
            st.graph = blend_space_graph(space, getattr(args, "sync", "phase") or "phase")
            st.params = _axis_params(param, len(st.graph["root"]["parameters"])
                                     if "parameters" in st.graph["root"] else 1)
        else:
            st.graph = graph if isinstance(graph, dict) else load_graph(graph)
            if isinstance(graph, dict):
                parse(graph)
        st.params.update(_set_params(sets))
    except GraphError as e:
        raise UsageError(str(e)) from None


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


def _axis_params(text: str | None, dims: int) -> dict:
    if text is None:
        return {}
    parts = str(text).split(":")
    if len(parts) != dims:
        raise UsageError(f"--param {text!r}: expected {'X' if dims == 1 else 'X:Y'} for this blend space")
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
