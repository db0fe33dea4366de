"""EXT_meshopt_compression: bufferViews stored as meshoptimizer streams, decoded once at load.

Each compressed view names its data (buffer, byteOffset, byteLength) and what it decodes to
(count elements of byteStride bytes, a mode and a filter); the view's own buffer is then a
placeholder (``fallback``) that holds no bytes. All the views of a file are decoded in one child
process (``isolated``) by the PyPI ``meshopt`` bindings of meshoptimizer's decoders, the decoded
size charged to the load's budget before anything is allocated.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError
from .budget import Budget
from .gltf_document import buffer_data
from .isolated import run_isolated

EXTENSION = "EXT_meshopt_compression"
MODES = ("ATTRIBUTES", "TRIANGLES", "INDICES")
FILTERS = ("NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL")


def is_fallback_buffer(buffer) -> bool:
    ext = (buffer.extensions or {}).get(EXTENSION) if buffer.extensions is not None else None
    return bool(ext is not None and ext.get("fallback"))


def decode_views(model: Path, gltf, buffers: list[bytes | None], budget: Budget | None) -> dict[int, bytes]:
    """{view index: decoded bytes} for every compressed bufferView of the document."""
    jobs = []
    for vi, view in enumerate(gltf.bufferViews or []):
        ext = view.extensions.get(EXTENSION) if view.extensions is not None else None
        if ext is None:
            continue
        jobs.append((vi, *_job(model, vi, ext, buffers)))
    if not jobs:
        return {}
    total = sum(count * stride for _, _, count, stride, _, _ in jobs)
    if budget is not None:
        budget.charge(total, f"{len(jobs)} meshopt-compressed bufferViews")
    import meshopt  # noqa: F401  imported here, so the child inherits it instead of importing it

    decoded = run_isolated(_decode_all, [j[1:] for j in jobs], model=model, what="meshoptimizer decoder")
    return {vi: data for (vi, *_), data in zip(jobs, decoded, strict=True)}


def _job(model: Path, vi: int, ext, buffers: list[bytes | None]):
    what = f"bufferView {vi} ({EXTENSION})"
    bi, offset, length = ext.buffer, ext.byteOffset or 0, ext.byteLength
    count, stride, mode, filt = ext.count, ext.byteStride, ext.mode, ext.filter or "NONE"
    if not isinstance(bi, int) or not 0 <= bi < len(buffers):
        raise ModelError(model, f"{what} uses buffer {bi!r}, which does not exist")
    for name, v in (("byteOffset", offset), ("byteLength", length), ("count", count), ("byteStride", stride)):
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            raise ModelError(model, f"{what} {name} is {v!r}, expected an integer >= 0")
    data = buffer_data(model, buffers, bi, what)
    if offset + length > len(data):
        raise ModelError(model, f"{what} reads past buffer {bi} (needs {offset + length} bytes, has "
                                f"{len(data)})")
    if mode not in MODES or filt not in FILTERS:
        raise ModelError(model, f"{what} has mode {mode!r} / filter {filt!r}, not a meshopt mode and filter")
    if not 1 <= stride <= 256 or (mode == "ATTRIBUTES" and stride % 4) or \
            (mode != "ATTRIBUTES" and stride not in (2, 4)):
        raise ModelError(model, f"{what} byteStride {stride} is not valid for mode {mode}")
    return bytes(data[offset:offset + length]), count, stride, mode, filt


def _decode_all(jobs) -> list[bytes]:
    import meshopt

    out = []
    for data, count, stride, mode, filt in jobs:
        decoded = meshopt.decode_gltf_buffer(data, count, stride, mode, None if filt == "NONE" else filt)
        out.append(decoded.tobytes())
    return out
