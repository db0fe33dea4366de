"""The animation engine: an AnimState and a model in, the pose at a playback time out.

Per evaluation, in ARCHITECTURE.md's order:
  the mixer (AnimState.actions resolved: base actions mixed, override / add layers on top)
  -> anim.pose.pose_from_local: local matrices -> procedural (shake, triggered shakes, noise)
  -> world -> springs on chains -> palettes

``evaluate`` is the one entry: every caller (window, CLI, API, tests) goes through it.
It never moves the playback time (controller.Clock does). Everything is a function
of (model, state, t) except springs, which carry velocity: ``spring_dt=None``
simulates them from 0 with a fixed step (deterministic), a number steps them by
that much (real time). Where only drawing needs the pose, the compiled kernel
evaluates it when the state uses nothing the kernel lacks (kernel_path.py decides).
"""

from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np

from ..anim.clip import Clip
from ..anim.masks import joint_mask, resolve_joint
from ..anim.mixer import Mixer, SourcedMixer, Weighted
from ..anim.pose import Pose, pose_from_local
from ..anim.procedural import (
    NoiseShake,
    apply_offsets,
    bind_height,
    rotation_offsets,
    shake_factor,
    shake_modifiers,
)
from ..anim.sampling import LocalPose
from ..anim.springs import SpringChain, SpringParams, chain_from
from ..model import Model
from .graph import GraphError
from .kernel_path import KernelPath
from .schedule import clip_of, resolve
from .state import PRESETS, AnimState, EngineError, ShakeParams, preset_bone_candidates

__all__ = ["Engine", "EngineError", "envelope", "SPRING_FRAME"]

SPRING_FRAME = 1.0 / 60.0  # the frame step deterministic evaluation simulates springs with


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
    def __init__(self, model: Model, state: AnimState | None = None):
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
        self.kernel = KernelPath(model)
        from .motion_layers import MotionLayers

        self.motion = MotionLayers(self)  # root motion, foot locking, look-at (after the mixer)
        self.path = "numpy"  # which path the last evaluation took, and why (the panel shows it)
        self._graph = None  # (document's JSON text, GraphPlayback) for AnimState.graph

    # -- lookups --------------------------------------------------------------------

    def clip(self, key: str | None) -> Clip | None:
        return clip_of(self.model, key)

    def joint(self, name: str) -> int:
        try:
            return resolve_joint(self.model.skeleton, name)
        except KeyError as e:
            raise EngineError(e.args[0]) from None

    def modifiers(self, bone: str | None, attenuation: float, candidates: list[str] | None = None) -> np.ndarray:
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

    def mask(self, spec: str | None) -> np.ndarray | None:
        if spec is None:
            return None
        if spec not in self._masks:
            try:
                self._masks[spec] = joint_mask(self.model.skeleton, spec)
            except KeyError as e:
                raise EngineError(e.args[0]) from None
        return self._masks[spec]

    def validate(self) -> None:
        """Resolve every clip, joint and mask the state names; EngineError on the first miss."""
        st = self.state
        self.mixer()
        if st.shake_enabled:
            self.shake_modifiers(st.shake)
        for trig in st.triggers:
            self.shake_modifiers(trig.params())
        if st.noise.enabled:
            self.modifiers(st.noise.bone, st.noise.attenuation)
        self._spring_chain()

    # -- the mixer ------------------------------------------------------------------

    def mixer(self) -> Mixer:
        """The state's actions with their clips and masks resolved; with a graph, its clips and weights
        at each t make the base pose (the actions' layers on top)."""
        resolved = (resolve(self.model, a, self.state.mode, self.mask(a.mask)) for a in self.state.actions)
        actions = [m for m in resolved if m is not None]
        graph = self.graph()
        if graph is not None:
            return SourcedMixer(actions, graph.entries, lambda: graph.run().span())
        return Mixer(actions)

    def graph(self):
        """The state's animation graph played (playback/graph_run.GraphPlayback), None without one;
        rebuilt when the document changes. EngineError naming the problem when it cannot play."""
        doc = self.state.graph
        if doc is None:
            self._graph = None
            return None
        key = json.dumps(doc, sort_keys=True)
        if self._graph is None or self._graph[0] != key:
            from .graph_run import GraphPlayback

            try:
                self._graph = (key, GraphPlayback(self, doc))
            except GraphError as e:
                raise EngineError(f"graph: {e}") from None
        return self._graph[1]

    def clip_required(self, key: str) -> Clip:
        """A clip the graph names (EngineError when the model has none by that name)."""
        clip = self.clip(key)
        if clip is None:
            raise EngineError(f"graph: clip {key!r}: the model has no clips")
        return clip

    def base_layers(self, t: float) -> list[Weighted]:
        """The base clips with their own times and weights at playback time t."""
        return self.mixer().base(t)

    def current_clip(self, t: float | None = None) -> Clip | None:
        """What is playing at t (default: now): the base clip that weighs most."""
        action = self.mixer().current(self.state.time if t is None else t)
        return action.clip if action is not None else None

    def span(self) -> tuple[float, float]:
        """The playback times over which the schedule plays through once (for the clock)."""
        return self.mixer().span()

    # -- evaluation -----------------------------------------------------------------

    def local_pose(self, t: float) -> LocalPose:
        return self.motion.apply(t, self.mixer().local_pose(self.model.skeleton, t, self.state.interp))

    def local_matrices(self, t: float, pose: LocalPose | None = None) -> np.ndarray:
        """(1, J, 4, 4) local matrices with the shake, triggered shakes and noise applied."""
        from ..anim.hierarchy import local_matrices

        pose = self.local_pose(t) if pose is None else pose
        local = local_matrices(self.model.skeleton, pose.translation, pose.rotation, pose.scale)
        self.procedural(t)(local)
        return local

    def procedural(self, t: float) -> Callable[[np.ndarray], None]:
        """The procedural layers at t, as an in-place edit of (1, J, 4, 4) local matrices."""
        st, skel = self.state, self.model.skeleton

        def apply(local: np.ndarray):
            if st.shake_enabled:
                self._apply_shake(local, st.shake, t, 1.0 - st.shake.fade)
            for trig in st.triggers:
                e = envelope(t - trig.start, trig.duration)
                if e > 0:
                    params = trig.params()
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

        return apply

    def shake_modifiers(self, params: ShakeParams) -> np.ndarray:
        # A preset's bone is a list of usual names; an edited bone is taken literally.
        preset = preset_bone_candidates(params.type) if params.type in PRESETS else None
        candidates = preset if preset and params.bone == preset[0] else None
        return self.modifiers(params.bone, params.attenuation, candidates)

    def _apply_shake(self, local: np.ndarray, params: ShakeParams, t: float, strength: float) -> None:
        mods = self.shake_modifiers(params)
        f = shake_factor(t, params.speed, params.amplitude) * mods * strength
        apply_offsets(local, f[None], params.trans, params.rot, self.unit)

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

    def restart_springs(self) -> None:
        """Forget the springs' motion (after a jump in time): they start again at rest."""
        self._spring = None

    def _springs(self, t: float, spring_dt: float | None) -> Callable[[np.ndarray], None] | None:
        """The spring chain as an in-place edit of world matrices, or None when off."""
        chain = self._spring_chain()
        if chain is None:
            return None
        if spring_dt is not None:
            return lambda world: chain.update(world, spring_dt)
        skel = self.model.skeleton

        def simulate_from_zero(world: np.ndarray):
            from ..anim.hierarchy import local_to_world

            chain.reset()
            steps = int(np.floor(t / SPRING_FRAME + 1e-9))
            for k in range(steps + 1):
                tk = k * SPRING_FRAME
                chain.update(local_to_world(skel, self.local_matrices(tk)), SPRING_FRAME if k else 0.0)
            chain.update(world, t - steps * SPRING_FRAME)  # the last part-frame, bending `world`

        return simulate_from_zero

    def evaluate(self, t: float, spring_dt: float | None = None, draw_only: bool = False) -> Pose:
        """The pose at playback time t: the one evaluation path.

        spring_dt: None simulates springs from 0 (deterministic); a number steps them by it.
        draw_only: only what drawing needs is asked for (the palettes, the world matrices of
        skin joints; ``local`` may be None and other nodes' world NaN), so the compiled
        kernel may run; it does when the state uses nothing it lacks.
        """
        graph = self.graph()
        if graph is not None and spring_dt is not None:
            graph.step_live(t)  # the window's clock: the graph stepped on, not replayed from 0
        if draw_only:
            reason = self.kernel.unsupported(self, t)
            if reason is None:
                self.path = "kernel"
                return self._morph_overrides(self.kernel.evaluate(self, t))
            self.path = f"numpy ({reason})"
        else:
            self.path = "numpy"
        local = self.local_pose(t)
        return self._morph_overrides(pose_from_local(self.model.skeleton, self.model.skins, local,
                                                     on_local=self.procedural(t),
                                                     on_world=self._springs(t, spring_dt)))

    def _morph_overrides(self, pose: Pose) -> Pose:
        """The state's hand-set morph weights over what the clips gave (slots out of range ignored)."""
        overrides = self.state.morph_overrides
        layout = self.model.skeleton.morph
        if pose.morph_weights is None:
            pose.morph_weights = np.repeat(layout.rest[None], len(pose.world), axis=0)
        if overrides:
            slots = np.array([s for s in overrides if 0 <= int(s) < layout.size], np.int64)
            if len(slots):
                pose.morph_weights = pose.morph_weights.copy()
                pose.morph_weights[:, slots] = [float(overrides[int(s)]) for s in slots]
        return pose

    def pose_at(self, t: float) -> Pose:
        """The exact pose at playback time t, deterministically (springs simulated from 0)."""
        return self.evaluate(t)
