"""Root motion, foot locking and look-at as layers on the blended local pose (before the shake).

The engine's reference path hands the mixed pose (1, J, .) and its resolved frame
(playback/resolved.Frame: the motion settings, what is playing) through ``apply`` where the
settings turn a layer on (resolved.motion_active). It is given the model and the engine's
warnings list, never the Engine. What each layer needs from a clip (the hips' path, the feet's contacts)
is computed once per clip on the engine's skeleton and cached.

Root motion (``MotionSettings.root_motion``), from the dominant base action:
  clip      the hips move as keyed (a loop jumps back to its start);
  in-place  the hips' horizontal displacement from the clip's first frame is removed;
  world     each completed loop adds the clip's start-to-end displacement and heading change
            (a rigid motion about +Y), so a walk walks on across loops.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..anim import quat
from ..anim.hierarchy import local_matrices, local_to_world
from ..anim.ik import Limbs, foot_contacts, lock_track, look_at, pole_points, solve_limbs
from ..anim.retarget import bake_times
from ..anim.sampling import LocalPose, sample
from ..anim.transform import compose, decompose
from .bone_map import Humanoid, analyse
from .motion import skin_keep
from .resolved import Frame, motion_active
from .state import MotionSettings

SIDES = ("left", "right")


class MotionLayers:
    """Root motion, foot locking and look-at for one model; ``warnings`` is the list the panel
    shows (the engine's), each problem added once."""

    def __init__(self, model, warnings: list[str]):
        self.model = model
        self.warnings = warnings
        self._human: Humanoid | None = None
        self._clips: dict[int, dict] = {}

    @property
    def human(self) -> Humanoid:
        if self._human is None:
            self._human = analyse(self.model.skeleton, skin_keep(self.model))
        return self._human

    def clip_facts(self, clip) -> dict:
        """The hips' world path and each foot's lock track over the clip (cached per clip)."""
        key = id(clip)
        if key not in self._clips:
            skel, h = self.model.skeleton, self.human
            times = bake_times(clip)
            pose = sample(clip, skel, times)
            world = local_to_world(skel, local_matrices(skel, pose.translation, pose.rotation, pose.scale))
            facts = {"times": times, "clip": clip}
            if "hips" in h.joints:
                facts["hips"] = world[:, h.joints["hips"], :3, 3]
                facts["yaw"] = _yaw_of(world[:, h.joints["hips"]], h.forward)
            for side in SIDES:
                foot = h.joints.get(f"{side}_foot")
                if foot is not None:
                    ankle = world[:, foot, :3, 3]
                    facts[side] = lock_track(ankle, times, foot_contacts(ankle, times, h.leg_length))
            self._clips[key] = facts
        return self._clips[key]

    def apply(self, frame: Frame, pose: LocalPose) -> LocalPose:
        """The frame's motion layers on the mixed pose (untouched where its settings turn none on)."""
        m, t = frame.motion, frame.t
        if not motion_active(m):
            return pose
        action = frame.current
        if action is None or "hips" not in self.human.joints:
            if "hips" not in self.human.joints and (m.foot_lock > 0 or m.root_motion != "clip"):
                self._warn("root motion / foot lock: no humanoid hips found in this skeleton "
                           f"({'; '.join(self.human.problems) or 'no legs'})")
            return self._look(pose, m) if m.look_at is not None else pose
        facts = self.clip_facts(action.clip)
        rigid = self._root_rigid(action, t, facts, m.root_motion)
        pose = LocalPose(pose.translation.copy(), pose.rotation.copy(), pose.scale.copy())
        if rigid is not None:
            self._move_hips(pose, rigid)
        if m.foot_lock > 0:
            self._lock_feet(pose, action.time_at(t), facts, rigid, m.foot_lock)
        if m.look_at is not None:
            pose = self._look(pose, m)
        return pose

    def _warn(self, message: str) -> None:
        """Once per engine: to the panel (the warnings list) and, as a Python warning, the command line."""
        if message not in self.warnings:
            self.warnings.append(message)
            warnings.warn(message, stacklevel=3)

    # -- root motion ------------------------------------------------------------------

    def _root_rigid(self, action, t: float, facts: dict, mode: str) -> np.ndarray | None:
        """The world rigid motion (4, 4) the hips get at t, or None for "clip"."""
        clip = action.clip
        if mode == "clip" or clip.duration <= clip.start:
            return None
        hips, times = facts["hips"], facts["times"]
        u = action.time_at(t)
        now = np.array([np.interp(u, times, hips[:, k]) for k in range(3)])
        if mode == "in-place":
            out = np.eye(4)
            out[[0, 2], 3] = hips[0, [0, 2]] - now[[0, 2]]
            return out
        loops = int(np.floor((action.unwrapped_time(t) - clip.start) / (clip.duration - clip.start)))
        if action.loop != "loop" or loops <= 0:
            return np.eye(4)
        step = _planar(hips[0], facts["yaw"][0], hips[-1], facts["yaw"][-1])
        return np.linalg.matrix_power(step, loops)

    def _move_hips(self, pose: LocalPose, rigid: np.ndarray) -> None:
        skel = self.model.skeleton
        hips = self.human.joints["hips"]
        parent = int(skel.parents[hips])
        local = compose(pose.translation[:, hips], pose.rotation[:, hips], pose.scale[:, hips])
        if parent >= 0:
            pw = local_to_world(skel, local_matrices(skel, pose.translation, pose.rotation, pose.scale))[:, parent]
            local = np.linalg.inv(pw) @ rigid @ pw @ local
        else:
            local = rigid @ local
        t, r, s = decompose(local)
        pose.translation[:, hips], pose.rotation[:, hips], pose.scale[:, hips] = t, r, s

    # -- IK layers --------------------------------------------------------------------

    def _lock_feet(self, pose: LocalPose, u: float, facts: dict, rigid, weight: float) -> None:
        skel, h = self.model.skeleton, self.human
        sides = [side for side in SIDES if side in facts
                 and all(f"{side}_{p}" in h.joints for p in ("upperleg", "lowerleg", "foot"))]
        if not sides:
            self._warn("foot lock: no leg with a thigh, shin and foot found in this skeleton")
            return
        k = int(np.argmin(np.abs(facts["times"] - u)))
        goals = np.array([facts[side][0][k] for side in sides])  # (L, 3) lock targets
        if rigid is not None:
            goals = goals @ rigid[:3, :3].T + rigid[:3, 3]
        weights = np.array([weight * facts[side][1][k] for side in sides])
        parts = ("upperleg", "lowerleg", "foot")
        limbs = Limbs(*(np.array([h.joints[f"{side}_{p}"] for side in sides]) for p in parts))
        world = _world(skel, pose)
        solve_limbs(world, skel.parents, limbs, goals[None], pole_points(world, limbs, h.forward), weights[None],
                    pose.rotation)

    def _look(self, pose: LocalPose, m: MotionSettings) -> LocalPose:
        skel, h = self.model.skeleton, self.human
        head = h.joints.get("head")
        if head is None:
            self._warn("look-at: no head found in this skeleton")
            return pose
        pose = LocalPose(pose.translation.copy(), pose.rotation.copy(), pose.scale.copy())
        target = np.asarray(m.look_at, float)[None]
        for joint in [head] + _eyes(skel, head):
            world = _world(skel, pose)
            rest_q = _rest_world_rotation(skel, joint)
            fwd_local = quat.rotate(quat.conjugate(rest_q), h.forward)
            look_at(world, skel.parents, joint, fwd_local, target, m.look_weight, np.radians(75.0), pose.rotation)
        return pose


def follow_camera(camera, engine, pose, last: np.ndarray | None) -> np.ndarray | None:
    """With ``motion.follow``: move ``camera.target`` by the hips' motion since ``last`` (their world
    position at the previous frame); returns the position to pass next time (None when off).
    ``engine``: anything with ``motion`` (MotionLayers) and ``state`` (AnimState), as Engine has."""
    hips = engine.motion.human.joints.get("hips") if engine.state.motion.follow else None
    if hips is None:
        return None
    now = np.array(pose.world[0, hips, :3, 3], dtype=np.float64)
    if not np.all(np.isfinite(now)):
        return last
    if last is not None:
        camera.target = np.asarray(camera.target, np.float64) + (now - last)
    return now


def _world(skel, pose: LocalPose) -> np.ndarray:
    return local_to_world(skel, local_matrices(skel, pose.translation, pose.rotation, pose.scale))


def _rest_world_rotation(skel, joint: int) -> np.ndarray:
    from ..anim.ik import world_rotation
    from ..anim.retarget import rest_world

    return world_rotation(rest_world(skel)[joint])


def _eyes(skel, head: int) -> list[int]:
    return [j for j, n in enumerate(skel.names) if skel.parents[j] == head and "eye" in n.lower()]


def _yaw_of(world: np.ndarray, forward: np.ndarray) -> np.ndarray:
    """Heading (radians about +Y) of the hips' rest forward axis through a clip."""
    r = world[:, :3, :3] / np.linalg.norm(world[:, :3, :3], axis=-2, keepdims=True)
    rest = r[0]
    fwd = np.einsum("fij,j->fi", r, rest.T @ forward)
    return np.arctan2(fwd[:, 0], fwd[:, 2])


def _planar(p0: np.ndarray, yaw0: float, p1: np.ndarray, yaw1: float) -> np.ndarray:
    """The rigid motion about +Y taking the pose (p0, yaw0) to (p1, yaw1), heights unchanged."""
    a = yaw1 - yaw0
    c, s = np.cos(a), np.sin(a)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    out = np.eye(4)
    out[:3, :3] = rot
    flat0 = np.array([p0[0], 0.0, p0[2]])
    flat1 = np.array([p1[0], 0.0, p1[2]])
    out[:3, 3] = flat1 - rot @ flat0
    return out
