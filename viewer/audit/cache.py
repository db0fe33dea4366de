"""Results kept between runs, keyed by what decides them: the file (its resolved path and content
hash), the files it asked for (buffers, textures: their hashes, or "absent"), the code that reads
and checks it (a hash of the viewer's sources) and the options.

One JSON file per asset in ``DIR/cache/``, written as soon as the asset is done, so a run stopped
with Ctrl+C keeps everything that finished. Thumbnails live beside the report in ``DIR/thumbs/``,
named by the same key.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

from .asset import ABSENT, file_hash
from .records import AssetRecord

TRANSIENT = {"load.timeout", "load.memory", "load.crash", "load.thumbnail"}  # the machine's answer, not the file's
SOURCES = ("anim", "audit", "io", "playback", "render")  # what a result depends on


def viewer_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("viewer")
    except PackageNotFoundError:
        return "0"


@functools.cache
def code_hash() -> str:
    """A hash of the sources that read, check and draw a model: a changed reader or check makes old
    results stale without anyone remembering to bump a version."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.blake2b(digest_size=8)
    for folder in SOURCES:
        for path in sorted((root / folder).rglob("*.py")):
            h.update(path.relative_to(root).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()


class HashIndex:
    """Content hashes remembered by (size, modification time), as make and rsync judge a file: a
    second run over a large library stats its files instead of reading them all again."""

    def __init__(self, path: Path):
        self.path = path
        try:
            self.known = json.loads(path.read_text())
        except (OSError, ValueError):
            self.known = {}
        self.changed = False

    def hash(self, path: str | Path) -> str:
        """The file's content hash (OSError when it cannot be read)."""
        where = str(Path(path).resolve())
        st = os.stat(where)
        seen = self.known.get(where)
        if seen and seen[:2] == [st.st_size, st.st_mtime_ns]:
            return seen[2]
        digest = file_hash(where)
        self.known[where] = [st.st_size, st.st_mtime_ns, digest]
        self.changed = True
        return digest

    def ref(self, path: str | Path) -> str:
        try:
            return self.hash(path)
        except OSError:
            return ABSENT

    def save(self) -> None:
        if self.changed:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            _atomic_write(self.path, json.dumps(self.known))
            self.changed = False


class ResultCache:
    def __init__(self, out: Path, options: dict):
        self.folder = Path(out) / "cache"
        self.thumbs = Path(out) / "thumbs"
        self.hashes = HashIndex(self.folder / "hashes" / "index.json")  # beside, not among, the entries
        self.options_key = json.dumps({"options": options, "viewer": viewer_version(), "code": code_hash()},
                                      sort_keys=True)

    def key(self, path: str, content: str) -> str:
        """The entry's name: content, where it is (its references resolve from there), the code and options."""
        where = str(Path(path).resolve())
        return hashlib.blake2b(f"{where}\n{content}\n{self.options_key}".encode(), digest_size=16).hexdigest()

    def empty(self) -> bool:
        return not self.folder.is_dir() or not any(self.folder.glob("*.json"))

    def lookup(self, path: str) -> AssetRecord | None:
        """The cached record for ``path`` if it and every file it asked for are as they were."""
        try:
            entry = json.loads((self.folder / f"{self.key(path, self.hashes.hash(path))}.json").read_text())
        except (OSError, ValueError):
            return None
        if any(self.hashes.ref(ref) != digest for ref, digest in entry["refs"].items()):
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
        key = self.key(record.path, record.hash) if record.hash else None
        record.thumbnails = self._write_images(key, result.get("images") or {})
        if key and not TRANSIENT & {f.code for f in record.findings}:
            self.folder.mkdir(parents=True, exist_ok=True)
            _atomic_write(self.folder / f"{key}.json", json.dumps({"refs": result.get("refs", {}),
                                                                   "record": record.to_dict()}))
        return record

    def _write_images(self, key: str | None, images: dict) -> dict:
        out = {}
        if not images or key is None:
            return out
        self.thumbs.mkdir(parents=True, exist_ok=True)
        if images.get("still"):
            out["still"] = self._put(f"{key}-still.png", images["still"])
        clips = images.get("clips") or {}
        if clips:
            out["clips"] = {name: self._put(f"{key}-clip{k}.gif", data)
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
