"""Graphs through the Engine on Xbot: a sample's own point poses its clip, feet in step with markers (and
not without), the window's live stepping equal to the deterministic run, the kernel path, layers on top."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import shared_model
from viewer.io import load
from viewer.options import defaults, engine_for
from viewer.playback.controller import Clock


@pytest.fixture(scope="module")
def xbot():
    return load(shared_model("gltf/threejs/Xbot.glb"))


def engine(model, **options):
    args = defaults()
    args.loop = "loop"
    for k, v in options.items():
        setattr(args, k, v)
    return engine_for(model, args, default_mode="loop")


@pytest.mark.parametrize("sync", ["phase", "none", "markers"])
@pytest.mark.parametrize("space, param, clip", [
    ("idle@0,walk@1.5,run@4", "1.5", "walk"),
    ("idle@0,walk@1.5,run@4", "4", "run"),
    ("idle@0:0,walk@1:0,run@2:0,walk@1:1", "2:0", "run"),
    ("idle@0:0,walk@1:0,run@2:0,agree@1:1", "1:1", "agree"),
])
def test_a_sample_at_its_own_coordinates_poses_exactly_its_clip(xbot, space, param, clip, sync):
    blended = engine(xbot, blend_space=space, param=param, sync=sync)
    plain = engine(xbot, clip=clip)
    for t in (0.0, 0.31, 0.69, 1.234, 2.9):
        assert np.abs(blended.pose_at(t).world - plain.pose_at(t).world).max() <= 1e-6, t


def lowest_phase(e, foot: int, start: float, length: float, n: int = 400) -> float:
    """Where (0..1 of the window start .. start + length, taken as a cycle) the foot is lowest: the
    circular mean of the samples within 1% of the leg's length of the window's lowest height (a foot
    keeps within 3 mm of its lowest over 15% of Xbot's walk, where the bare minimum wanders)."""
    u = np.arange(n) / n
    heights = np.array([e.pose_at(float(start + length * x)).world[0, foot, 1, 3] for x in u])
    low = u[heights <= heights.min() + 0.01 * e.motion.human.leg_length]
    angle = np.arctan2(np.sin(2 * np.pi * low).mean(), np.cos(2 * np.pi * low).mean())
    return float(angle / (2 * np.pi)) % 1.0


def circular(a: float, b: float) -> float:
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


def foot_errors(xbot, sync: str, windows: int) -> list[float]:
    """Per blended cycle and foot: how far (share of the cycle) the blend's lowest point falls from
    where that foot is lowest in walk and in run, each read at its own clip time there."""
    walk, run = xbot.clip("walk"), xbot.clip("run")
    blend = engine(xbot, blend_space="walk@0,run@1", param="0.5", sync=sync)
    feet = [blend.motion.human.joints[f"{side}_foot"] for side in ("left", "right")]
    own = {}
    for clip in (walk, run):
        e = engine(xbot, clip=clip.name)
        own[clip.name] = [lowest_phase(e, f, 0.0, clip.duration) for f in feet]
    cycle = 0.5 * walk.duration + 0.5 * run.duration
    errors = []
    for k in range(windows):
        for i, f in enumerate(feet):
            t = 1.0 + (k + lowest_phase(blend, f, 1.0 + k * cycle, cycle, n=160)) * cycle
            times = {c.name: x for c, x, _ in blend.graph().entries(t)}
            for clip in (walk, run):
                errors.append(circular(times[clip.name] / clip.duration, own[clip.name][i]))
    return errors


@pytest.mark.slow
def test_markers_keep_each_foots_lowest_point_where_walk_and_run_have_it(xbot):
    walk, run = xbot.clip("walk"), xbot.clip("run")
    assert walk.duration == pytest.approx(0.97, abs=0.01) and run.duration == pytest.approx(0.70, abs=0.01)
    markers = foot_errors(xbot, "markers", 3)
    none = foot_errors(xbot, "none", 3)
    assert max(markers) <= 0.02, markers
    assert max(none) > 0.1, none  # on their own clocks the clips drift apart: the feet land out of step


def test_live_stepping_follows_the_deterministic_run(xbot):
    # walk and run tie (the leader changes) at t = 1.32, between steps: a tie on a step's start could
    # fall either way in the live clock's summed dt and change the pace of one step
    det = engine(xbot, blend_space="idle@0,walk@1,run@2", param="0=0,1.5=1.7", sync="markers")
    live = engine(xbot, blend_space="idle@0,walk@1,run@2", param="0=0,1.5=1.7", sync="markers")
    clock = Clock(live)
    for _ in range(100):
        pose = clock.tick(1 / 60)
    t = live.state.time
    assert t == pytest.approx(100 / 60)
    assert np.abs(pose.world - det.pose_at(t).world).max() <= 1e-6


def test_two_clips_take_the_compiled_kernel(xbot):
    pytest.importorskip("numba")
    e = engine(xbot, blend_space="walk@0,run@1", param="0.3", sync="phase")
    fast = e.evaluate(0.8, spring_dt=None, draw_only=True)
    assert e.route == "kernel"
    ref = e.evaluate(0.8)
    skin = xbot.skins[0].joints
    assert np.abs(fast.world[0, skin] - ref.world[0, skin]).max() <= 1e-4


def test_layers_stay_on_top_of_the_graph(xbot):
    e = engine(xbot, blend_space="walk@0,run@1", param="0.5", additive=["headShake"])
    plain = engine(xbot, blend_space="walk@0,run@1", param="0.5")
    assert len(e.mixer().layers(0.5)) == 1 and len(plain.mixer().layers(0.5)) == 0
    assert np.abs(e.pose_at(0.5).world - plain.pose_at(0.5).world).max() > 1e-3


def test_the_python_api_takes_the_same_options(xbot):
    from viewer.api import Character
    from viewer.errors import UsageError

    ch = Character(xbot)
    p = ch.pose(None, 1.1, blend_space="walk@0,run@1", param=0.8, sync="markers")
    assert p.clip.name == "run"  # the clip weighing most
    same = engine(xbot, blend_space="walk@0,run@1", param="0.8", sync="markers").pose_at(1.1)
    assert np.abs(p.raw.world - same.world).max() == 0.0
    q = ch.pose(None, 0.4, graph={"root": {"type": "clip", "clip": "walk"}})
    assert np.abs(q.raw.world - engine(xbot, clip="walk").pose_at(0.4).world).max() <= 1e-6
    with pytest.raises(UsageError, match="unknown motion"):
        ch.pose(None, 0.0, graph={"root": {"type": "clap"}})


def test_no_pop_when_the_leader_changes_on_xbot(xbot):
    """walk -> run over 2 s with markers: the step where run takes the lead moves the joints no more
    than the steps around it."""
    e = engine(xbot, blend_space="walk@0,run@1", param="0=0,2=1", sync="markers")
    times = np.arange(121) / 60.0
    world = np.concatenate([e.pose_at(float(t)).world[:, :, :3, 3] for t in times])
    moves = np.linalg.norm(np.diff(world, axis=0), axis=-1).max(axis=1)  # per step, the farthest joint
    leaders = []
    for t in times:
        ws = {c.name: w for c, _, w in e.graph().entries(float(t))}
        leaders.append(max(ws, key=ws.get))
    change = leaders.index("run")
    assert 0 < change < len(times) - 1
    around = np.concatenate([moves[change - 10:change - 1], moves[change + 1:change + 10]])
    at = moves[change - 1:change + 1].max()  # the steps into and out of the first frame run leads
    assert at <= 1.5 * around.max(), (at, around.max())


def test_a_seek_reseeds_the_live_run_and_a_slider_moves_it_on(xbot):
    e = engine(xbot, blend_space="walk@0,run@1", param="0.2", sync="markers")
    g = e.graph()
    for k in range(1, 31):
        g.step_live(k / 60)
    g.step_live(0.25)  # backwards: re-seeded from the deterministic run
    assert [(c.name, t, w) for c, t, w in g.entries(0.25)] == [(c.name, t, w) for c, t, w in g.run().at(0.25)[0]]
    e.state.params["x"] = 0.9  # a slider: the live run goes on from where it is, under the new input
    before = {c.name: t for c, t, _ in g.entries(0.25)}
    g.step_live(0.25 + 1 / 60)
    after = {c.name: (t, w) for c, t, w in g.entries(0.25 + 1 / 60)}
    assert after["run"][1] == pytest.approx(0.9) and abs(after["run"][0] - before["run"]) < 0.05


def test_an_exact_evaluation_after_live_stepping_is_still_a_function_of_t(xbot):
    """The window steps the graph live and a slider moves a parameter mid-run; evaluate(t) with no clock
    (a playblast's frozen copy, pose, export) replays from 0 and equals a fresh engine's."""
    e = engine(xbot, blend_space="walk@0,run@1", param="0")
    for k in range(61):
        e.evaluate(k / 60, spring_dt=1 / 60)
    e.state.params["x"] = 1.0
    for k in range(61, 121):
        e.evaluate(k / 60, spring_dt=1 / 60)
    fresh = engine(xbot, blend_space="walk@0,run@1", param="1")
    assert np.nanmax(np.abs(e.evaluate(2.0).world - fresh.evaluate(2.0).world)) <= 1e-9


def test_root_motion_world_with_a_graph_is_refused_in_one_line(tmp_path):
    from tests.conftest import run_cli

    r = run_cli("pose", shared_model("gltf/threejs/Xbot.glb"), "--blend-space", "walk@0,run@1", "--param", "0.5",
                "--root-motion", "world", "--out", tmp_path / "p.npz")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--root-motion world" in r.stderr, r.stderr
