"""Reading a glTF 2.0 file into its JSON document (pygltflib) and its raw buffers.

Everything that can lie is checked here before anything is allocated: the GLB
header and chunk lengths against the file size, buffer byteLength against the
bytes really there, and every URI against the model's own folder.

The JSON is read into ``JsonObject``s (attribute access with the glTF property
names, None when absent) rather than pygltflib's dataclasses: decoding those
through dataclasses_json costs 0.2 s on CesiumMan, a third of a whole
``viewer shot``. pygltflib stays the writer (viewer.io.gltf_writer).
"""

from __future__ import annotations

import base64
import json
import struct
import urllib.parse
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ModelError
from .budget import Budget
from .files import read_file, resolve_inside

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942


class JsonObject:
    """A JSON object whose members read as attributes; absent members read as None.

    Not a dict subclass, so members such as a sparse accessor's ``values`` never
    collide with dict methods.
    """

    __slots__ = ("_members",)

    def __init__(self, members: dict):
        self._members = members

    def __getattr__(self, name):
        try:
            return object.__getattribute__(self, "_members").get(name)
        except AttributeError:  # during copy/pickle, before _members exists
            raise AttributeError(name) from None

    def get(self, name, default=None):
        return self._members.get(name, default)

    def __contains__(self, name) -> bool:
        return name in self._members

    def __getitem__(self, name):
        return self._members[name]


@dataclass
class Document:
    path: Path
    gltf: JsonObject
    buffers: list[bytes | None]  # None: a buffer with no uri outside a GLB's binary chunk (buffer_data)
    is_glb: bool
    # bufferViews stored compressed (EXT_meshopt_compression), decoded: view index -> bytes
    decoded_views: dict[int, bytes] = field(default_factory=dict)


def read_document(path: str | Path, budget: Budget | None = None) -> Document:
    path = Path(path)
    data = read_file(path, path)
    if budget is not None:
        budget.add_input(len(data))
    is_glb = data[:4] == GLB_MAGIC
    if is_glb:
        text, blob = _split_glb(path, data)
    else:
        if path.suffix.lower() == ".glb":
            raise ModelError(path, "not a GLB file (missing 'glTF' magic)")
        blob = None
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as e:
            raise ModelError(path, f"not UTF-8 JSON text ({e.reason} at byte {e.start})") from None
    gltf = _parse_json(path, text)
    _check_required_extensions(path, gltf)
    buffers = [_load_buffer(path, gltf, i, blob) for i in range(len(gltf.buffers or []))]
    if budget is not None:
        budget.add_input(sum(len(b) for b in buffers if b is not blob and b is not None))
    from .gltf_meshopt import decode_views

    return Document(path=path, gltf=gltf, buffers=buffers, is_glb=is_glb,
                    decoded_views=decode_views(path, gltf, buffers, budget))


def _split_glb(path: Path, data: bytes) -> tuple[str, bytes | None]:
    if len(data) < 20:
        raise ModelError(path, f"truncated GLB: {len(data)} bytes, shorter than a header and one chunk")
    _, version, length = struct.unpack_from("<4sII", data, 0)
    if version != 2:
        raise ModelError(path, f"GLB version {version} is not supported (only glTF 2.0)")
    if length > len(data):
        raise ModelError(path, f"truncated GLB: header says {length} bytes, file has {len(data)}")
    text, blob, offset, n = None, None, 12, 0
    while offset < length:
        if offset + 8 > length:
            raise ModelError(path, f"truncated GLB: chunk {n} header at byte {offset} runs past the end")
        chunk_len, chunk_type = struct.unpack_from("<II", data, offset)
        start = offset + 8
        if start + chunk_len > length:
            raise ModelError(
                path, f"truncated GLB: chunk {n} needs {chunk_len} bytes at {start}, file has {length}"
            )
        chunk = data[start:start + chunk_len]
        if n == 0 and chunk_type != CHUNK_JSON:
            raise ModelError(path, "GLB: the first chunk is not JSON")
        if chunk_type == CHUNK_JSON and text is None:
            try:
                text = chunk.decode("utf-8")
            except UnicodeDecodeError as e:
                raise ModelError(path, f"GLB JSON chunk is not UTF-8 ({e.reason})") from None
        elif chunk_type == CHUNK_BIN and blob is None:
            blob = chunk
        offset = _next_chunk(data, start + chunk_len, length)
        n += 1
    if text is None:
        raise ModelError(path, "GLB has no JSON chunk")
    return text, blob


def _next_chunk(data: bytes, end: int, length: int) -> int:
    """Where the chunk after one ending at ``end`` starts: the next 4-byte boundary, as the spec
    pads, unless only the unpadded offset holds a chunk header (a writer that did not pad the
    JSON), which is then read as it is."""
    aligned = (end + 3) & ~3
    if aligned == end or end + 8 > length:
        return aligned
    known = (CHUNK_JSON, CHUNK_BIN)
    at_aligned = aligned + 8 <= length and struct.unpack_from("<I", data, aligned + 4)[0] in known
    at_end = struct.unpack_from("<I", data, end + 4)[0] in known
    return end if at_end and not at_aligned else aligned


def _parse_json(path: Path, text: str) -> JsonObject:
    try:
        obj = json.loads(text, object_hook=JsonObject, parse_constant=_not_json)
    except ValueError as e:
        if not isinstance(e, json.JSONDecodeError):
            raise ModelError(path, f"invalid JSON: {e}") from None
        raise ModelError(path, f"invalid JSON at line {e.lineno} column {e.colno}: {e.msg}") from None
    except RecursionError:
        raise ModelError(path, "invalid JSON: nested too deeply") from None
    if not isinstance(obj, JsonObject):
        raise ModelError(path, "invalid glTF: the JSON document is not an object")
    from .gltf_schema import validate

    validate(path, obj)
    asset = obj.asset
    version = (asset.version or "") if isinstance(asset, JsonObject) else ""
    if not version.startswith("2"):
        raise ModelError(path, f"glTF asset version {version or '(missing)'} is not supported (only 2.x)")
    return obj


# Extensions the reader honours: quantized attributes are plain accessors to it (any component type,
# normalized or not, the node transform dequantising); meshopt and Draco are decoded at load
# (gltf_meshopt, gltf_draco); texture transforms are applied to the base colour's UVs; KTX2 images
# are transcoded (ktx2); unlit and emissive-strength materials are read by gltf_materials and drawn by the
# PBR look.
SUPPORTED_EXTENSIONS = frozenset({"KHR_mesh_quantization", "EXT_meshopt_compression", "KHR_draco_mesh_compression",
                                  "KHR_texture_transform", "KHR_texture_basisu", "KHR_materials_unlit",
                                  "KHR_materials_emissive_strength"})


def _check_required_extensions(path: Path, gltf: JsonObject) -> None:
    required = gltf.extensionsRequired or []
    if not isinstance(required, list) or not all(isinstance(e, str) for e in required):
        raise ModelError(path, "invalid glTF: extensionsRequired is not an array of strings")
    missing = [e for e in required if e not in SUPPORTED_EXTENSIONS]
    if missing:
        raise ModelError(path, f"requires glTF extension{'s' if len(missing) > 1 else ''} {', '.join(missing)}, "
                               "not supported by this viewer")


def _not_json(name: str):
    raise ValueError(f"{name} is not a JSON number")


def resolve_uri(model: Path, uri: str, what: str) -> Path:
    """A relative URI resolved inside the model's folder; anything escaping it is refused."""
    return resolve_inside(model, urllib.parse.unquote(uri), f"{what} URI", shown=uri)


def read_uri(model: Path, uri: str, what: str) -> bytes:
    """Bytes of a data: URI or of a file next to the model."""
    if uri.startswith("data:"):
        return _data_uri(model, uri, what)
    target = resolve_uri(model, uri, what)
    return read_file(target, model)


def _data_uri(model: Path, uri: str, what: str) -> bytes:
    """RFC 2397: ``data:[<media type>][;base64],<data>``; without ``;base64`` the data are
    percent-encoded octets. glTF allows application/octet-stream, application/gltf-buffer and the
    image media types; the type is not checked (the bytes are)."""
    header, comma, payload = uri[5:].partition(",")
    if not comma:
        raise ModelError(model, f"{what} data URI has no ',' before its data")
    if not header.lower().endswith(";base64"):
        return urllib.parse.unquote_to_bytes(payload)
    try:
        return base64.b64decode(payload, validate=False)
    except ValueError as e:  # binascii.Error, and the ValueError of a str with non-ASCII characters
        raise ModelError(model, f"{what} data URI is not valid base64 ({e})") from None


def buffer_data(model: Path, buffers: list[bytes | None], index: int, what: str) -> bytes:
    """The bytes of buffer ``index`` that ``what`` reads; ModelError where the buffer has none."""
    data = buffers[index]
    if data is None:
        raise ModelError(model, f"{what} reads buffer {index}, which has no uri and the file has no GLB "
                                "binary chunk")
    return data


def _load_buffer(model: Path, gltf: JsonObject, index: int, blob: bytes | None) -> bytes | None:
    buf = gltf.buffers[index]
    length = buf.byteLength
    if not isinstance(length, int) or isinstance(length, bool) or length < 0:
        raise ModelError(model, f"buffer {index} has no valid byteLength ({length!r})")
    from .gltf_meshopt import is_fallback_buffer

    if is_fallback_buffer(buf):  # only the placeholder of meshopt-compressed views: never read
        return b""
    if buf.uri is None:
        if blob is None:  # valid while nothing reads it (an extension's placeholder, an unused buffer)
            return None
        # the chunk may be up to 3 bytes longer than the buffer (its padding); a writer that counted
        # the padding in byteLength but did not write it leaves it up to 3 bytes shorter: zeros
        data = blob if len(blob) >= length or len(blob) + 3 < length else blob + bytes(length - len(blob))
        source = "the GLB binary chunk"
    else:
        data = read_uri(model, buf.uri, f"buffer {index}")
        source = "its data" if buf.uri.startswith("data:") else repr(buf.uri)
    if len(data) < length:
        raise ModelError(model, f"buffer {index} is truncated: byteLength {length}, "
                                f"{source} has {len(data)} bytes")
    return data[:length]
