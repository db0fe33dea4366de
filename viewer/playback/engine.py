"""The animation engine: an AnimState and a model in, the pose at a playback time out.

Per evaluation, in ARCHITECTURE.md's order: ``resolve`` builds the frame (playback/resolved.Frame:
the mixer, built once, and everything else that plays at t); then the base actions mixed, and
the layers of resolved.LAYERS that are on, by stage: the local pose (override / add layers,
root motion / IK) -> local matrices (shake, triggered shakes, noise) -> world (springs) ->
palettes -> the morph weights (hand-set overrides).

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
    envelope,
    rotation_offsets,
    shake_factor,
    shake_modifiers,
)
from ..anim.sampling import LocalPose
from ..anim.springs import SpringChain, SpringParams, chain_from
from ..model import Model
from .graph import GraphError
from .kernel_path import KernelPath
from .motion_layers import MotionLayers
from .resolved import LAYERS, ActiveTrigger, Frame, Layer
from .schedule import clip_of, resolve
from .state import PRESETS, AnimState, EngineError, ShakeParams, preset_bone_candidates

__all__ = ["Engine", "EngineError", "envelope", "SPRING_FRAME"]

SPRING_FRAME = 1.0 / 60.0  # the frame step deterministic evaluation simulates springs with


class Engine:
    """Plays an AnimState on a model: ``evaluate(t)`` is the pose at playback time t.

    It owns what is derived from the model and kept between frames (shake modifiers and joint
    masks per setting, the noise generators, the spring chain and its motion, the played graph,
    the compiled kernel's prepared calls in ``kernel``, the motion layers' per-clip facts in
    ``motion``) and reads ``state`` afresh at each evaluation. ``layers`` (resolved.LAYERS) is
    what the reference path applies and the kernel gate reads; ``path`` says which path the
    last evaluation took, ``applied`` which layers it applied, ``warnings`` what the panel shows.
    """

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
        self.kernel = KernelPath(model, self.unit)
        self.motion = MotionLayers(model, self.warnings)  # root motion, foot locking, look-at (after the mixer)
        self.layers: tuple[Layer, ...] = LAYERS
        self.applied: tuple[str, ...] = ()  # the layers the last evaluation applied
        self._appliers = self._layer_appliers()
        self.route = "numpy"  # which way the last evaluation went (kernel or numpy), and why (the panel shows it)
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

    # -- the frame ------------------------------------------------------------------

    def resolve(self, t: float, spring_dt: float | None = None) -> Frame:
        """What plays at playback time t, resolved once (the mixer built here): the record the
        kernel gate, the kernel, the motion layers and the reference path read."""
        return self._frame_at(self.mixer(), t, spring_dt)

    def _frame_at(self, mixer: Mixer, t: float, spring_dt: float | None = None) -> Frame:
        st = self.state
        triggers = []
        for trig in st.triggers:
            e = envelope(t - trig.start, trig.duration)
            if e > 0:
                params = trig.params()
                params.amplitude *= trig.strength
                u = t - trig.start
                triggers.append(ActiveTrigger(params, self.shake_modifiers(params), u,
                                              shake_factor(u, params.speed, params.amplitude), e))
        shake = st.shake if st.shake_enabled else None
        return Frame(t=t, mixer=mixer, base=mixer.base(t), layers=mixer.layers(t), interp=st.interp,
                     shake=shake, shake_modifiers=self.shake_modifiers(shake) if shake is not None else None,
                     shake_factor=shake_factor(t, shake.speed, shake.amplitude) if shake is not None else 0.0,
                     shake_strength=1.0 - st.shake.fade, triggers=triggers,
                     noise=st.noise if st.noise.enabled else None,
                     springs=st.spring if st.spring.enabled else None, spring_dt=spring_dt,
                     motion=st.motion, morph_overrides=st.morph_overrides)

    def local_pose(self, t: float) -> LocalPose:
        """(1, J, .) local TRS at t: the base mix with the local-pose layers on."""
        frame = self.resolve(t)
        return self._pose(frame, self._on(frame))

    def local_matrices(self, t: float, pose: LocalPose | None = None) -> np.ndarray:
        """(1, J, 4, 4) local matrices with the shake, triggered shakes and noise applied."""
        return self._local_matrices(self.resolve(t), pose)

    def procedural(self, t: float) -> Callable[[np.ndarray], None]:
        """The procedural layers at t, as an in-place edit of (1, J, 4, 4) local matrices."""
        frame = self.resolve(t)
        return self._on_local(frame, self._on(frame))

    # -- the layers, by stage (resolved.LAYERS) ---------------------------------------

    def _layer_appliers(self) -> dict[str, Callable]:
        """Each layer's edit by name: (frame, the stage's value) -> the new value, or None where
        it edits the value in place (local and world matrices)."""
        skel = self.model.skeleton
        return {
            "a masked or additive layer": lambda f, pose: f.mixer.apply_layers(pose, skel, f.layers, f.interp),
            "root motion / IK layers": self.motion.apply,
            "shake": lambda f, local: self._offsets(local, f.shake,
                                                    f.shake_factor * f.shake_modifiers * f.shake_strength),
            "a triggered shake": self._apply_triggers,
            "noise": self._apply_noise,
            "springs": self._apply_springs,
            "morph overrides": self._apply_morph_overrides,
        }

    def _on(self, frame: Frame) -> tuple[Layer, ...]:
        """The layers on in ``frame``, in the list's order (asked once per frame)."""
        return tuple(layer for layer in self.layers if layer.active(frame))

    def _stage(self, on: tuple[Layer, ...], stage: str) -> list[Callable]:
        """The edits of the layers ``on`` at ``stage``, in the list's order."""
        out = []
        for layer in on:
            if layer.stage == stage:
                apply = self._appliers.get(layer.name)
                if apply is None:
                    raise EngineError(f"layer {layer.name!r}: the engine has no way to apply it")
                out.append(apply)
        return out

    def _pose(self, frame: Frame, on: tuple[Layer, ...]) -> LocalPose:
        pose = Mixer.mix_base(self.model.skeleton, frame.base, frame.interp)
        for apply in self._stage(on, "pose"):
            pose = apply(frame, pose)
        return pose

    def _on_local(self, frame: Frame, on: tuple[Layer, ...]) -> Callable[[np.ndarray], None]:
        edits = self._stage(on, "local")

        def apply(local: np.ndarray):
            for edit in edits:
                edit(frame, local)

        return apply

    def _local_matrices(self, frame: Frame, pose: LocalPose | None = None) -> np.ndarray:
        from ..anim.hierarchy import local_matrices

        on = self._on(frame)
        pose = self._pose(frame, on) if pose is None else pose
        local = local_matrices(self.model.skeleton, pose.translation, pose.rotation, pose.scale)
        self._on_local(frame, on)(local)
        return local

    def shake_modifiers(self, params: ShakeParams) -> np.ndarray:
        # A preset's bone is a list of usual names; an edited bone is taken literally.
        preset = preset_bone_candidates(params.type) if params.type in PRESETS else None
        candidates = preset if preset and params.bone == preset[0] else None
        return self.modifiers(params.bone, params.attenuation, candidates)

    def _apply_shake(self, local: np.ndarray, params: ShakeParams, t: float, strength: float) -> None:
        """``params``' shake at its own time t, scaled by strength, on (1, J, 4, 4) local matrices."""
        f = shake_factor(t, params.speed, params.amplitude) * self.shake_modifiers(params) * strength
        self._offsets(local, params, f)

    def _offsets(self, local: np.ndarray, params: ShakeParams, f: np.ndarray) -> None:
        """The shake's offsets for the per-joint factors f (J,) on local matrices."""
        apply_offsets(local, f[None], params.trans, params.rot, self.unit)

    def _apply_triggers(self, frame: Frame, local: np.ndarray) -> None:
        for trig in frame.triggers:
            self._offsets(local, trig.params, trig.factor * trig.modifiers * trig.envelope)

    def _apply_noise(self, frame: Frame, local: np.ndarray) -> None:
        n = frame.noise
        key = (n.seed, n.frequency)
        if key not in self._noise:
            self._noise[key] = NoiseShake(self.model.skeleton.joint_count, seed=n.seed, frequency=n.frequency)
        mods = self.modifiers(n.bone, n.attenuation)
        angles = self._noise[key].angles([frame.t]) * (n.amplitude * mods)[None, :, None]
        local[...] = local @ rotation_offsets(angles)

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

    def _apply_springs(self, frame: Frame, world: np.ndarray) -> None:
        """The spring chain bending ``world``: stepped by frame.spring_dt, or simulated from 0."""
        chain = self._spring_chain()
        if chain is None:
            return
        if frame.spring_dt is not None:
            chain.update(world, frame.spring_dt)
            return
        from ..anim.hierarchy import local_to_world

        skel, t = self.model.skeleton, frame.t
        chain.reset()
        steps = int(np.floor(t / SPRING_FRAME + 1e-9))
        for k in range(steps + 1):
            tk = k * SPRING_FRAME  # each step's frame from the same mixer
            chain.update(local_to_world(skel, self._local_matrices(self._frame_at(frame.mixer, tk))),
                         SPRING_FRAME if k else 0.0)
        chain.update(world, t - steps * SPRING_FRAME)  # the last part-frame, bending `world`

    def _apply_morph_overrides(self, frame: Frame, pose: Pose) -> Pose:
        """The state's hand-set morph weights over what the clips gave (slots out of range ignored)."""
        overrides, layout = frame.morph_overrides, self.model.skeleton.morph
        slots = np.array([s for s in overrides if 0 <= int(s) < layout.size], np.int64)
        if len(slots):
            pose.morph_weights = pose.morph_weights.copy()
            pose.morph_weights[:, slots] = [float(overrides[int(s)]) for s in slots]
        return pose

    # -- evaluation -----------------------------------------------------------------

    def evaluate(self, t: float, spring_dt: float | None = None, draw_only: bool = False) -> Pose:
        """The pose at playback time t: the one evaluation path.

        spring_dt: None simulates springs from 0 (deterministic); a number steps them by it.
        draw_only: only what drawing needs is asked for (the palettes, the world matrices of
        skin joints; ``local`` may be None and other nodes' world NaN), so the compiled
        kernel may run; it does when the frame has no layer on that it lacks.
        """
        graph = self.graph()
        if graph is not None:
            graph.clocked = spring_dt is not None
            if graph.clocked:
                graph.step_live(t)  # the window's clock: the graph stepped on, not replayed from 0
        frame = self.resolve(t, spring_dt)
        on = self._on(frame)
        self.applied = tuple(layer.name for layer in on)
        if draw_only:
            reason = self.kernel.unsupported(frame, on)
            if reason is None:
                self.route = "kernel"
                return self._finish(frame, on, self.kernel.pose(frame))
            self.route = f"numpy ({reason})"
        else:
            self.route = "numpy"
        return self._finish(frame, on, self._reference(frame, on))

    def _reference(self, frame: Frame, on: tuple[Layer, ...]) -> Pose:
        """The numpy path: the base mix and every layer on in the frame, stage by stage."""
        world = self._stage(on, "world")

        def on_world(w: np.ndarray):
            for edit in world:
                edit(frame, w)

        return pose_from_local(self.model.skeleton, self.model.skins, self._pose(frame, on),
                               on_local=self._on_local(frame, on), on_world=on_world if world else None)

    def _finish(self, frame: Frame, on: tuple[Layer, ...], pose: Pose) -> Pose:
        """Either path's pose with its morph weights filled (the rest where no clip animates
        them) and the morph-stage layers on."""
        if pose.morph_weights is None:
            pose.morph_weights = np.repeat(self.model.skeleton.morph.rest[None], len(pose.world), axis=0)
        for apply in self._stage(on, "morph"):
            pose = apply(frame, pose)
        return pose

    def pose_at(self, t: float) -> Pose:
        """The exact pose at playback time t, deterministically (springs simulated from 0)."""
        return self.evaluate(t)
