"""GLB containers: split into JSON and binary chunks, joined again, and the animations of several
files of one node layout gathered into the first (each clip is baked and written on its own)."""

from __future__ import annotations

import json
import struct

MAGIC, JSON_CHUNK, BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942


def split(glb: bytes) -> tuple[dict, bytes]:
    """The JSON document and the binary chunk of a GLB (ValueError if it is not one)."""
    magic, _version, length = struct.unpack_from("<III", glb, 0)
    if magic != MAGIC or length != len(glb):
        raise ValueError("not a GLB container")
    doc, blob, offset = None, b"", 12
    while offset < length:
        size, kind = struct.unpack_from("<II", glb, offset)
        chunk = glb[offset + 8: offset + 8 + size]
        if kind == JSON_CHUNK:
            doc = json.loads(chunk)
        elif kind == BIN_CHUNK:
            blob = bytes(chunk)
        offset += 8 + size
    if doc is None:
        raise ValueError("GLB without a JSON chunk")
    return doc, blob


def join(doc: dict, blob: bytes) -> bytes:
    """A GLB of the document and binary chunk (each padded to 4 bytes, as the format wants)."""
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    blob = blob + b"\0" * (-len(blob) % 4)
    chunks = struct.pack("<II", len(text), JSON_CHUNK) + text
    if blob:
        chunks += struct.pack("<II", len(blob), BIN_CHUNK) + blob
    return struct.pack("<III", MAGIC, 2, 12 + len(chunks)) + chunks


def merge_animations(base: bytes, others: list[bytes]) -> bytes:
    """``base`` with the animations of ``others`` appended: their samplers' accessors and buffer views
    copied into base's one buffer. Every file must number its nodes alike (the exporter's node i is
    skeleton joint i), so channel targets carry over unchanged."""
    doc, blob = split(base)
    blob = bytearray(blob)
    for other in others:
        odoc, oblob = split(other)
        for anim in odoc.get("animations", []):
            for sampler in anim["samplers"]:
                for key in ("input", "output"):
                    sampler[key] = _copy_accessor(doc, blob, odoc, oblob, sampler[key])
            doc.setdefault("animations", []).append(anim)
    if doc.get("buffers"):
        doc["buffers"][0]["byteLength"] = len(blob)
    return join(doc, bytes(blob))


def _copy_accessor(doc: dict, blob: bytearray, odoc: dict, oblob: bytes, index: int) -> int:
    """Accessor ``index`` of the other document, its bytes appended to ``blob``; its new index."""
    accessor = dict(odoc["accessors"][index])
    view = dict(odoc["bufferViews"][accessor["bufferView"]])
    start = view.get("byteOffset", 0)
    blob.extend(b"\0" * (-len(blob) % 4))
    view["byteOffset"] = len(blob)
    view["buffer"] = 0
    blob.extend(oblob[start: start + view["byteLength"]])
    doc.setdefault("bufferViews", []).append(view)
    accessor["bufferView"] = len(doc["bufferViews"]) - 1
    doc.setdefault("accessors", []).append(accessor)
    return len(doc["accessors"]) - 1
