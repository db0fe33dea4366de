"""The FBX worker's output, defined once for the writer (the child) and the reader (the parent).

The child prints MAGIC, the header's length (8 bytes little-endian), a JSON header (``meta`` and
a directory of arrays: name, dtype, shape, byte range) and then the arrays' raw bytes. An array's
name is its kind and the indices of what it belongs to (``name("pos", 3)``: mesh 3's positions;
``name("shape_p", 3, 1)``: its blend shape 1's offsets); KINDS gives each kind's dtype and row
shape, which the writer uses and the reader checks. No numpy at import: the worker imports this.
"""

from __future__ import annotations

import json
import struct

MAGIC = b"VFBX0002"

# kind -> (struct type, shape of one row)
KINDS: dict[str, tuple[str, tuple[int, ...]]] = {
    "node_t": ("d", (3,)), "node_r": ("d", (4,)), "node_s": ("d", (3,)),  # every node's local TRS
    "faces": ("I", (2,)), "face_mat": ("q", ()),  # per mesh: (first corner, corners) and material slot
    "pos": ("d", (3,)), "nrm": ("d", (3,)), "uv": ("d", (2,)), "col": ("d", (4,)),  # attribute values
    "pos_idx": ("q", ()), "nrm_idx": ("q", ()), "uv_idx": ("q", ()), "col_idx": ("q", ()),  # per corner
    "skin_v": ("q", ()), "skin_w": ("d", ()), "skin_c": ("q", ()),  # (vertex, weight, cluster) triples
    "skin_ibm": ("d", (4, 4)),  # per cluster: the geometry-to-bone matrix
    "shape_v": ("q", ()), "shape_p": ("d", (3,)), "shape_n": ("d", (3,)),  # per blend shape: sparse offsets
    # per clip, rows (time, value) in runs: T / R / S per node, weights (0..1) per blend channel, with
    # each run's target (node, blend channel element id) and length
    **{f"keys_{path}": ("d", (1 + width,)) for path, width in (("t", 3), ("r", 4), ("s", 3), ("w", 1))},
    # or T / R / S as cubic rows (time, in slope, value, out slope), slopes per second
    **{f"cubic_{path}": ("d", (1 + 3 * width,)) for path, width in (("t", 3), ("r", 4), ("s", 3))},
    **{f"{what}_{path}": ("q", ()) for what in ("targets", "counts") for path in ("t", "r", "s", "w")},
    "key_times": ("d", ()),  # per clip: the curves' own key times (sorted, distinct)
    "texture": ("B", ()),  # an embedded texture's bytes
}
MESH_ATTRIBUTES = {"pos": 3, "nrm": 3, "uv": 2, "col": 4}
TRS = ("t", "r", "s")


def name(kind: str, *index: int) -> str:
    if kind not in KINDS:
        raise KeyError(f"no FBX worker array kind {kind!r}")
    return ":".join([kind, *map(str, index)])


def kind_of(array_name: str) -> str:
    return array_name.split(":", 1)[0]


def write(stream, meta: dict, arrays: dict[str, bytes]) -> None:
    """MAGIC, header length, the JSON header, then each array's bytes (``arrays``: name -> raw)."""
    directory, offset = {}, 0
    for key, raw in arrays.items():
        dtype, tail = KINDS[kind_of(key)]
        per = struct.calcsize(dtype)
        for w in tail:
            per *= w
        directory[key] = {"dtype": dtype, "shape": [len(raw) // per, *tail], "offset": offset, "nbytes": len(raw)}
        offset += len(raw)
    header = json.dumps({"meta": meta, "arrays": directory}).encode()
    stream.write(MAGIC + struct.pack("<Q", len(header)) + header)
    for raw in arrays.values():
        stream.write(raw)
    stream.flush()


def decode(out: bytes) -> tuple[dict, dict]:
    """The worker's output as (meta, arrays): views into ``out``, each of its kind's dtype and row
    shape. ValueError / KeyError / TypeError on anything else."""
    import numpy as np

    dtypes = {"d": np.float64, "q": np.int64, "I": np.uint32, "B": np.uint8}
    if out[:8] != MAGIC:
        raise ValueError("no header")
    (size,) = struct.unpack("<Q", out[8:16])
    header = json.loads(out[16:16 + size])
    body = memoryview(out)[16 + size:]
    arrays = {}
    for key, a in header["arrays"].items():
        dtype, tail = KINDS[kind_of(key)]
        start, nbytes = int(a["offset"]), int(a["nbytes"])
        if start < 0 or start + nbytes > len(body):
            raise ValueError(f"array {key} lies outside the output")
        row = struct.calcsize(dtype) * int(np.prod(tail, dtype=np.int64))
        if a["dtype"] != dtype or nbytes % row:
            raise ValueError(f"array {key} is not rows of {tail} {dtype}")
        arrays[key] = np.frombuffer(body[start:start + nbytes], dtypes[dtype]).reshape([-1, *tail])
    return header["meta"], arrays
