"""Helpers the commands share: loading a model and resolving --clip against it."""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError


def load_model(path: str, report_warnings: bool = True):
    """The model at ``path``; its load warnings go to stderr as ``warning: FILE: ...`` lines."""
    import sys

    from ..io import load

    model = load(Path(path))
    if report_warnings:
        for w in model.warnings:
            print(f"warning: {model.path.name}: {w}", file=sys.stderr)
    return model


def resolve_clip(model, key):
    """The clip for ``--clip`` (default: the first clip, or the rest pose if there is none)."""
    if key is None:
        return model.clips[0] if model.clips else None
    try:
        return model.clip(key)
    except KeyError as e:
        raise ModelError(model.path, e.args[0]) from None
