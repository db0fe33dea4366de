"""The audit of one file, as a worker runs it: load, every check, figures, thumbnails.

Returns plain data (a dict for AssetRecord plus the thumbnails' bytes and the referenced files'
hashes), so that it crosses a pipe or a Dask connection unchanged.
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

from ..errors import ModelError
from .check_keys import check_keys
from .check_motion import measure_clip
from .check_skeleton import check_skeleton
from .check_skin import check_skin
from .classify import error_code, warning_findings
from .figures import check_materials, figures
from .records import AssetRecord, Finding


def content_hash(data: bytes) -> str:
    return hashlib.blake2b(data, digest_size=16).hexdigest()


ABSENT = "absent"  # the hash of a referenced file that is not there


def ref_hash(path: str | Path) -> str:
    """A referenced file's content hash, or ABSENT (adding the missing file is how users fix it)."""
    try:
        return file_hash(path)
    except OSError:
        return ABSENT


def file_hash(path: str | Path) -> str:
    """The content hash of a file, streamed (a library's files may be large)."""
    h = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def audit_asset(path: str, thumbnails: str = "still") -> dict:
    """{"record": AssetRecord as a dict, "refs": {path: hash}, "images": {"still": png, "clips": {...}}}."""
    from ..api import Character
    from ..io import load
    from ..io.files import recording_reads

    t0 = time.perf_counter()
    record = AssetRecord(path=path, format=Path(path).suffix.lower().lstrip("."))
    refs: dict[str, str] = {}
    try:
        record.hash = file_hash(path)
    except OSError as e:
        record.status = "failed"
        record.findings.append(Finding.of("load.error", f"{Path(path).name}: cannot read ({e.strerror or e})"))
        return _result(record, refs, {}, t0)
    try:
        with recording_reads() as seen:
            model = load(path)
    except ModelError as e:
        record.status = "failed"
        record.findings.append(Finding.of(error_code(str(e), path), str(e)))
        return _result(record, _refs(seen, path), {}, t0)
    refs = _refs(seen, path)
    record.format = model.format
    images = {}
    if model.skeleton.joint_count == 0:  # a valid document without nodes: described, nothing to check
        record.figures = figures(model)
        record.findings = warning_findings(model.warnings) + [
            Finding.of("load.nothing", f"{Path(path).name}: the document has no nodes: nothing to draw or play")]
        return _result(record, refs, images, t0)
    _check(model, record)
    if thumbnails != "none":
        images = _thumbnails(Character(model), thumbnails, record)
    return _result(record, refs, images, t0)


def _refs(seen, path: str) -> dict[str, str]:
    """{file the load asked for: its hash or ABSENT}, the model's own file left out."""
    own = Path(path).resolve()
    return {str(p): ref_hash(p) for p in dict.fromkeys(seen) if Path(p).resolve() != own}


def _thumbnails(character, mode: str, record: AssetRecord) -> dict:
    """The drawings, or none and a load.thumbnail finding: the checks stand without them (no GL on
    a cluster node, a model the renderer refuses)."""
    from .thumbnails import render_thumbnails

    try:
        return render_thumbnails(character, mode)
    except Exception as e:  # a missing EGL is a RuntimeError from the context, not a model's fault
        record.findings.append(Finding.of("load.thumbnail", f"{Path(record.path).name}: not drawn ({e})"))
        return {}


def _check(model, record: AssetRecord) -> None:
    from .facts import gather

    facts = gather(model)
    record.figures = figures(model)
    record.figures["height"] = facts.height
    found = warning_findings(model.warnings) + check_skin(model) + check_skeleton(model, facts)
    found += check_materials(model)
    for clip in model.clips:
        found += check_keys(model, clip)
        stats, clip_findings = measure_clip(model, clip, facts)
        stats["keys"] = int(sum(len(t.times) for t in (*clip.tracks, *clip.morph_tracks)))
        stats["channels"] = clip.channel_count
        record.clips.append(stats)
        found += clip_findings
    record.findings = found


def _result(record: AssetRecord, refs: dict, images: dict, t0: float) -> dict:
    record.seconds = time.perf_counter() - t0
    return {"record": record.to_dict(), "refs": refs, "images": images}
