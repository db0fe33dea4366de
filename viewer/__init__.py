"""viewer: a skinned-character viewer and its Python API.

    import viewer
    model = viewer.load("CesiumMan.glb")
    pose = model.pose(clip=0, time=0.5, shake={"amplitude": 0.3})
    image = viewer.render(model, pose, size=(640, 480))

The API (viewer.api) loads on first use, so ``import viewer`` stays cheap: no
numba, no GL.
"""

from __future__ import annotations

import importlib
import sys
import types

__all__ = ["audit", "load", "render", "show"]


def load(path, up: str = "auto", units="auto"):
    """Load any supported model file (.glb, .gltf, .x, .fbx, .bvh) as a viewer.api.Character."""
    from .api import load as _load

    return _load(path, up=up, units=units)


def show(model_or_path, clip=None, **options):
    """A notebook widget playing the model (path or Character): orbit, play / pause, scrubber, clip,
    speed, skeleton; the browser plays the baked clips, or ``driver="python"`` streams the engine's
    palettes (see viewer.notebook.show for every option). Needs the ``notebook`` extra (anywidget)."""
    from .notebook import show as _show

    return _show(model_or_path, clip, **options)


class _FunctionAndPackage:
    """A function of the API that shares its name with a subpackage (``viewer.render``,
    ``viewer.audit``): importing the package would otherwise replace the function on the ``viewer``
    module, so the package's modules are reached through this object's attributes instead
    (``viewer.render.renderer``, ``viewer.audit.records``, ...)."""

    package = ""

    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(importlib.import_module(f"{__name__}.{self.package}"), name)

    def __repr__(self) -> str:
        return f"<function viewer.{self.package} (and the viewer.{self.package} package)>"


class _Render(_FunctionAndPackage):
    """``viewer.render(character, pose, size=(640, 480), **options)``: draw a pose headless, a
    (height, width, 3) uint8 image (see viewer.api.render)."""

    package = "render"

    def __call__(self, character, pose, size=(640, 480), **options):
        from .api import render as _render

        return _render(character, pose, size, **options)


class _Audit(_FunctionAndPackage):
    """``viewer.audit(paths, out="out/audit", jobs=None, scheduler=None, thumbnails="still", ...)``:
    audit every model under ``paths`` as ``viewer audit`` does; the viewer.audit.Report (see
    viewer.audit.run.audit for every option)."""

    package = "audit"

    def __call__(self, paths, **options):
        from .audit.run import audit as _audit

        return _audit(paths, **options)


render = _Render()
audit = _Audit()


class _Package(types.ModuleType):
    def __setattr__(self, name, value):
        if name in ("render", "audit") and isinstance(value, types.ModuleType):
            return  # the import system binding the subpackage: keep the function (see _FunctionAndPackage)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
