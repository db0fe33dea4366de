"""Helpers the commands share: loading a model and resolving --clip against it."""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError


def add_load_arguments(p):
    """--up and --units: how a model is turned and scaled as it loads (every command and the window)."""
    p.add_argument("--up", default="auto", choices=["auto", "y", "z", "x"],
                   help="the model's up axis (auto: the file's axis metadata, else a rest-pose guess)")
    p.add_argument("--units", default="auto", metavar="auto|m|cm|mm|in|cmu|FACTOR",
                   help="BVH: the file's unit (auto: guessed from the skeleton's height)")


def load_options(args) -> dict:
    return {"up": getattr(args, "up", "auto"), "units": getattr(args, "units", "auto")}


def load_model(path: str, args=None, report_warnings: bool = True, showable: bool = True):
    """The model at ``path``; its load warnings go to stderr as ``warning: FILE: ...`` lines.
    ``showable``: refuse a model with nothing to pose or draw (no nodes), as every command but
    ``info`` must."""
    import warnings

    from ..api import check_showable
    from ..io import load

    model = load(Path(path), **load_options(args))
    if showable:
        check_showable(model)
    if report_warnings:  # printed by cli.main as `warning:` lines once the command has succeeded
        for w in model.warnings:
            warnings.warn(f"{model.path.name}: {w}", LoadWarning, stacklevel=2)
    if args is not None and getattr(args, "motion", None):  # --motion: a retargeted clip, the default --clip
        from ..api import attach_motion

        name = attach_motion(model, args.motion, getattr(args, "bone_map", None))
        if getattr(args, "clip", None) is None:
            args.clip = name
    return model


class LoadWarning(UserWarning):
    """A model's load warning on its way to the terminal."""


def resolve_clip(model, key):
    """The clip for ``--clip`` (default: the first clip, or the rest pose if there is none)."""
    if key is None:
        return model.clips[0] if model.clips else None
    try:
        return model.clip(key)
    except KeyError as e:
        raise ModelError(model.path, e.args[0]) from None
