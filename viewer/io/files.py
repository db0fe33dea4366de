"""Reading model files and the files they name, safely: size limits, no escaping the folder."""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError

MAX_FILE_BYTES = 2 << 30  # refuse anything larger than 2 GiB up front


def read_file(path: Path, model: Path) -> bytes:
    """The bytes of ``path`` (the model itself or a file it names); ModelError names ``model``."""
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise ModelError(model, f"no such file: {path}") from None
    except OSError as e:
        raise ModelError(model, f"cannot read {path}: {e.strerror}") from None
    if path.is_dir():
        raise ModelError(model, f"{path} is a directory, not a file")
    if size > MAX_FILE_BYTES:
        raise ModelError(model, f"{path.name} is {size} bytes, larger than the {MAX_FILE_BYTES} limit")
    try:
        return path.read_bytes()
    except OSError as e:
        raise ModelError(model, f"cannot read {path}: {e.strerror}") from None


def resolve_inside(model: Path, rel: str, what: str, shown: str | None = None) -> Path:
    """``rel`` resolved against the model's folder; absolute paths and escapes are refused."""
    shown = rel if shown is None else shown
    if "://" in rel or rel.startswith(("/", "\\")) or Path(rel).is_absolute() or (len(rel) > 1 and rel[1] == ":"):
        raise ModelError(model, f"{what} {shown!r} is not a relative path")
    folder = Path(model).resolve().parent
    target = (folder / rel.replace("\\", "/")).resolve()
    if not target.is_relative_to(folder):
        raise ModelError(model, f"{what} {shown!r} points outside the model's folder")
    return target
