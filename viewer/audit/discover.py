"""PATH arguments -> the model files to audit: files as given, folders recursively, globs."""

from __future__ import annotations

import glob
from pathlib import Path

from ..errors import UsageError
from ..io import SUFFIXES


def model_files(paths: list[str]) -> list[str]:
    """Every readable-format file under ``paths``, each once, sorted; UsageError for a PATH that
    matches nothing (a typo should not pass as an empty, clean library)."""
    found: dict[str, None] = {}
    for spec in paths:
        pattern = glob.has_magic(spec) and not Path(spec).exists()  # a folder may be named "lib[v2]"
        matches = [Path(p) for p in sorted(glob.glob(spec, recursive=True))] if pattern else [Path(spec)]
        if not any(m.exists() for m in matches):
            raise UsageError(f"{spec}: " + ("matches no file" if pattern else "no such file or folder"))
        for m in matches:
            if m.is_dir():
                for f in sorted(m.rglob("*")):
                    if f.suffix.lower() in SUFFIXES and f.is_file():
                        found[str(f)] = None
            elif m.suffix.lower() in SUFFIXES or not pattern:
                found[str(m)] = None  # a file named outright is audited whatever its suffix (load says why not)
    return sorted(found)
