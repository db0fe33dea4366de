"""Readers: one module per format, each turning a file into the runtime Model.

``load`` is the one entry: it picks the reader by suffix, then checks the result against the
runtime's contract (``model_checks``) whatever the format, so the evaluation and the renderer can
trust every model they get. Any failure is a ModelError: one line naming the file and the problem.
"""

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
    reader = _reader(kind)
    try:
        model = reader(path)
        from .model_checks import check_model

        check_model(model)
    except ModelError:
        raise
    except MemoryError:
        raise ModelError(path, "out of memory while loading") from None
    except RecursionError:
        raise ModelError(path, "nested too deeply to load") from None
    except Exception as e:  # a reader bug on input nobody foresaw: still one line, naming the file
        raise ModelError(path, f"cannot be loaded: the reader failed ({type(e).__name__}: {e})") from None
    return model


def _reader(kind: str):
    if kind == "x":
        from .xfile import load_xfile

        return load_xfile
    from .gltf import load_gltf

    return load_gltf
