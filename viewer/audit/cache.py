"""Results kept between runs, keyed by what decides them: the file's content hash, the hashes of the
files it references (buffers, textures), the viewer's and the checks' version, and the options.

One JSON file per asset in ``DIR/cache/``, written as soon as the asset is done, so a run stopped
with Ctrl+C keeps everything that finished. Thumbnails live beside the report in ``DIR/thumbs/``,
named by content hash, so they are shared by identical files.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from .asset import file_hash
from .records import AssetRecord

CHECKS_VERSION = 1  # bump when a check's rule or threshold changes: old results are then stale
TRANSIENT = {"load.timeout", "load.memory", "load.crash"}  # a busy machine's answer, not the file's


def viewer_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("viewer")
    except PackageNotFoundError:
        return "0"


class ResultCache:
    def __init__(self, out: Path, options: dict):
        self.folder = Path(out) / "cache"
        self.thumbs = Path(out) / "thumbs"
        self.options_key = json.dumps({"options": options, "viewer": viewer_version(), "checks": CHECKS_VERSION},
                                      sort_keys=True)

    def _entry(self, content: str) -> Path:
        key = hashlib.blake2b(f"{content}\n{self.options_key}".encode(), digest_size=16).hexdigest()
        return self.folder / f"{key}.json"

    def lookup(self, path: str) -> AssetRecord | None:
        """The cached record for ``path`` if its content and every file it references are unchanged."""
        try:
            entry = json.loads(self._entry(file_hash(path)).read_text())
        except (OSError, ValueError):
            return None
        for ref, digest in entry["refs"].items():
            try:
                if file_hash(ref) != digest:
                    return None
            except OSError:
                return None
        record = AssetRecord.from_dict(entry["record"])
        shown = [record.thumbnails.get("still"), *record.thumbnails.get("clips", {}).values()]
        if not all((self.thumbs.parent / p).is_file() for p in shown if p):
            return None
        record.path, record.cached = path, True
        return record

    def store(self, result: dict) -> AssetRecord:
        """Write the worker's result (thumbnails to thumbs/, the record to cache/); the record."""
        record = AssetRecord.from_dict(result["record"])
        record.thumbnails = self._write_images(record.hash, result.get("images") or {})
        if record.hash and not TRANSIENT & {f.code for f in record.findings}:
            self.folder.mkdir(parents=True, exist_ok=True)
            _atomic_write(self._entry(record.hash), json.dumps({"refs": result.get("refs", {}),
                                                                "record": record.to_dict()}))
        return record

    def _write_images(self, digest: str, images: dict) -> dict:
        out = {}
        if not images:
            return out
        self.thumbs.mkdir(parents=True, exist_ok=True)
        if images.get("still"):
            out["still"] = self._put(f"{digest}-still.png", images["still"])
        clips = images.get("clips") or {}
        if clips:
            out["clips"] = {name: self._put(f"{digest}-clip{k}.gif", data)
                            for k, (name, data) in enumerate(clips.items())}
        return out

    def _put(self, name: str, data: bytes) -> str:
        _atomic_write(self.thumbs / name, data)
        return f"thumbs/{name}"


def _atomic_write(path: Path, data: str | bytes) -> None:
    """Write through a temporary name, so an interrupted write never leaves half a file."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data.encode() if isinstance(data, str) else data)
    os.replace(tmp, path)
