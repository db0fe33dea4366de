"""The Python API: load a character, pose it with the command line's options, render it headless.

    import viewer
    model = viewer.load("CesiumMan.glb")
    pose = model.pose(clip=0, time=0.5, shake={"amplitude": 0.3})
    image = viewer.render(model, pose, size=(640, 480))   # (480, 640, 3) uint8

``viewer pose`` and ``viewer shot`` are thin layers over ``Character.pose`` and
``render``. Everything heavy (the GL context, numba) loads on first use.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import ModelError, UsageError

__all__ = ["Character", "PoseResult", "load", "render"]

POSE_ARRAYS = ("joint_names", "parents", "local_translation", "local_rotation", "local_scale", "world", "palette",
               "node_world", "positions", "normals", "counts", "morph_weights", "morph_counts", "morph_meshes")


def load(path: str | Path, up: str = "auto", units: str | float = "auto") -> Character:
    """Any supported model file (.glb, .gltf, .x, .fbx, .bvh), turned Y up (``up``: auto|y|z|x; ``units``
    for BVH); ModelError with a one-line message otherwise."""
    from .io import load as read

    return Character(read(Path(path), up=up, units=units))


def check_showable(model) -> None:
    """ModelError, one line, for a model with nothing to pose or draw: a valid glTF document may
    hold no scene and no nodes (``viewer info`` describes it; pose, shot and the rest refuse it)."""
    if model.skeleton.joint_count == 0:
        raise ModelError(model.path, "nothing to show: the file has no nodes")


MAX_VIEWS = 3  # headless views a character keeps (one per size, msaa, palette), least recent dropped


@dataclass
class Character:
    """A loaded model: its skeleton, skins, meshes and clips (``model``), posed on request.

    ``render`` uploads the model to the GPU once per image size and keeps it for the next frame;
    ``close()`` (or the end of a ``with viewer.load(...) as c:`` block) releases those buffers,
    textures and shaders at once, and a character that is simply dropped releases them when it
    is garbage-collected. A closed character can still pose, and render again (uploading anew).
    """

    model: object  # viewer.model.Model
    _views: dict = field(default_factory=dict, repr=False)  # (size, msaa, palette) -> HeadlessView

    def close(self) -> None:
        """Release every GPU resource this character's renders made."""
        views = list(self._views.values())
        self._views.clear()
        for view in views:
            view.release()

    def __enter__(self) -> Character:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def clips(self) -> list:
        """The clips (each with .name, .start, .duration in seconds)."""
        return self.model.clips

    @property
    def joint_names(self) -> list[str]:
        return list(self.model.skeleton.names)

    def engine(self, clip=None, time: float = 0.0, options=None, **keywords):
        """The playback Engine for these options, every name checked (UsageError / ModelError)."""
        from .options import engine_for

        return engine_for(self.model, self.animation_options(clip, time, options, **keywords))

    def animation_options(self, clip=None, time: float = 0.0, options=None, **keywords):
        """The typed AnimationOptions of ``pose``'s keywords (or ``options`` as given), the motion file
        retargeted onto this character and its clip the default."""
        from .options import AnimationOptions

        if options is None:
            options = AnimationOptions.from_keywords(clip, time, **keywords)
        elif keywords or clip is not None or time:
            raise UsageError("give options=AnimationOptions or keywords, not both")
        if not options.motion.file:
            return options
        name = attach_motion(self.model, options.motion.file, options.motion.bone_map)
        return options if options.clip is not None else replace(options, clip=name)

    def with_motion(self, clip, options: dict):
        """Retarget ``options["motion"]`` (FILE[:CLIP]) onto this character once; the clip to play."""
        if not options.get("motion"):
            return clip
        name = attach_motion(self.model, options["motion"], options.get("bone_map"))
        return name if clip is None else clip

    def pose(self, clip: int | str | None = None, time: float = 0.0, options=None, **keywords) -> PoseResult:
        """The pose at ``time`` with the command line's animation options as keywords: interp, speed,
        loop, blend=("idle", 0.3), then / transition, crossfade / at / duration / warp, layer,
        additive, shake (a preset, a JSON file or a dict of parameters), trigger, bumps, noise...,
        spring..., morph={"Head:Surprised": 1.0} (weights by hand), blend_space="walk@0,run@1" /
        param=0.5 / sync="markers" or graph="FILE.json" (or its dict) / set={"speed": 1.5} (README:
        Locomotion). ``clip``: index, name or "none" (default: the first clip). ``options``: an
        AnimationOptions (viewer.options) instead of the keywords, clip and time."""
        from .options import engine_for

        check_showable(self.model)
        options = self.animation_options(clip, time, options, **keywords)
        clip = options.clip
        try:
            base = self.model.clip(clip) if clip is not None else (self.clips[0] if self.clips else None)
        except KeyError as e:
            raise ModelError(self.model.path, e.args[0]) from None
        engine = engine_for(self.model, options)
        pose = engine.pose_at(options.time)
        if engine.state.graph is not None:  # the graph's base: the clip weighing most at ``time``
            base = engine.current_clip(options.time)
        return PoseResult(self, pose_arrays(self.model, pose), pose, options.time, base)


def split_motion(spec: str) -> tuple[str, str | None]:
    """FILE[:CLIP] -> (file, clip or None); a path that exists as written is a file."""
    if Path(spec).exists():
        return spec, None
    head, sep, tail = spec.rpartition(":")
    return (head, tail or None) if sep and head else (spec, None)


def attach_motion(model, spec: str, bone_map: str | None = None) -> str:
    """Load the motion file, retarget its clip onto ``model`` (added to model.clips, once per spec)
    and return the new clip's name. ModelError / UsageError with one line on any problem."""
    from .io import load as read
    from .playback.motion import add_motion, read_overrides
    from .playback.state import EngineError

    cache = model.source.setdefault("motions", {})
    key = (spec, bone_map)
    if key in cache:
        return cache[key]
    path, clip = split_motion(spec)
    source = read(Path(path))
    try:
        baked, bm = add_motion(model, source, clip, read_overrides(bone_map))
    except EngineError as e:
        raise ModelError(model.path, str(e)) from None
    cache[key] = baked.name
    model.source.setdefault("bone_maps", {})[baked.name] = (source, bm)
    return baked.name


@dataclass
class PoseResult:
    """One evaluated pose: the arrays ``viewer pose`` writes, as attributes (world, palette,
    positions, ...; see the README); ``_repr_png_`` renders it in a notebook."""

    character: Character
    arrays: dict
    raw: object  # viewer.anim.pose.Pose, what the renderer draws
    time: float
    clip: object = None  # the base clip asked for (the camera frames its animated bounds)

    def __getattr__(self, name: str):
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    def _repr_png_(self) -> bytes:
        import io

        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(render(self.character, self)).save(buf, format="PNG")
        return buf.getvalue()


def pose_arrays(model, pose) -> dict:
    """The arrays of ``viewer pose`` for an evaluated Pose (README: "viewer pose writes")."""
    skel = model.skeleton
    world = pose.world[0]
    # Joint space: the first skin's joints in the file's order (all nodes if no skin).
    if model.skins:
        joints = model.skins[0].joints
        pal = pose.palettes[0][0]
    else:
        joints = np.argsort(skel.source_index).astype(np.int32)
        pal = world[joints].astype(np.float32)
    position = {int(j): k for k, j in enumerate(joints)}
    parents = np.full(len(joints), -1, np.int32)
    for k, j in enumerate(joints):  # nearest ancestor that is also a joint of this space
        p = skel.parents[j]
        while p >= 0 and int(p) not in position:
            p = skel.parents[p]
        parents[k] = position[int(p)] if p >= 0 else -1
    node_world = np.empty((len(skel.parents), 4, 4))
    node_world[skel.source_index] = world
    positions, normals, counts = _posed_vertices(model, pose)
    morph = _morph_weights(model, pose)
    loc = pose.local

    def stacked(parts):
        return np.concatenate(parts).astype(np.float32) if parts else np.zeros((0, 3), np.float32)

    return {
        "joint_names": np.array([skel.names[j] for j in joints]),
        "parents": parents,
        "local_translation": loc.translation[0, joints],
        "local_rotation": loc.rotation[0, joints],
        "local_scale": loc.scale[0, joints],
        "world": world[joints],
        "palette": pal,
        "node_world": node_world,
        "positions": stacked(positions),
        "normals": stacked(normals),
        "counts": np.asarray(counts, np.int64),
        **morph,
    }


def _posed_vertices(model, pose):
    """World positions and normals of each primitive of the skinned or morphed meshes, morph then skin."""
    from .anim.deform import Deformer

    deformer = Deformer(model, pose)
    positions, normals, counts = [], [], []
    for mesh in sorted(model.meshes, key=lambda m: m.source_node):
        if mesh.skin is None and not mesh.target_count:
            continue
        for prim in mesh.primitives:
            posed = deformer.primitive(mesh, prim, normals=True)
            positions.append(posed.positions[0])
            normals.append(posed.normals[0])
            counts.append(len(posed.positions[0]))
    return positions, normals, counts


def _flat_weights(model, pose) -> np.ndarray:
    w = pose.morph_weights
    return model.skeleton.morph.rest if w is None else w[0]


def _morph_weights(model, pose) -> dict:
    """Each morphed mesh's weights (by node, as positions), flat, with their counts and mesh names."""
    weights = _flat_weights(model, pose)
    meshes = [m for m in sorted(model.meshes, key=lambda m: m.source_node) if m.target_count]
    parts = [weights[model.skeleton.morph.slots(m.node)] for m in meshes]
    return {"morph_weights": np.concatenate(parts).astype(np.float32) if parts else np.zeros(0, np.float32),
            "morph_counts": np.array([m.target_count for m in meshes], np.int64),
            "morph_meshes": np.array([m.name for m in meshes], dtype=str)}


def camera_for(model, clip, size: tuple[int, int], yaw: float = 25.0, pitch: float = 12.0,
               distance: float | None = None, interp: str = "auto"):
    """The orbit camera ``viewer shot`` uses: framing the clip's animated bounds; and those bounds."""
    from .anim.bounds import animated_bounds
    from .render.camera import OrbitCamera

    lo, hi = animated_bounds(model, clip, mode=interp)
    camera = OrbitCamera(yaw=yaw, pitch=pitch).frame(lo, hi, size[0] / size[1])
    if distance is not None:
        if distance <= 0:
            raise UsageError("distance must be positive")
        camera.distance = distance
        camera.near, camera.far = distance * 0.01, distance * 10 + float(np.ptp(hi - lo)) * 4
    return camera, (lo, hi)


def render(character: Character, pose: PoseResult, size: tuple[int, int] = (640, 480), yaw: float = 25.0,
           pitch: float = 12.0, distance: float | None = None, msaa: int = 4, palette: str = "auto",
           **options) -> np.ndarray:
    """The pose drawn headless (EGL; llvmpipe without a GPU): (height, width, 3) uint8.

    ``options``: RenderOptions fields (skinning="dqs", skeleton=True, grid=False,
    background=(r, g, b), max_influences, cpu_skinning, skin_pass, look="pbr" | "fast",
    tone_map="neutral" | "aces", exposure=EV, shadow=True).
    """
    from .render.renderer import RenderOptions

    size = (int(size[0]), int(size[1]))
    if not (16 <= size[0] <= 8192 and 16 <= size[1] <= 8192):
        raise UsageError(f"size {size}: each side must be 16 to 8192 pixels")
    camera, ground = camera_for(character.model, pose.clip, size, yaw, pitch, distance)
    view = _view(character, size, msaa, palette)
    return view.render(pose.raw, camera, RenderOptions(**options), ground=ground)


def _view(character: Character, size: tuple[int, int], msaa: int, palette: str):
    """The character's view for (size, msaa, palette), made on first use; at most MAX_VIEWS kept,
    the least recently used released first (a notebook trying sizes does not pile up uploads)."""
    from .render.context import ContextError
    from .render.headless import HeadlessView

    views, key = character._views, (size, msaa, palette)
    view = views.pop(key, None)
    if view is None:
        while len(views) >= MAX_VIEWS:
            views.pop(next(iter(views))).release()
        try:
            # textures no larger than the image: one frame of a whole character cannot show more
            view = HeadlessView(character.model, size, samples=msaa, palette=palette,
                                max_texture_size=max(256, 1 << (max(size) - 1).bit_length() - 1))
        except ContextError as e:
            raise UsageError(str(e)) from None
        except ValueError as e:
            raise ModelError(character.model.path, str(e)) from None
    views[key] = view  # last: the most recently used
    return view
