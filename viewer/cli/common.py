"""Helpers the commands share: loading a model and resolving --clip against it."""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError


def load_model(path: str):
    from ..io import load

    return load(Path(path))


def resolve_clip(model, key):
    """The clip for ``--clip`` (default: the first clip, or the rest pose if there is none)."""
    if key is None:
        return model.clips[0] if model.clips else None
    try:
        return model.clip(key)
    except KeyError as e:
        raise ModelError(model.path, e.args[0]) from None
