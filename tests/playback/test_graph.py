"""The graph file: parsed into specs, every problem one line naming the file and the place; the
command line's --blend-space / --param / --set into the same documents."""

from __future__ import annotations

import json

import pytest

from tests.conftest import run_cli, shared_model
from viewer.errors import UsageError
from viewer.options import _param_value, blend_space_graph
from viewer.playback.graph import BlendSpec, GraphError, MachineSpec, load_graph, parse, value_at

LOCOMOTION = {
    "parameters": {"speed": 0.0, "jump": False},
    "root": {"type": "machine", "start": "move", "states": {
        "move": {"type": "blend1d", "parameter": "speed", "axis": {"min": 0, "max": 3, "smoothing": 0.2},
                 "sync": "markers", "samples": [{"clip": "idle", "at": 0}, {"clip": "walk", "at": 1},
                                                {"clip": "run", "at": 3, "rate": 1.1}]},
        "jump": {"type": "clip", "clip": "agree", "loop": False}},
        "transitions": [{"from": "move", "to": "jump", "when": ["jump"], "duration": 0.2},
                        {"from": "jump", "to": "move", "switch": "at_end", "duration": 0.3}]},
}


def test_a_graph_parses_into_specs():
    g = parse(LOCOMOTION)
    assert isinstance(g.root, MachineSpec) and g.root.start == "move"
    move = g.root.states["move"]
    assert isinstance(move, BlendSpec) and move.sync == "markers" and move.axes[0].smoothing == 0.2
    assert [s.rate for s in move.samples] == [1.0, 1.0, 1.1]
    assert [t.switch for t in g.root.transitions] == ["immediate", "at_end"]


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["root"].update(type="tree"), "root: unknown motion type 'tree'"),
    (lambda d: d["root"].update(start="fly"), "start state 'fly' is not one of the states"),
    (lambda d: d["root"]["transitions"][0].update(to="swim"), "transition 0: no state named 'swim'"),
    (lambda d: d["root"]["transitions"][1].update(switch="later"), "transition 1: switch 'later'"),
    (lambda d: d["root"]["transitions"][0].update(when=[["speed", "~", 1]]), "condition"),
    (lambda d: d["root"]["states"]["move"].update(sync="feet"), "sync 'feet'"),
    (lambda d: d["root"]["states"]["move"]["samples"][1].update(at=[1, 2]), "sample 1: \"at\" must be a number"),
    (lambda d: d["root"]["states"]["move"]["samples"][1].update(at=0), "same point"),
    (lambda d: d["root"]["states"].update(jump={"type": "blend1d", "parameter": "speed", "samples": [
        {"clip": "walk", "at": 0}, {"clip": "run", "at": 1e-10}]}),
     "state 'jump': two blend-space samples at the same point"),  # a state entered late: checked at load
    (lambda d: d["root"]["states"]["move"]["axis"].update(min=5), "max must be above min"),
    (lambda d: d["parameters"].update(speed=[[1, 0], [0, 1]]), "key times must not decrease"),
    (lambda d: d["root"]["states"]["move"]["axis"].update(smoothng=1),
     "state 'move', axis: unknown key 'smoothng' (expected: min, max, snap, wrap, smoothing)"),
    (lambda d: d["root"]["transitions"][0].update(when=[["sped", ">", 0.1]]),
     "root, transition 0: parameter 'sped' is not declared (parameters: speed, jump)"),
    (lambda d: d["root"]["states"]["move"].update(parameter="sped"), "parameter 'sped' is not declared"),
    (lambda d: d["root"]["states"]["move"]["axis"].update(smoothing="fast"),
     "root, state 'move', axis: \"smoothing\" must be a finite number"),
])
def test_each_problem_is_one_line_naming_the_place(tmp_path, edit, message):
    doc = json.loads(json.dumps(LOCOMOTION))
    edit(doc)
    path = tmp_path / "loco.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(GraphError) as e:
        load_graph(path)
    assert str(e.value).startswith(f"{path}: ") and message in str(e.value) and "\n" not in str(e.value)


def test_bad_json_names_the_file_and_line(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"root": {"type": "clip",\n "clip": }}')
    with pytest.raises(GraphError, match=r"broken.json: invalid JSON at line 2"):
        load_graph(path)


def test_the_place_is_said_once(tmp_path):
    doc = json.loads(json.dumps(LOCOMOTION))
    doc["root"]["states"]["move"]["axis"]["smoothing"] = "fast"
    with pytest.raises(GraphError) as e:
        parse(doc)
    assert str(e.value).count("axis") == 1, e.value


@pytest.mark.parametrize("sets, message", [
    (["sped=1"], "--set sped: "),
    (["speed=1", "jmp=1"], "--set jmp: "),
])
def test_set_of_a_parameter_the_graph_lacks_is_refused(tmp_path, sets, message):
    path = tmp_path / "loco.json"
    path.write_text(json.dumps(LOCOMOTION))
    args = ["pose", shared_model("gltf/threejs/Xbot.glb"), "--graph", path, "--out", tmp_path / "p.npz"]
    for kv in sets:
        args += ["--set", kv]
    r = run_cli(*args)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert message in r.stderr and "(parameters: speed, jump)" in r.stderr, r.stderr


def test_a_clip_of_a_state_entered_late_is_checked_at_the_start(tmp_path):
    """The jump state is never entered with jump unset: its clip is still checked, naming the place."""
    doc = json.loads(json.dumps(LOCOMOTION))
    doc["root"]["states"]["jump"]["clip"] = "leap"
    path = tmp_path / "loco.json"
    path.write_text(json.dumps(doc))
    r = run_cli("pose", shared_model("gltf/threejs/Xbot.glb"), "--graph", path, "--out", tmp_path / "p.npz")
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith(f"error: {path}: root, state 'jump': no clip named 'leap'"), r.stderr


def test_the_command_line_says_one_line_and_exits_2(tmp_path):
    path = tmp_path / "loco.json"
    doc = json.loads(json.dumps(LOCOMOTION))
    doc["root"]["states"]["move"]["samples"][0]["clip"] = "crawl"
    path.write_text(json.dumps(doc))
    r = run_cli("pose", shared_model("gltf/threejs/Xbot.glb"), "--graph", path, "--out", tmp_path / "p.npz")
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and r.stderr.startswith(f"error: {path}: ") and "crawl" in r.stderr


def test_blend_space_flags_make_a_graph():
    g = blend_space_graph("idle@0,walk@1.5,run@4", "markers")
    assert g["root"]["type"] == "blend1d" and g["root"]["sync"] == "markers"
    assert [s["at"] for s in g["root"]["samples"]] == [0.0, 1.5, 4.0]
    g = blend_space_graph("a@0:0,b@1:0,c@0:1")
    assert g["root"]["type"] == "blend2d" and g["root"]["samples"][2]["at"] == [0.0, 1.0]
    for bad in ("walk", "walk@x", "a@0,b@1:1"):
        with pytest.raises(UsageError):
            blend_space_graph(bad)


def test_parameter_values_constant_or_keyed():
    assert _param_value("1.5", "--param") == 1.5 and _param_value("true", "--set") is True
    keys = _param_value("0=0,2=4", "--param")
    assert keys == [[0.0, 0.0], [2.0, 4.0]]
    assert [value_at(keys, t) for t in (-1, 0.5, 2, 9)] == [0.0, 1.0, 4.0, 4.0]
    for bad in ("fast", "nan", "2=1,1=0"):
        with pytest.raises(UsageError):
            _param_value(bad, "--param")


def test_the_readme_example_plays_as_it_says(tmp_path):
    import re

    from tests.conftest import ROOT
    from viewer.io import load
    from viewer.options import defaults, engine_for

    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Locomotion"):]
    doc = json.loads(re.search(r"```json\n(.*?)```", section, re.S).group(1))
    path = tmp_path / "locomotion.json"
    path.write_text(json.dumps(doc))
    args = defaults()
    args.graph, args.set = str(path), ["speed=0=0,1=0,3=3,6=3,7=0"]
    e = engine_for(load(shared_model("gltf/threejs/Xbot.glb")), args)
    assert e.graph().player(0.5).current == "idle"
    running = e.graph().player(5.0)
    weights = {c.name: w for c, _, w in running.entries({"speed": 3.0})}
    assert running.current == "move" and weights["run"] > 0.999  # eased towards 3 since t = 3
    assert e.graph().player(8.5).current == "move"  # speed 0 from 7 s: the cycle in progress ends ~9 s
    assert e.graph().player(10.0).current == "idle"
    assert e.span() == (0.0, 7.0)


def test_sync_and_param_need_a_blend_space():
    from viewer.options import defaults, state_from_args

    for attr, value in (("sync", "markers"), ("param", "0.5"), ("set", ["speed=1"])):
        args = defaults()
        setattr(args, attr, value)
        with pytest.raises(UsageError, match="need"):
            state_from_args(args, None)
    args = defaults()
    args.graph, args.sync = {"root": {"type": "clip", "clip": "walk"}}, "phase"
    with pytest.raises(UsageError, match="a graph file gives each blend space"):
        state_from_args(args, None)
