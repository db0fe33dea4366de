"""The animation options: defined once in viewer.options (shared with the Python API)."""

from ..options import (
                       AnimationOptions,
                       add_animation_arguments,
                       defaults,
                       engine_for,
                       state_from_args,
                       state_from_options,
)

__all__ = ["AnimationOptions", "add_animation_arguments", "defaults", "engine_for", "state_from_args",
           "state_from_options"]
