"""The animation engine: an AnimState and a model in, poses out.

Per evaluation, in DESIGN.md's order:
  base layers (clip / blend / transition / cross-fade weights, closed form in time)
  -> sampling.sample -> blending.mix -> masked and additive layers
  -> transform.compose -> procedural (shake, triggered shakes, noise) on local matrices
  -> hierarchy.local_to_world -> springs on chains -> skinning.palette

Everything is a function of (model, state, time) except springs, which carry
velocity; ``pose_at`` therefore simulates them from 0 with a fixed step, so a
pose at time T is deterministic, while ``advance`` steps them in real time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..anim.blending import add, mix, override
from ..anim.clip import Clip
from ..anim.hierarchy import local_matrices, local_to_world
from ..anim.masks import joint_mask, resolve_joint
from ..anim.pose import Pose
from ..anim.procedural import (
    NoiseShake,
    apply_offsets,
    bind_height,
    rotation_offsets,
    shake_factor,
    shake_modifiers,
)
from ..anim.sampling import LocalPose, sample
from ..anim.skinning import palette
from ..anim.springs import SpringChain, SpringParams, chain_from
from .controller import wrap_time
from .state import PRESETS, AnimState, ShakeParams, preset_bone_candidates, shake_from_preset

SPRING_FRAME = 1.0 / 60.0  # the frame step `pose_at` simulates springs with


class EngineError(ValueError):
    """A state that does not fit the model (unknown clip or joint); one line."""


@dataclass
class BaseLayer:
    clip: Clip
    time: float
    weight: float


def envelope(u: float, duration: float) -> float:
    """A trigger's strength at u seconds after it starts: fade in, hold, fade out."""
    if u < 0 or u > duration or duration <= 0:
        return 0.0
    attack = min(0.12, 0.25 * duration)
    release = min(0.5, 0.5 * duration)

    def smooth(x):
        x = min(max(x, 0.0), 1.0)
        return x * x * (3 - 2 * x)

    return smooth(u / attack) * (1.0 - smooth((u - (duration - release)) / release))


class Engine:
    def __init__(self, model, state: AnimState | None = None):
        self.model = model
        self.state = state if state is not None else AnimState()
        skel = model.skeleton
        bind_world = None
        if model.skins:  # the bind pose proper: inverse of the inverse bind matrices
            bind_world = np.linalg.inv(model.skins[0].inverse_bind)
        self.unit = 0.01 * bind_height(skel, bind_world)
        self._modifiers: dict = {}
        self._masks: dict = {}
        self._noise: dict = {}
        self.warnings: list[str] = []
        self._spring: SpringChain | None = None
        self._spring_key = None

    # -- lookups --------------------------------------------------------------------

    def clip(self, key) -> Clip | None:
        if key is None:
            return self.model.clips[0] if self.model.clips else None
        try:
            return self.model.clip(key)
        except KeyError as e:
            raise EngineError(e.args[0]) from None

    def joint(self, name: str) -> int:
        try:
            return resolve_joint(self.model.skeleton, name)
        except KeyError as e:
            raise EngineError(e.args[0]) from None

    def modifiers(self, bone: str | None, attenuation: float, candidates: list[str] | None = None):
        key = (bone, attenuation, tuple(candidates or ()))
        if key not in self._modifiers:
            root = None
            if candidates:  # a preset: the first of its candidate bones the model has
                for name in candidates:
                    try:
                        root = resolve_joint(self.model.skeleton, name)
                        break
                    except KeyError:
                        continue
                else:
                    self.warnings.append(f"none of {', '.join(candidates)} in this skeleton; "
                                         "the shake acts on the whole skeleton")
            elif bone is not None:
                root = self.joint(bone)
            self._modifiers[key] = shake_modifiers(self.model.skeleton, root, attenuation)
        return self._modifiers[key]

    def mask(self, spec: str | None) -> np.ndarray:
        if spec is None:
            return np.ones(self.model.skeleton.joint_count)
        if spec not in self._masks:
            try:
                self._masks[spec] = joint_mask(self.model.skeleton, spec)
            except KeyError as e:
                raise EngineError(e.args[0]) from None
        return self._masks[spec]

    def validate(self):
        """Resolve every clip, joint and mask the state names; EngineError on the first miss."""
        st = self.state
        self.base_layers(st.time)
        for layer in st.layers:
            self.clip(layer.clip)
            self.mask(layer.subtree)
        if st.shake_enabled:
            self.shake_modifiers(st.shake)
        for trig in st.triggers:
            self.shake_modifiers(shake_from_preset(trig.preset))
        if st.noise.enabled:
            self.modifiers(st.noise.bone, st.noise.attenuation)
        self._spring_chain()

    # -- base layers ----------------------------------------------------------------

    def base_layers(self, t: float) -> list[BaseLayer]:
        """Clips with their own times and weights at playback time t (weights sum to 1)."""
        st = self.state
        a = self.clip(st.clip)
        if a is None:
            return []
        if st.then_clip is not None:
            return self._transition(a, self.clip(st.then_clip), t)
        layers = [BaseLayer(a, wrap_time(t, a.start, a.duration, st.mode), 1.0)]
        if st.crossfade_clip is not None:
            layers = self._crossfade(a, self.clip(st.crossfade_clip), t, layers[0].time)
        if st.blend_clip is not None and st.blend_weight > 0:
            b = self.clip(st.blend_clip)
            w = float(np.clip(st.blend_weight, 0.0, 1.0))
            layers = [BaseLayer(x.clip, x.time, x.weight * (1 - w)) for x in layers]
            layers.append(BaseLayer(b, wrap_time(t, b.start, b.duration, st.mode), w))
        return layers

    def _transition(self, a: Clip, b: Clip, t: float) -> list[BaseLayer]:
        """A then B: the last D seconds of A blend into the first D of B (B from its time 0)."""
        len_a, len_b = a.duration - a.start, b.duration - b.start
        d = float(np.clip(self.state.transition, 0.0, min(len_a, len_b)))
        b_starts = len_a - d  # on the combined timeline, which lasts len_a + len_b - d
        if t < b_starts:
            return [BaseLayer(a, a.start + max(t, 0.0), 1.0)]
        tb = b.start + (t - b_starts)
        if t < len_a and d > 0:
            w = (t - b_starts) / d
            return [BaseLayer(a, a.start + t, 1.0 - w), BaseLayer(b, tb, w)]
        return [BaseLayer(b, wrap_time(tb, b.start, b.duration, self.state.mode), 1.0)]

    def _crossfade(self, a: Clip, b: Clip, t: float, ta: float) -> list[BaseLayer]:
        st = self.state
        t0, d = st.crossfade_at, max(st.crossfade_duration, 0.0)
        if t < t0:
            return [BaseLayer(a, ta, 1.0)]
        w = 1.0 if d == 0 else float(np.clip((t - t0) / d, 0.0, 1.0))
        len_a, len_b = a.duration - a.start, b.duration - b.start
        if st.crossfade_warp and len_a > 0 and len_b > 0:
            # phase sync: B runs at A's phase during the fade, then on at its own rate
            def phase(time):
                return (wrap_time(time, a.start, a.duration, "loop") - a.start) / len_a

            if t <= t0 + d:
                tb = b.start + phase(t) * len_b
            else:
                tb = b.start + phase(t0 + d) * len_b + (t - t0 - d)
        else:
            tb = b.start + (t - t0)
        tb = wrap_time(tb, b.start, b.duration, st.mode)
        layers = [BaseLayer(b, tb, w)]
        if w < 1.0:
            layers.insert(0, BaseLayer(a, ta, 1.0 - w))
        return layers

    # -- evaluation -----------------------------------------------------------------

    def local_pose(self, t: float) -> LocalPose:
        st, skel = self.state, self.model.skeleton
        layers = self.base_layers(t)
        if layers:
            poses = [sample(x.clip, skel, [x.time], st.interp) for x in layers]
            pose = mix(poses, [x.weight for x in layers], skel)
        else:
            pose = sample(None, skel, [0.0])
        for layer in st.layers:
            clip = self.clip(layer.clip)
            lt = wrap_time(t, clip.start, clip.duration, "loop")
            lp = sample(clip, skel, [lt], st.interp)
            weight = self.mask(layer.subtree) * layer.weight
            if layer.additive:
                ref = sample(clip, skel, [clip.start], st.interp)
                pose = add(pose, lp, ref, weight)
            else:
                pose = override(pose, lp, weight)
        return pose

    def local_matrices(self, t: float, pose: LocalPose | None = None) -> np.ndarray:
        """(1, J, 4, 4) local matrices with the shake, triggered shakes and noise applied."""
        st, skel = self.state, self.model.skeleton
        if pose is None:
            pose = self.local_pose(t)
        local = local_matrices(skel, pose.translation, pose.rotation, pose.scale)
        if st.shake_enabled:
            self._apply_shake(local, st.shake, t, 1.0 - st.shake.fade)
        for trig in st.triggers:
            e = envelope(t - trig.start, trig.duration)
            if e > 0:
                params = shake_from_preset(trig.preset)
                params.amplitude *= trig.strength
                self._apply_shake(local, params, t - trig.start, e)
        if st.noise.enabled:
            n = st.noise
            key = (n.seed, n.frequency)
            if key not in self._noise:
                self._noise[key] = NoiseShake(skel.joint_count, seed=n.seed, frequency=n.frequency)
            mods = self.modifiers(n.bone, n.attenuation)
            angles = self._noise[key].angles([t]) * (n.amplitude * mods)[None, :, None]
            local[...] = local @ rotation_offsets(angles)
        return local

    def shake_modifiers(self, params: ShakeParams) -> np.ndarray:
        # A preset's bone is a list of usual names; an edited bone is taken literally.
        preset = preset_bone_candidates(params.type) if params.type in PRESETS else None
        candidates = preset if preset and params.bone == preset[0] else None
        return self.modifiers(params.bone, params.attenuation, candidates)

    def _apply_shake(self, local, params: ShakeParams, t: float, strength: float):
        mods = self.shake_modifiers(params)
        f = shake_factor(t, params.speed, params.amplitude) * mods * strength
        apply_offsets(local, f[None], params.trans, params.rot, self.unit)

    def world(self, t: float) -> np.ndarray:
        return local_to_world(self.model.skeleton, self.local_matrices(t))

    def _palettes(self, world: np.ndarray) -> list[np.ndarray]:
        return [palette(world, s.joints, s.inverse_bind) for s in self.model.skins]

    def _spring_chain(self) -> SpringChain | None:
        sp = self.state.spring
        if not sp.enabled or sp.chain is None:
            self._spring = None
            return None
        key = (sp.chain,)
        if self._spring is None or self._spring_key != key:
            chain = chain_from(self.model.skeleton, self.joint(sp.chain))
            if len(chain) < 2:
                raise EngineError(f"joint {sp.chain!r} has no children to make a spring chain of")
            self._spring = SpringChain(self.model.skeleton, chain, SpringParams())
            self._spring_key = key
        self._spring.params = SpringParams(sp.stiffness, sp.damping, sp.gravity)
        return self._spring

    def pose_at(self, t: float) -> Pose:
        """The pose at playback time t, deterministically (springs simulated from 0)."""
        pose = self.local_pose(t)
        world = local_to_world(self.model.skeleton, self.local_matrices(t, pose))
        chain = self._spring_chain()
        if chain is not None:
            chain.reset()
            steps = int(np.floor(t / SPRING_FRAME + 1e-9))
            for k in range(steps + 1):
                tk = k * SPRING_FRAME
                w = local_to_world(self.model.skeleton, self.local_matrices(tk))
                chain.update(w, SPRING_FRAME if k else 0.0)
            chain.update(world, t - steps * SPRING_FRAME)  # the last part-frame, bending `world`
        return Pose(local=pose, world=world, palettes=self._palettes(world))

    def advance(self, dt: float) -> Pose:
        """Real-time stepping: move the playback clock by dt * speed and step springs by dt."""
        st = self.state
        if st.playing:
            st.time += dt * st.speed
        pose = self.local_pose(st.time)
        world = local_to_world(self.model.skeleton, self.local_matrices(st.time, pose))
        chain = self._spring_chain()
        if chain is not None:
            chain.update(world, dt if st.playing else 0.0)
        return Pose(local=pose, world=world, palettes=self._palettes(world))

