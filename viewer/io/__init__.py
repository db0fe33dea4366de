"""Readers: one module per format, each turning a file into the runtime Model.

``load`` is the one entry: it picks the reader by suffix, checks the result against the runtime's
contract (``model_checks``) whatever the format, so the evaluation and the renderer can trust
every model they get, and turns it Y up (``up_axis``). Any failure is a ModelError: one line
naming the file and the problem.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError

SUFFIXES = {".gltf": "gltf", ".glb": "gltf", ".x": "x", ".fbx": "fbx", ".bvh": "bvh"}


def load(path: str | Path, up: str = "auto", units: str | float | None = "auto"):
    """Load any supported model file, turned Y up (see up_axis); raises ModelError with a one-line message.

    ``units`` applies to formats without a unit of their own (BVH); ``up`` is auto|y|z|x.
    """
    path = Path(path)
    kind = SUFFIXES.get(path.suffix.lower())
    if kind is None:
        if not path.exists():
            raise ModelError(path, f"no such file: {path}")
        known = ", ".join(sorted(SUFFIXES))
        raise ModelError(path, f"unsupported file type {path.suffix or '(none)'!r} (known: {known})")
    try:
        model = _read(kind, path, units)
        from .model_checks import check_model
        from .up_axis import apply_up

        check_model(model)
        return apply_up(model, up)
    except ModelError:
        raise
    except MemoryError:
        raise ModelError(path, "out of memory while loading") from None
    except RecursionError:
        raise ModelError(path, "nested too deeply to load") from None
    except ValueError as e:  # apply_up's refusals, and any reader ValueError that slipped through
        raise ModelError(path, str(e)) from None
    except Exception as e:  # a reader bug on input nobody foresaw: still one line, naming the file
        raise ModelError(path, f"cannot be loaded: the reader failed ({type(e).__name__}: {e})") from None


def _read(kind: str, path: Path, units):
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
