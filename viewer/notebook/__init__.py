"""The viewer inside a notebook: ``viewer.show(model_or_path, **pose options)`` returns a ViewerWidget
(anywidget) that plays the character in Jupyter, JupyterLab, VS Code, Colab and marimo.

    import viewer
    w = viewer.show("CesiumMan.glb", skeleton=True)            # the browser plays the baked clips
    w = viewer.show("Xbot.glb", motion="01_01.bvh", driver="python", shake={"amplitude": 0.3})
    w.time = 1.5; w.set_options(shake={"amplitude": 0.6})      # the kernel streams bone palettes
    w.save_html("xbot.html")                                   # a standalone page, offline
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["VIEW_KEYS", "WIDGET_KEYS", "show"]

VIEW_KEYS = ("yaw", "pitch", "distance")  # the first camera, as viewer.render takes it
WIDGET_KEYS = ("driver", "playing", "speed", "skeleton", "ground", "background", "width", "height", "time")


def show(model_or_path, clip: int | str | None = None, *, fps: float = 30.0, rate: float = 30.0,
         size: tuple[int, int] | None = None, **options):
    """A ViewerWidget playing ``model_or_path`` (a path or a viewer.api.Character).

    ``options``: the animation options of ``Character.pose`` (motion=, bone_map=, blend=, layer=, shake=,
    loop=, ...; loop defaults to "loop"); the widget's own: driver="browser" | "python", playing, speed,
    skeleton, ground, background="#rrggbb", size=(w, h), time; the first camera: yaw, pitch, distance
    (as ``viewer.render``). ``fps``: keys per second of the baked clips; ``rate``: frames per second the
    Python-driven mode sends while playing.
    """
    from ..api import Character, load
    from .widget import ViewerWidget

    character = model_or_path if isinstance(model_or_path, Character) else load(Path(model_or_path))
    view = {k: options.pop(k) for k in VIEW_KEYS if k in options}
    traits = {k: options.pop(k) for k in WIDGET_KEYS if k in options}
    if size is not None:
        traits["width"], traits["height"] = int(size[0]), int(size[1])
    clip = None if clip is None else (character.clips[clip].name if isinstance(clip, int) else str(clip))
    return ViewerWidget(character, clip, options, fps=fps, rate=rate, view=view, **traits)
