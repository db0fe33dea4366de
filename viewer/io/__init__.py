"""Readers: one module per format, each turning a file into the runtime Model."""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError

SUFFIXES = {".gltf": "gltf", ".glb": "gltf", ".x": "x", ".fbx": "fbx", ".bvh": "bvh"}


def load(path: str | Path, up: str = "auto", units: str | float | None = "auto"):
    """Load any supported model file, turned Y up (see up_axis); raises ModelError with a one-line message.

    ``units`` applies to formats without a unit of their own (BVH); ``up`` is auto|y|z|x.
    """
    from .up_axis import apply_up

    model = _read(Path(path), units)
    try:
        return apply_up(model, up)
    except ValueError as e:
        raise ModelError(model.path, str(e)) from None


def _read(path: Path, units):
    path = Path(path)
    kind = SUFFIXES.get(path.suffix.lower())
    if kind is None:
        if not path.exists():
            raise ModelError(path, f"no such file: {path}")
        known = ", ".join(sorted(SUFFIXES))
        raise ModelError(path, f"unsupported file type {path.suffix or '(none)'!r} (known: {known})")
    if kind == "bvh":
        from .bvh import load_bvh

        return load_bvh(path, units)
    if kind == "fbx":
        from .fbx import load_fbx

        return load_fbx(path)
    if kind == "x":
        from .xfile import load_xfile

        return load_xfile(path)
    from .gltf import load_gltf

    return load_gltf(path)
