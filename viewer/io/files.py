"""Reading model files and the files they name, safely: regular files only, size limits, no escaping
the model's folder.

A model path or a URI may name anything: a FIFO (an open() that blocks forever), /dev/zero (a read
that never ends), a directory, a path with a NUL byte or a lone surrogate. Every file is opened
non-blocking, checked to be a regular file on the open descriptor (no race with a swapped path),
and read for exactly the size it had, so none of those can hang or grow without bound.
"""

from __future__ import annotations

import os
import stat
from contextlib import contextmanager
from pathlib import Path

from ..errors import ModelError

MAX_FILE_BYTES = 2 << 30  # refuse anything larger than 2 GiB up front
_recorders: list[list[Path]] = []  # open recording_reads() lists


@contextmanager
def recording_reads():
    """Every file read_file is asked for inside the block, in order, found or not (the audit hashes
    what a model references, and a file that was missing counts when it appears)."""
    seen: list[Path] = []
    _recorders.append(seen)
    try:
        yield seen
    finally:
        _recorders.remove(seen)


def read_file(path: Path, model: Path) -> bytes:
    """The bytes of ``path`` (the model itself or a file it names); ModelError names ``model``."""
    shown = _shown(path)
    for seen in _recorders:
        seen.append(Path(path))
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise ModelError(model, f"no such file: {shown}") from None
    except (OSError, ValueError) as e:  # ValueError: an embedded NUL byte
        raise ModelError(model, f"cannot read {shown}: {getattr(e, 'strerror', None) or e}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise ModelError(model, f"{shown} is a directory, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise ModelError(model, f"{shown} is not a regular file (a device, FIFO or socket)")
        size = info.st_size
        if size > MAX_FILE_BYTES:
            raise ModelError(model, f"{Path(path).name} is {size} bytes, larger than the {MAX_FILE_BYTES} limit")
        chunks, left = [], size
        while left > 0:  # exactly the size fstat saw: a file that grows while read is cut there
            chunk = os.read(fd, min(left, 1 << 24))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
        return b"".join(chunks)
    except OSError as e:
        raise ModelError(model, f"cannot read {shown}: {e.strerror or e}") from None
    finally:
        os.close(fd)


def resolve_inside(model: Path, rel: str, what: str, shown: str | None = None) -> Path:
    """``rel`` resolved against the model's folder; absolute paths, escapes and unencodable names are
    refused."""
    shown = rel if shown is None else shown
    if not isinstance(rel, str):
        raise ModelError(model, f"{what} {shown!r} is not a string")
    if "\x00" in rel:
        raise ModelError(model, f"{what} {shown!r} contains a NUL character")
    try:
        os.fsencode(rel)
    except UnicodeError:
        raise ModelError(model, f"{what} {ascii(shown)} is not a valid file name (unencodable characters)") from None
    if "://" in rel or rel.startswith(("/", "\\")) or Path(rel).is_absolute() or (len(rel) > 1 and rel[1] == ":"):
        raise ModelError(model, f"{what} {shown!r} is not a relative path")
    folder = Path(model).resolve().parent
    try:
        target = (folder / rel.replace("\\", "/")).resolve()
    except (OSError, RuntimeError) as e:  # a symlink loop
        raise ModelError(model, f"{what} {shown!r} cannot be resolved ({e})") from None
    if not target.is_relative_to(folder):
        raise ModelError(model, f"{what} {shown!r} points outside the model's folder")
    return target


def find_case_insensitive(folder: Path, rel: str) -> Path | None:
    """``rel`` (``/``-separated) under ``folder``, matching each component without regard to case, as
    Windows tools do; None when some component is missing or is not a folder."""
    current = folder
    for part in [p for p in rel.split("/") if p and p != "."]:
        exact = current / part
        if exact.exists():
            current = exact
            continue
        if not current.is_dir():
            return None
        lower = part.lower()
        try:
            match = next((p for p in current.iterdir() if p.name.lower() == lower), None)
        except OSError:
            return None
        if match is None:
            return None
        current = match
    return current


def _shown(path) -> str:
    return ascii(str(path))[1:-1] if not str(path).isprintable() else str(path)
