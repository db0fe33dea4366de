"""Readers: one module per format, each turning a file into the runtime Model."""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError

SUFFIXES = {".gltf": "gltf", ".glb": "gltf", ".x": "x"}


def load(path: str | Path):
    """Load any supported model file; raises ModelError with a one-line message."""
    path = Path(path)
    kind = SUFFIXES.get(path.suffix.lower())
    if kind is None:
        if not path.exists():
            raise ModelError(path, f"no such file: {path}")
        known = ", ".join(sorted(SUFFIXES))
        raise ModelError(path, f"unsupported file type {path.suffix or '(none)'!r} (known: {known})")
    if kind == "x":
        from .xfile import load_xfile

        return load_xfile(path)
    from .gltf import load_gltf

    return load_gltf(path)
