"""viewer/options.py: the command line and the Python API fill one AnimationOptions and give the same
AnimState for the same options; the API's values reach it as they are (never spelled as text)."""

from __future__ import annotations

import argparse
import json

import pytest

from tests.conftest import ROOT, shared_model
from viewer.errors import UsageError
from viewer.io import load
from viewer.options import AnimationOptions, Layer, engine_for, state_from_options

SKATER = ROOT / "assets" / "skater.glb"

# (command-line arguments, the same options as the API's keywords)
CASES = [
    (["--clip", "walk", "--time", "0.4"], dict(clip="walk", time=0.4)),
    (["--clip", "1", "--speed", "-0.5", "--loop", "pingpong", "--interp", "cubic"],
     dict(clip=1, speed=-0.5, loop="pingpong", interp="cubic")),
    (["--clip", "wave", "--blend", "idle:0.25"], dict(clip="wave", blend=("idle", 0.25))),
    (["--clip", "walk", "--then", "jump", "--transition", "0.2"], dict(clip="walk", then="jump", transition=0.2)),
    (["--clip", "walk", "--crossfade", "ride", "--at", "0.5", "--duration", "0.4", "--warp"],
     dict(clip="walk", crossfade="ride", at=0.5, duration=0.4, warp=True)),
    (["--clip", "walk", "--layer", "wave:clavicle_r", "--layer", "idle:head:0.5", "--additive", "jump:0.3"],
     dict(clip="walk", layer=[("wave", "clavicle_r"), Layer("idle", "head", 0.5)], additive=[("jump", 0.3)])),
    (["--layer", "wave:clavicle_r"], dict(layer="wave:clavicle_r")),  # the README's text spelling
    (["--shake", "arm-shake", "--shake-set", "amplitude=0.3", "--shake-set", "trans=0,1,0"],
     dict(shake="arm-shake", shake_set={"amplitude": 0.3, "trans": (0, 1, 0)})),
    (["--shake-set", "amplitude=0.3", "--shake-set", "rot=0.1,0,0.2"],
     dict(shake={"amplitude": 0.3, "rot": [0.1, 0, 0.2]})),
    (["--trigger", "hit-react@0.5:0.8", "--trigger", "shiver@1", "--bumps", "3", "--time", "12"],
     dict(trigger=[("hit-react", 0.5, 0.8), ("shiver", 1)], bumps=3, time=12)),
    (["--noise", "0.2", "--noise-frequency", "2", "--noise-seed", "4", "--noise-bone", "spine_01",
      "--spring", "ponytail_01", "--spring-stiffness", "90", "--spring-damping", "5", "--spring-gravity", "9.8"],
     dict(noise=0.2, noise_frequency=2, noise_seed=4, noise_bone="spine_01", spring="ponytail_01",
          spring_stiffness=90, spring_damping=5, spring_gravity=9.8)),
    (["--clip", "walk", "--root-motion", "in-place", "--foot-lock", "--look-at", "0,1.6,2", "--look-weight",
      "0.5", "--follow"],
     dict(clip="walk", root_motion="in-place", foot_lock=1.0, look_at=(0, 1.6, 2), look_weight=0.5, follow=True)),
    (["--blend-space", "walk@0,ride@1", "--param", "0.5", "--sync", "markers"],
     dict(blend_space="walk@0,ride@1", param=0.5, sync="markers")),
    (["--blend-space", "idle@0:0,walk@1:0,ride@0:1", "--param", "0.5:0.25"],
     dict(blend_space="idle@0:0,walk@1:0,ride@0:1", param=(0.5, 0.25))),
    (["--blend-space", "idle@0,walk@1", "--param", "0=0,2=1", "--set", "x=0.5"],
     dict(blend_space="idle@0,walk@1", param=[[0, 0], [2, 1]], set={"x": 0.5})),
]


def cli_options(argv: list[str], model=SKATER) -> argparse.Namespace:
    """``viewer pose``'s own parser over the arguments."""
    from viewer.cli import pose

    parser = argparse.ArgumentParser()
    pose.add_arguments(parser)
    return parser.parse_args([str(model), "--out", "unused.npz", *argv])


@pytest.fixture(scope="module")
def skater():
    return load(SKATER)


@pytest.mark.parametrize("argv, keywords", CASES, ids=[" ".join(a) for a, _ in CASES])
def test_the_cli_and_the_api_give_the_same_anim_state(skater, argv, keywords):
    from_cli = AnimationOptions.from_args(cli_options(argv))
    from_api = AnimationOptions.from_keywords(**keywords)
    assert from_cli == from_api
    for mode in ("once", "loop"):
        assert state_from_options(from_cli, skater, mode) == state_from_options(from_api, skater, mode)
    engine_for(skater, from_api).validate()  # every name in the table is the skater's


def test_the_engine_reads_the_typed_options_not_the_namespace(skater):
    args = cli_options(["--clip", "wave", "--blend", "idle:0.25", "--shake", "shiver"])
    typed = AnimationOptions.from_args(args)
    assert typed.mix.blend == ("idle", 0.25) and typed.shake.params.type == "shiver"
    a, b = engine_for(skater, args), engine_for(skater, typed)
    assert a.state == b.state
    assert abs(a.pose_at(0.7).world - b.pose_at(0.7).world).max() == 0.0


class NoText(float):
    """A number that refuses to become text: any str / repr / format of it fails the test."""

    def __str__(self):
        raise AssertionError("an API value was turned into text")

    __repr__ = __str__

    def __format__(self, spec):
        raise AssertionError("an API value was turned into text")


def test_an_api_value_is_never_turned_into_text(skater):
    n = NoText
    options = AnimationOptions.from_keywords(
        "walk", n(0.5), speed=n(1.5), blend=("idle", n(0.3)), layer=[("wave", "clavicle_r", n(0.5))],
        additive=[("jump", n(0.2))], shake={"amplitude": n(0.3), "trans": (n(0), n(1), n(0))},
        trigger=[("hit-react", n(0.5), n(0.8))], noise=n(0.1), spring="ponytail_01", spring_stiffness=n(80),
        look_at=(n(0), n(1.6), n(2)), foot_lock=n(0.5), look_weight=n(0.7))
    st = state_from_options(options, skater, "loop")
    assert st.shake.amplitude == 0.3 and st.shake.trans == (0.0, 1.0, 0.0)
    assert st.motion.look_at == (0.0, 1.6, 2.0) and st.triggers[0].strength == 0.8
    assert [a.weight for a in st.actions][-2:] == [0.5, 0.2]
    space = AnimationOptions.from_keywords(blend_space="walk@0,ride@1", param=n(0.25), set={"x": n(0.75)})
    assert state_from_options(space, skater).params == {"x": 0.75}


def test_the_options_are_not_changed_by_the_engine_they_make(skater):
    options = AnimationOptions.from_keywords("walk", shake={"amplitude": 0.3}, trigger=[("shiver", 1.0)])
    engine = engine_for(skater, options)
    engine.state.shake.amplitude = 0.9
    engine.state.triggers[0].strength = 0.1
    assert options.shake.params.amplitude == 0.3 and options.shake.triggers[0].strength == 1.0


@pytest.mark.parametrize("keywords, message", [
    (dict(blend=("idle",)), "blend"),
    (dict(layer=[("wave",)]), "layer"),
    (dict(trigger=[("wobble", 1.0)]), "PRESET@T0"),
    (dict(look_at=(0, 1)), "expected X,Y,Z"),
    (dict(shake={"amplitude": "loud"}), "not a valid value"),
    (dict(shake={"wobble": 1}), "unknown shake parameter"),
    (dict(foot_lock=2.0), "--foot-lock must be between 0 and 1"),
    (dict(param=0.5), "--param and --sync need --blend-space"),
    (dict(blend_space="walk@0:0,ride@1:0", param=0.5), "expected X:Y"),
    (dict(wobble=3), "unknown option"),
])
def test_bad_api_values_are_one_line_usage_errors(keywords, message):
    with pytest.raises(UsageError, match=message):
        AnimationOptions.from_keywords(**keywords)


def test_a_graph_file_and_its_parameters_from_both(skater, tmp_path):
    doc = {"parameters": {"speed": 0.0},
           "root": {"type": "blend1d", "parameter": "speed", "samples": [{"clip": "idle", "at": 0.0},
                                                                         {"clip": "walk", "at": 1.0}]}}
    path = tmp_path / "g.json"
    path.write_text(json.dumps(doc))
    from_cli = AnimationOptions.from_args(cli_options(["--graph", str(path), "--set", "speed=0=0,2=1"]))
    from_api = AnimationOptions.from_keywords(graph=str(path), set={"speed": [[0, 0], [2, 1]]})
    from_dict = AnimationOptions.from_keywords(graph=doc, set={"speed": [[0, 0], [2, 1]]})
    assert from_cli == from_api and from_cli.graph.file == str(path) and from_dict.graph.file is None
    assert state_from_options(from_cli, skater) == state_from_options(from_dict, skater)


def test_morph_weights_from_both():
    model = load(shared_model("gltf/threejs/RobotExpressive.glb"))
    mesh = next(m.name for m in model.meshes if m.target_count)
    from_cli = AnimationOptions.from_args(cli_options(["--morph", f"{mesh}:Surprised=1", "--morph", f"{mesh}:0=0.5"],
                                                      model.path))
    from_api = AnimationOptions.from_keywords(morph={f"{mesh}:Surprised": 1, f"{mesh}:0": 0.5})
    assert state_from_options(from_cli, model).morph_overrides == state_from_options(from_api, model).morph_overrides
    with pytest.raises(UsageError, match="no morph target 'nope'"):
        state_from_options(AnimationOptions.from_keywords(morph={f"{mesh}:nope": 1.0}), model)


def test_character_pose_takes_the_typed_options(skater):
    import viewer

    character = viewer.load(SKATER)
    typed = AnimationOptions.from_args(cli_options(["--clip", "wave", "--time", "0.6", "--blend", "idle:0.3"]))
    by_options = character.pose(options=typed)
    by_keywords = character.pose("wave", 0.6, blend=("idle", 0.3))
    assert by_options.time == by_keywords.time == 0.6
    assert abs(by_options.world - by_keywords.world).max() == 0.0
    with pytest.raises(UsageError, match="not both"):
        character.pose("wave", options=typed)
