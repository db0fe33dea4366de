"""The FBX worker's output format (viewer/io/fbx_protocol.py): names, the round trip, and what the
reader refuses."""

import io
import json
import struct

import numpy as np
import pytest

from viewer.io import fbx_protocol as protocol


def encoded(meta, arrays) -> bytes:
    out = io.BytesIO()
    protocol.write(out, meta, arrays)
    return out.getvalue()


def test_names_carry_their_kind_and_unknown_kinds_are_refused():
    assert protocol.kind_of(protocol.name("shape_p", 3, 1)) == "shape_p"
    assert protocol.name("pos", 3) != protocol.name("pos", 4)
    with pytest.raises(KeyError):
        protocol.name("positions", 0)


def test_a_round_trip_keeps_dtypes_and_row_shapes():
    r = np.arange(10.0).reshape(2, 5)
    ibm = np.tile(np.eye(4), (3, 1, 1))
    raw = {protocol.name("keys_r", 0): r.tobytes(), protocol.name("skin_ibm", 2): ibm.tobytes(),
           protocol.name("faces", 0): np.array([[0, 3], [3, 4]], np.uint32).tobytes()}
    meta, arrays = protocol.decode(encoded({"file": {"fps": 30.0}}, raw))
    assert meta == {"file": {"fps": 30.0}}
    np.testing.assert_array_equal(arrays["keys_r:0"], r)
    np.testing.assert_array_equal(arrays["skin_ibm:2"], ibm)
    assert arrays["faces:0"].dtype == np.uint32 and arrays["faces:0"].shape == (2, 2)


def test_the_reader_refuses_what_the_writer_would_not_write():
    good = encoded({}, {protocol.name("pos", 0): np.zeros((2, 3)).tobytes()})
    (size,) = struct.unpack("<Q", good[8:16])
    header = json.loads(good[16:16 + size])

    def with_entry(**change):
        h = json.loads(json.dumps(header))
        h["arrays"]["pos:0"].update(change)
        text = json.dumps(h).encode()
        return good[:8] + struct.pack("<Q", len(text)) + text + good[16 + size:]

    with pytest.raises(ValueError, match="no header"):
        protocol.decode(b"VFBX0001" + good[8:])  # the older format
    with pytest.raises(ValueError, match="outside"):
        protocol.decode(with_entry(nbytes=4800))
    with pytest.raises(ValueError, match="not rows"):
        protocol.decode(with_entry(dtype="q"))
    with pytest.raises(ValueError, match="not rows"):
        protocol.decode(with_entry(nbytes=40))  # 5 doubles: not whole (x, y, z) rows
