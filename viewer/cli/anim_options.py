"""The animation options: defined once in viewer.options (shared with the Python API)."""

from ..options import add_animation_arguments, defaults, engine_for, state_from_args

__all__ = ["add_animation_arguments", "defaults", "engine_for", "state_from_args"]
