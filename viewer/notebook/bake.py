"""What plays, baked to one glTF for the browser: every clip with the widget's options (blends, layers,
the shake, retargeted motion), through the project's exporter (playback/bake.py, io/gltf_export.py)."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

from ..errors import ModelError
from . import glb


@dataclass
class Baked:
    """A GLB holding the model and one animation per clip, and each clip's place on the engine's
    timeline: ``clips`` = [{"name", "start", "end", "length"}]: the clip plays from ``start`` to ``end``
    (its last key: ``Clip.duration``), ``length = end - start`` seconds; widget time = start + the
    animation's (the baked animation starts at 0)."""

    glb: bytes
    clips: list


def clip_names(character) -> list[str]:
    return [c.name for c in character.clips]


def bake(character, clip: str | None, options: dict, fps: float = 30.0, names: list[str] | None = None) -> Baked:
    """``names`` (default: every clip) baked at ``fps``; ``clip`` first and required to bake, the others
    skipped when the options do not fit them (a layer naming a joint of another clip's rig, ...).
    No clips (a still model): the model alone."""
    names = clip_names(character) if names is None else list(names)
    first = clip if clip is not None else (names[0] if names else None)
    order = [first] + [n for n in names if n != first] if first is not None else []
    files, clips = [], []
    for name in order:
        try:
            data, info = _bake_one(character, name, options, fps, model_too=not files)
        except ModelError:
            if not files:
                raise
            continue
        files.append(data)
        clips.append(info)
    if not files:
        return Baked(_write(character.model, character.model, "rest", [0.0], None), [])
    return Baked(glb.merge_animations(files[0], files[1:]), clips)


def _bake_one(character, name: str, options: dict, fps: float, model_too: bool) -> tuple[bytes, dict]:
    """One clip through the exporter: the whole model (the first) or its animation alone."""
    from ..playback.bake import bake as bake_trs
    from ..playback.bake import export_times

    engine = character.engine(name, 0.0, **options)
    times = export_times(engine, fps, None)
    trs = bake_trs(engine, times)
    model = character.model
    # the animation alone: the skeleton without meshes, so only channels are written
    target = model if model_too else SimpleNamespace(skeleton=model.skeleton, materials=[], skins=[], meshes=[])
    data = _write(model, target, name, times - times[0], trs)
    start, end = float(times[0]), float(times[-1])
    return data, {"name": name, "start": start, "end": end, "length": end - start}


def _write(model, target, name: str, times, trs) -> bytes:
    from ..io.gltf_export import write_model

    if trs is None:  # the rest pose: one key, so no animation is written
        skel = model.skeleton
        trs = (skel.rest_translation[None], skel.rest_rotation[None], skel.rest_scale[None])
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "baked.glb"
        write_model(target, path, name, times, *trs)
        return path.read_bytes()
