"""Root motion, foot locking and look-at through the engine on the bundled character."""

from __future__ import annotations

import numpy as np

from tests.conftest import ROOT
from viewer.io import load
from viewer.options import defaults, engine_for


def _engine(**options):
    model = load(ROOT / "assets" / "skater.glb")
    args = defaults()
    args.clip = "walk"
    for k, v in options.items():
        setattr(args, k, v)
    return model, engine_for(model, args, default_mode="loop")


def test_in_place_holds_the_hips_over_their_first_position():
    model, engine = _engine(root_motion="in-place")
    hips = model.skeleton.index("pelvis")
    first = engine.pose_at(0.0).world[0, hips, :3, 3]
    for t in (0.3, 0.7, 1.05):
        p = engine.pose_at(t).world[0, hips, :3, 3]
        assert np.allclose(p[[0, 2]], first[[0, 2]], atol=1e-9)


def test_world_accumulates_each_loop_and_turns_the_kernel_off():
    model, engine = _engine(root_motion="world")
    _, plain = _engine()
    hips = model.skeleton.index("pelvis")
    clip = model.clip("walk")
    length = clip.duration - clip.start
    at = lambda e, t: e.pose_at(t).world[0, hips, :3, 3]  # noqa: E731
    step = at(plain, clip.start + length - 1e-9) - at(plain, clip.start)
    step[1] = 0.0
    moved = at(engine, clip.start + 2 * length + 0.2) - at(plain, clip.start + 0.2)
    if np.linalg.norm(step) > 1e-6:
        assert np.linalg.norm(moved[[0, 2]]) > 1.5 * np.linalg.norm(step[[0, 2]])
    assert engine.kernel.unsupported(engine.resolve(0.1)) == "root motion / IK layers"


def test_look_at_turns_the_head_towards_the_target():
    model, engine = _engine(look_at=(3.0, 1.6, 0.0))
    _, plain = _engine()
    head = model.skeleton.index("head")

    def facing(e):
        w = e.pose_at(0.5).world[0, head]
        rest_fwd = np.linalg.inv(plain.pose_at(0.5).world[0, head][:3, :3]) @ [0.0, 0.0, 1.0]
        return w[:3, :3] @ rest_fwd, w[:3, 3]

    fwd, pos = facing(engine)
    want = np.array([3.0, 1.6, 0.0]) - pos
    cos = fwd @ want / np.linalg.norm(fwd) / np.linalg.norm(want)
    assert cos > np.cos(np.radians(20))


def test_world_mode_turns_and_moves_by_the_clip_each_loop():
    """A clip walking 0.5 m along +Z while turning 90 degrees: after two loops the hips have been carried
    by that rigid step twice (the second one turned by the first)."""
    from viewer.anim import quat
    from viewer.anim.clip import Channel, build_clip

    model = load(ROOT / "assets" / "skater.glb")
    skel = model.skeleton
    hips = skel.index("pelvis")
    times = np.linspace(0.0, 1.0, 11)
    start = skel.rest_translation[hips]
    trans = start + np.outer(times, [0.0, 0.0, 0.5])
    turn = quat.multiply(quat.from_axis_angle(np.tile([0.0, 1.0, 0.0], (11, 1)), times * np.pi / 2),
                         np.tile(skel.rest_rotation[hips], (11, 1)))
    model.clips.append(build_clip("turn", [Channel(hips, "translation", "LINEAR", times, trans),
                                           Channel(hips, "rotation", "LINEAR", times, turn)]))
    args = defaults()
    args.clip, args.root_motion = "turn", "world"
    engine = engine_for(model, args, default_mode="loop")
    p = engine.pose_at(2.5).world[0, hips, :3, 3]
    # step: rotate 90 degrees about +Y around the start, then move 0.5 along +Z
    c, s = 0.0, 1.0
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    flat0 = np.array([start[0], 0.0, start[2]])
    step = lambda x: rot @ (x - flat0) + flat0 + np.array([0.0, 0.0, 0.5])  # noqa: E731
    half = start + np.array([0.0, 0.0, 0.25])
    assert np.allclose(p, step(step(half)), atol=1e-6)
