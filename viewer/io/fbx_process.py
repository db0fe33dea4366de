"""The FBX worker process from the parent's side: start it on one file, bound its time, and turn
a crash, a time-out or an error into one ModelError line; its output decoded (fbx_protocol)."""

from __future__ import annotations

import os
import struct
import subprocess
import sys
from pathlib import Path

from ..errors import ModelError
from .fbx_protocol import decode
from .files import MAX_FILE_BYTES

TIMEOUT_S = 60.0  # for the parse of any file, plus TIMEOUT_S_PER_MB per megabyte of it
TIMEOUT_S_PER_MB = 1.0


def parse_in_worker(path: Path, max_keys: int | None = None) -> dict:
    """Run the ufbx parse in a child process: {"meta": dict, "arrays": {name: array}}.

    ``max_keys``: how many keys the worker may add between the curves' own (None: its default)."""
    path = Path(path)
    timeout = TIMEOUT_S + TIMEOUT_S_PER_MB * check_file(path) / 1e6
    package_root = str(Path(__file__).resolve().parents[2])  # so the child imports this very package
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [package_root, os.environ.get("PYTHONPATH")])))
    cap = [] if max_keys is None else [str(max(int(max_keys), 0))]
    try:
        proc = subprocess.run([sys.executable, "-m", "viewer.io.fbx_worker", str(path.resolve()), *cap],
                              capture_output=True, timeout=timeout, env=env, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise ModelError(path, f"the FBX parser took longer than {timeout:.0f} s; stopped") from None
    except OSError as e:
        raise ModelError(path, f"cannot start the FBX parser ({e.strerror or e})") from None
    if proc.returncode < 0:
        raise ModelError(path, f"the FBX library crashed reading the file (signal {-proc.returncode}); "
                               "the file is probably damaged")
    if proc.returncode != 0:
        lines = proc.stderr.decode("utf-8", "replace").strip().splitlines()
        raise ModelError(path, f"cannot read FBX: {_reason(lines[-1] if lines else 'unknown error')}")
    try:
        meta, arrays = decode(proc.stdout)
    except (ValueError, KeyError, TypeError, struct.error) as e:
        raise ModelError(path, f"the FBX parser returned unreadable data ({e})") from None
    return {"meta": meta, "arrays": arrays}


def check_file(path: Path) -> int:
    """The file's size, once it is known to be a readable, non-empty file within the limit."""
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise ModelError(path, f"no such file: {path}") from None
    except OSError as e:
        raise ModelError(path, f"cannot read {path}: {e.strerror}") from None
    if path.is_dir():
        raise ModelError(path, f"{path} is a directory, not a file")
    if size > MAX_FILE_BYTES:
        raise ModelError(path, f"{path.name} is {size} bytes, larger than the {MAX_FILE_BYTES} limit")
    if size == 0:
        raise ModelError(path, "the file is empty")
    return size


def _reason(line: str) -> str:
    """ufbx's error names as words: 'TruncatedFileError: Truncated file' -> 'truncated file'."""
    _, _, text = line.partition(": ")
    return (text or line).strip().rstrip(".")[:200]
