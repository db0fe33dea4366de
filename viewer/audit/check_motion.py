"""Checks of what a clip does when played: loop seam, root motion and drift, foot skate, blow-ups.

Each measure samples the clip at 30 frames a second (at most MAX_FRAMES) with the numpy
reference; distances are in the model's units (metres after loading) and judged against the
figure's rest height.
"""

from __future__ import annotations

import numpy as np

from ..anim.bounds import posed_extents
from ..anim.ik import foot_contacts
from ..anim.pose import evaluate
from ..anim.retarget_measures import foot_skate
from .records import Finding

RATE, MAX_FRAMES = 30.0, 600
SEAM_FACTOR = 3.0  # a seam pops when it moves more than this many typical frames...
SEAM_NEAR = 0.5  # ...in a clip whose end is within this share of its motion range of its start
SKATE_CM_S = 10.0  # planted feet sliding faster than this read as skating...
MIN_CONTACT = 0.1  # ...over at least this share of the frames (a walk in place plants its feet for moments)
DRIFT_SHARE = 0.03  # the root's height changing by more than this share of the height over a loop
BLOWUP = 3.0  # posed bounds' diagonal over the rest diagonal


def measure_clip(model, clip, facts) -> tuple[dict, list[Finding]]:
    """The clip's measures (the report's per-clip figures) and its findings."""
    span = clip.duration - clip.start
    frames = int(np.clip(round(span * RATE) + 1, 2, MAX_FRAMES))
    times = np.linspace(clip.start, clip.duration, frames) if span > 0 else np.full(2, clip.start)
    world = evaluate(model.skeleton, model.skins, clip, times).world
    joints = np.flatnonzero(facts.keep) if facts.keep is not None else np.arange(model.skeleton.joint_count)
    root = facts.humanoid.joints["hips"] if facts.humanoid is not None else int(joints[0])
    height = max(facts.height, 1e-9)
    stats = {"name": clip.name, "duration": float(span), "frames_measured": frames}
    out = []
    if span > 0:
        out += _seam_and_root(clip, world, joints, root, times, height, stats)
        out += _skate(clip, world, times, facts, stats)
    out += _blowup(model, clip, times, facts, stats)
    return stats, out


def _seam_and_root(clip, world, joints, root, times, height, stats) -> list[Finding]:
    pos = world[:, joints][..., :3, 3]
    rel = pos.copy()
    rel[..., [0, 2]] -= world[:, root, [0, 2], 3][:, None]  # the pose, not where the root walked to
    step = np.linalg.norm(np.diff(rel, axis=0), axis=-1).max(-1)  # per frame, the largest joint move
    # a typical frame's motion: a held pose moves almost nothing, so a floor keeps the ratio meaningful
    typical = max(float(np.percentile(step, 75)), 0.001 * height)
    seam = float(np.linalg.norm(rel[-1] - rel[0], axis=-1).max())
    reach = float(np.linalg.norm(rel - rel[0], axis=-1).max())
    loops = reach > 0 and seam < SEAM_NEAR * reach
    travel = world[-1, root, [0, 2], 3] - world[0, root, [0, 2], 3]
    span = float(times[-1] - times[0])
    rise = float(world[-1, root, 1, 3] - world[0, root, 1, 3])
    stats.update(seam_cm=seam * 100, frame_motion_cm=typical * 100, loops=bool(loops),
                 root_speed_m_s=float(np.linalg.norm(travel)) / span, root_rise_cm=rise * 100)
    out = []
    if loops and seam > SEAM_FACTOR * typical and seam > 0.005 * height:
        out.append(Finding.of("clip.loop-seam", f"the last pose is {seam * 100:.1f} cm from the first, "
                              f"{seam / max(typical, 1e-12):.1f} times a typical frame's motion "
                              f"({typical * 100:.2f} cm)", clip=clip.name))
    if np.linalg.norm(travel) > 0.1 * height:
        out.append(Finding.of("clip.root-motion", f"the root travels {np.linalg.norm(travel):.2f} m "
                              f"({stats['root_speed_m_s']:.2f} m/s)", clip=clip.name))
    if loops and abs(rise) > DRIFT_SHARE * height:
        out.append(Finding.of("clip.root-drift", f"the root ends {rise * 100:+.1f} cm from where it starts in "
                              "height: looped, the figure sinks or climbs", clip=clip.name))
    return out


def _skate(clip, world, times, facts, stats) -> list[Finding]:
    h = facts.humanoid
    if h is None:
        return []
    out, skate = [], {}
    for side in ("left", "right"):
        foot = h.joints.get(f"{side}_foot")
        if foot is None:
            continue
        points = world[:, foot, :3, 3]
        contact = foot_contacts(points, times, h.leg_length)
        skate[side] = foot_skate(points, times, contact)
        if skate[side] > SKATE_CM_S and contact.mean() >= MIN_CONTACT:
            out.append(Finding.of("clip.foot-skate", f"the {side} foot slides {skate[side]:.1f} cm/s while "
                                  f"planted ({contact.mean():.0%} of frames)", clip=clip.name,
                                  joint=facts.names[foot]))
    stats["foot_skate_cm_s"] = skate
    return out


def _blowup(model, clip, times, facts, stats) -> list[Finding]:
    keys = clip.key_times  # a single wild key shows only at its own time
    keys = keys[np.linspace(0, len(keys) - 1, min(len(keys), 48)).astype(int)] if len(keys) else keys
    sample = np.union1d(times[np.linspace(0, len(times) - 1, min(len(times), 16)).astype(int)], keys)
    lo, hi = posed_extents(model, clip, sample, points=200)  # a tear moves a limb's many vertices: 200 see it
    ratio = float(np.linalg.norm(hi - lo, axis=-1).max() / max(facts.size, 1e-12))
    stats["bounds_ratio"] = ratio
    if ratio > BLOWUP:
        k = int(np.argmax(np.linalg.norm(hi - lo, axis=-1)))
        return [Finding.of("clip.blowup", f"at {sample[k]:.3g} s the posed bounds are {ratio:.1f} times the rest "
                           "bounds", clip=clip.name)]
    return []
