"""Property-based fuzzing of the glTF, .x and BVH readers (hypothesis).

Each example mutates a small valid file (bytes flipped, inserted, cut or repeated; a JSON member
replaced by a hostile value; a .x number replaced by one that cannot be a count or index) and
demands the promise: ``load`` returns a model or raises ModelError, and a loaded model poses to
finite matrices and vertices and frames a finite camera. Hypothesis rather than atheris: pure
Python (no instrumented build), structure-aware strategies for JSON and tokens, deterministic
(``derandomize``) so CI is repeatable, and it shrinks a failure to a minimal input.
``VIEWER_FUZZ_EXAMPLES=5000`` runs a longer pass.
"""

import json
import os
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.io.synthetic import two_joint_skin
from tests.io.xwriter import ARM, binary_file, compressed_text, text_file
from viewer.anim.bounds import animated_bounds
from viewer.cli.pose import pose_arrays
from viewer.errors import ModelError
from viewer.io import load

pytestmark = pytest.mark.slow  # 4 x 1000 hypothesis examples

EXAMPLES = int(os.environ.get("VIEWER_FUZZ_EXAMPLES", "1000"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

GLTF_SEED = two_joint_skin()
GLB_BYTES = GLTF_SEED.glb_bytes()
X_SEEDS = {"txt": text_file(ARM), "bin": binary_file(ARM), "tzip": compressed_text(ARM)}
BVH_SEED = b"""HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head
    {
      OFFSET 0 8 1
      CHANNELS 3 Zrotation Yrotation Xrotation
      End Site
      {
        OFFSET 0 4 0
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 90 0 0 0 0 0 0 0 0 0 0
1 91 0 10 20 30 5 5 5 -10 0 10
2 92 1 20 40 60 10 10 10 -20 0 20
"""

HOSTILE_VALUES = st.sampled_from([
    -1, 0, 1, 2, 3, 65535, 2**31, 2**53, 2**64, 1e308, -1e308, 1e-320, 0.5, True, None, "", "a%00b",
    "\ud800", "../../etc/passwd", "data:application/octet-stream;base64,AAAA", [], [1], [0] * 16, {}, {"a": 1},
])
HOSTILE_NUMBERS = st.sampled_from(["-1", "0", "1e300", "4294967296", "65535", "3.5", "-0", "1e999", "nan",
                                   "99999999", "2"])


def check_promise(path) -> None:
    """The reader's promise on one file."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a Python warning during the load would be printed
        try:
            model = load(path)
        except ModelError as e:
            assert "\n" not in str(e)
            return
    clip = model.clips[0] if model.clips else None
    with np.errstate(all="ignore"):
        for t in (0.0, 0.4, 10.0):
            arrays = pose_arrays(model, clip, t)
            for key in ("world", "palette", "node_world", "positions"):
                assert np.all(np.isfinite(arrays[key])), key
        lo, hi = animated_bounds(model, clip, samples=3)
    assert np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))


def _mutate_bytes(data: bytes, ops) -> bytes:
    b = bytearray(data)
    for kind, pos, value, length in ops:
        if not b:
            break
        i = pos % len(b)
        if kind == "flip":
            b[i] ^= value or 1
        elif kind == "set":
            b[i] = value
        elif kind == "insert":
            b[i:i] = bytes([value]) * length
        elif kind == "cut":
            del b[i:i + length]
        elif kind == "repeat":
            b[i:i] = b[i:i + length] * 3
    return bytes(b)


BYTE_OPS = st.lists(st.tuples(st.sampled_from(["flip", "set", "insert", "cut", "repeat"]),
                              st.integers(0, 1 << 20), st.integers(0, 255), st.integers(1, 64)),
                    min_size=1, max_size=6)


def _paths(obj, prefix=()):
    """Every (path, value) in a JSON document."""
    yield prefix, obj
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, prefix + (i,))


def _gltf_doc(tmp="/tmp/viewer-fuzz-seed.gltf") -> dict:
    GLTF_SEED.save_gltf(tmp, embed=True)
    with open(tmp) as f:
        return json.load(f)


GLTF_DOC = _gltf_doc()
GLTF_PATHS = [p for p, _ in _paths(GLTF_DOC) if p and p[-1] != "uri"]


@FUZZ
@given(edits=st.lists(st.tuples(st.sampled_from(GLTF_PATHS), HOSTILE_VALUES), min_size=1, max_size=4))
def test_gltf_json_mutations_keep_the_promise(tmp_path_factory, edits):
    doc = json.loads(json.dumps(GLTF_DOC))
    for path, value in edits:
        target = doc
        try:
            for key in path[:-1]:
                target = target[key]
            target[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue
    p = tmp_path_factory.mktemp("gltf") / "m.gltf"
    p.write_text(json.dumps(doc))
    check_promise(p)


@FUZZ
@given(ops=BYTE_OPS)
def test_glb_byte_mutations_keep_the_promise(tmp_path_factory, ops):
    p = tmp_path_factory.mktemp("glb") / "m.glb"
    p.write_bytes(_mutate_bytes(GLB_BYTES, ops))
    check_promise(p)


X_NUMBER = re.compile(rb"-?\d+(?:\.\d+)?")
X_NUMBER_SPANS = [m.span() for m in X_NUMBER.finditer(X_SEEDS["txt"][16:])]


@FUZZ
@given(picks=st.lists(st.tuples(st.integers(0, len(X_NUMBER_SPANS) - 1), HOSTILE_NUMBERS), min_size=1,
                      max_size=5))
def test_x_number_mutations_keep_the_promise(tmp_path_factory, picks):
    body = bytearray(X_SEEDS["txt"][16:])
    for k, value in sorted(picks, reverse=True):  # right to left, so earlier spans stay valid
        a, b = X_NUMBER_SPANS[k]
        body[a:b] = value.encode()
    p = tmp_path_factory.mktemp("xnum") / "m.x"
    p.write_bytes(X_SEEDS["txt"][:16] + bytes(body))
    check_promise(p)


@FUZZ
@given(seed=st.sampled_from(sorted(X_SEEDS)), ops=BYTE_OPS)
def test_x_byte_mutations_keep_the_promise(tmp_path_factory, seed, ops):
    data = X_SEEDS[seed]
    p = tmp_path_factory.mktemp("xbytes") / "m.x"
    p.write_bytes(data[:16] + _mutate_bytes(data[16:], ops))  # the header stays, so the reader runs
    check_promise(p)


BVH_TOKEN_SPANS = [m.span() for m in re.finditer(rb"[^\s{}]+", BVH_SEED)]
BVH_HOSTILE = st.sampled_from([b"-1", b"0", b"1e308", b"nan", b"inf", b"99999999", b"{", b"}", b"JOINT", b"End",
                               b"CHANNELS", b"Frames:", b"", b"3.5", b"OFFSET", b"MOTION", b"Xrotation"])


@FUZZ
@given(picks=st.lists(st.tuples(st.integers(0, len(BVH_TOKEN_SPANS) - 1), BVH_HOSTILE), min_size=1, max_size=4),
       ops=st.lists(st.tuples(st.sampled_from(["flip", "set", "insert", "cut", "repeat"]), st.integers(0, 1 << 20),
                              st.integers(0, 255), st.integers(1, 64)), max_size=2))
def test_bvh_mutations_keep_the_promise(tmp_path_factory, picks, ops):
    body = bytearray(BVH_SEED)
    for k, value in sorted(picks, reverse=True):
        a, b = BVH_TOKEN_SPANS[k]
        body[a:b] = value
    p = tmp_path_factory.mktemp("bvh") / "m.bvh"
    p.write_bytes(_mutate_bytes(bytes(body), ops) if ops else bytes(body))
    check_promise(p)


def _compressed_seed() -> bytes:
    """The seed glTF with its vertex views meshopt-compressed (the decoder then sees the mutations)."""
    import base64

    import meshopt

    doc = json.loads(json.dumps(GLTF_DOC))
    blob = base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1])
    packed = bytearray()
    for acc in doc["accessors"]:
        view = doc["bufferViews"][acc["bufferView"]]
        if acc["type"] != "VEC4" or "extensions" in view:
            continue
        rows = np.frombuffer(blob, np.uint8, view["byteLength"], view.get("byteOffset", 0)).reshape(acc["count"], -1)
        data = meshopt.encode_gltf_buffer(np.ascontiguousarray(rows), "ATTRIBUTES")
        view["extensions"] = {"EXT_meshopt_compression": {
            "buffer": 1, "byteOffset": len(packed), "byteLength": len(data), "byteStride": rows.shape[1],
            "mode": "ATTRIBUTES", "count": acc["count"]}}
        packed += data + b"\0" * (-len(data) % 4)
    doc["buffers"].append({"byteLength": len(packed), "uri": "data:application/octet-stream;base64,"
                           + base64.b64encode(bytes(packed)).decode()})
    return json.dumps(doc).encode()


COMPRESSED_SEED = _compressed_seed()
B64_SPAN = re.search(rb'base64,([A-Za-z0-9+/=]+)"\}\]', COMPRESSED_SEED).span(1)


@settings(FUZZ, max_examples=max(EXAMPLES // 10, 20))  # each example forks the decoder's child
@given(positions=st.lists(st.integers(0, 1 << 20), min_size=1, max_size=4),
       chars=st.lists(st.sampled_from(b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"), min_size=4,
                      max_size=4))
def test_meshopt_stream_mutations_keep_the_promise(tmp_path_factory, positions, chars):
    body = bytearray(COMPRESSED_SEED)
    a, b = B64_SPAN
    for pos, c in zip(positions, chars, strict=False):
        body[a + pos % (b - a)] = c
    p = tmp_path_factory.mktemp("meshopt") / "m.gltf"
    p.write_bytes(bytes(body))
    check_promise(p)

