"""The frame the engine resolves once per evaluation and the list of layers both of its paths
read (playback/resolved.py): the reference applies every layer in the list, the kernel gate
refuses any the kernel lacks by its name, the mixer is built once, and no part imports the engine."""

import ast
from pathlib import Path

import numpy as np
import pytest

from tests.render.models import morph_chain_model
from viewer import resources
from viewer.anim import mixer as mixer_module
from viewer.io import load
from viewer.playback import schedule
from viewer.playback.engine import Engine, EngineError
from viewer.playback.resolved import LAYERS, STAGES, Layer
from viewer.playback.state import AnimState, Trigger, shake_from_preset

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def skater():
    return load(resources.bundled_character())


@pytest.fixture(scope="module")
def morph_chain(tmp_path_factory):
    path = tmp_path_factory.mktemp("m") / "chain.glb"
    morph_chain_model(path, influences=4, interp="LINEAR")
    return load(path)


def _walk() -> AnimState:
    return AnimState(actions=schedule.play("walk"))


def _spring(st):
    st.spring.enabled, st.spring.chain = True, "ponytail_01"


# one state edit per layer that turns it on: a layer added to LAYERS needs its line here
TURN_ON = {
    "a masked or additive layer": lambda st: st.actions.append(schedule.override_layer("wave", "clavicle_r")),
    "root motion / IK layers": lambda st: setattr(st.motion, "look_at", (0.0, 1.5, 3.0)),
    "shake": lambda st: setattr(st, "shake_enabled", True) or setattr(st, "shake", shake_from_preset("arm-shake")),
    "a triggered shake": lambda st: st.triggers.append(Trigger("arm-shake", 0.4)),
    "noise": lambda st: setattr(st.noise, "enabled", True),
    "springs": _spring,
    "morph overrides": lambda st: st.morph_overrides.update({0: 0.77}),
}


def test_every_layer_in_the_list_is_applied_by_the_reference_path(skater, morph_chain):
    assert set(TURN_ON) == {layer.name for layer in LAYERS}
    assert all(layer.stage in STAGES for layer in LAYERS)
    for layer in LAYERS:
        model = morph_chain if layer.stage == "morph" else skater
        plain_state = _walk() if model is skater else AnimState()
        on_state = _walk() if model is skater else AnimState()
        TURN_ON[layer.name](on_state)
        plain = Engine(model, plain_state).evaluate(0.5)
        engine = Engine(model, on_state)
        pose = engine.evaluate(0.5)
        assert engine.applied == (layer.name,), layer.name
        moved = not np.allclose(pose.palettes[0], plain.palettes[0]) or \
            not np.allclose(pose.morph_weights, plain.morph_weights)
        assert moved, f"{layer.name}: on, the pose is the plain one"


def test_the_gate_refuses_a_new_layer_the_kernel_lacks_by_its_name(skater):
    pytest.importorskip("numba")
    engine = Engine(skater, _walk())
    frame = engine.resolve(0.5)
    assert engine.kernel.unsupported(frame) is None
    fake = Layer("a fake wobble", "local", lambda f: True, kernel=False)
    assert engine.kernel.unsupported(frame, LAYERS + (fake,)) == "a fake wobble"
    # in the engine's list, the window falls back and the reference says it cannot apply it
    engine.layers = LAYERS + (fake,)
    with pytest.raises(EngineError, match="a fake wobble"):
        engine.evaluate(0.5, draw_only=True)
    assert engine.route == "numpy (a fake wobble)"
    # a layer the kernel does is no reason to fall back (when off, none either)
    done = Layer("a done wobble", "morph", lambda f: True, kernel=True)
    assert engine.kernel.unsupported(frame, LAYERS + (done,)) is None


def test_the_gate_reads_each_layer_off_the_frame(skater):
    pytest.importorskip("numba")
    for layer in LAYERS:
        state = _walk()
        TURN_ON[layer.name](state)
        frame = Engine(skater, state).resolve(0.5)
        assert layer.active(frame), layer.name
        got = Engine(skater, state).kernel.unsupported(frame)
        assert got == (None if layer.kernel else layer.name), layer.name


@pytest.mark.parametrize("edit", [lambda st: None, _spring, lambda st: setattr(st.motion, "foot_lock", 1.0),
                                  lambda st: _spring(st) or setattr(st.motion, "foot_lock", 1.0)])
@pytest.mark.parametrize("draw_only", [False, True])
def test_the_mixer_is_built_once_per_evaluation(skater, monkeypatch, edit, draw_only):
    # before the frame: 2 with foot lock, 32 with springs simulated from 0 at t = 0.5, 64 with both
    state = _walk()
    edit(state)
    engine = Engine(skater, state)
    engine.evaluate(0.5, draw_only=draw_only)
    built = []
    init = mixer_module.Mixer.__init__
    monkeypatch.setattr(mixer_module.Mixer, "__init__", lambda self, *a, **k: built.append(1) or init(self, *a, **k))
    engine.evaluate(0.5, draw_only=draw_only)
    assert len(built) == 1


def test_the_frame_holds_what_plays(skater):
    state = AnimState(actions=schedule.crossfade(skater, schedule.play("walk"), "ride", 0.2, 0.6),
                      shake_enabled=True, shake=shake_from_preset("shiver"))
    state.triggers.append(Trigger("arm-shake", 0.3, strength=0.5))
    engine = Engine(skater, state)
    frame = engine.resolve(0.5)
    mixer = engine.mixer()
    assert [(x.clip.name, x.time, x.weight) for x in frame.base] == \
        [(x.clip.name, x.time, x.weight) for x in mixer.base(0.5)]
    assert frame.current.clip is mixer.current(0.5).clip
    assert frame.shake is state.shake and frame.shake_strength == 1.0 - state.shake.fade
    assert frame.shake_factor == pytest.approx(np.cos(0.5 * state.shake.speed) * state.shake.amplitude)
    (trig,) = frame.triggers
    assert trig.time == pytest.approx(0.2) and 0 < trig.envelope <= 1
    assert trig.factor == pytest.approx(np.cos(0.2 * trig.params.speed) * trig.params.amplitude)
    assert trig.params.amplitude == pytest.approx(0.5 * shake_from_preset("arm-shake").amplitude)
    assert engine.resolve(5.0).triggers == []  # past its duration


@pytest.mark.parametrize("module", ["kernel_path", "motion_layers", "resolved"])
def test_the_engine_parts_do_not_import_the_engine(module):
    tree = ast.parse((ROOT / "viewer" / "playback" / f"{module}.py").read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            imported.add(node.module or "")
        elif isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
    assert not {m for m in imported if m.split(".")[-1] == "engine"}, imported
