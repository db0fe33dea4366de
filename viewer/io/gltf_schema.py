"""The shape of every glTF property the reader reads, checked in one place before anything is built.

The JSON may hold anything where the spec says "integer" or "string": a list for a node name, a
number for a URI, ``true`` for an index, 1e400 for a translation. One walk over the document checks
the type of each property the reader uses, that every index names an existing object, and that
every number is finite, so the builders can trust what they read. Members the reader does not use
(extensions, extras, unknown properties) are not looked at, as the spec asks.
"""

from __future__ import annotations

import math

from ..errors import ModelError
from .gltf_document import JsonObject

MAX_INT = 1 << 53  # larger "integers" are not exact in the JSON numbers glTF tools write


class Ref:
    """An index into a top-level array (``nodes``, ``accessors``, ...)."""

    def __init__(self, collection: str):
        self.collection = collection


class Vec:
    """A list of finite numbers, of one length or any."""

    def __init__(self, length: int | None = None):
        self.length = length


class ListOf:
    def __init__(self, item):
        self.item = item


class MapOf:
    """An object with free member names (``attributes``, morph targets) and values of one type."""

    def __init__(self, value):
        self.value = value


INT, STR, BOOL, NUM = "integer", "string", "boolean", "number"

TEXTURE_TRANSFORM = {"offset": Vec(2), "rotation": NUM, "scale": Vec(2), "texCoord": INT}
TEXTURE_INFO = {"index": Ref("textures"), "texCoord": INT,
                "extensions": {"KHR_texture_transform": TEXTURE_TRANSFORM}}
SCHEMA = {
    "asset": {"version": STR},
    "extensionsUsed": ListOf(STR),
    "extensionsRequired": ListOf(STR),
    "scene": Ref("scenes"),
    "scenes": ListOf({"name": STR, "nodes": ListOf(Ref("nodes"))}),
    "nodes": ListOf({
        "name": STR, "children": ListOf(Ref("nodes")), "mesh": Ref("meshes"), "skin": Ref("skins"),
        "matrix": Vec(16), "translation": Vec(3), "rotation": Vec(4), "scale": Vec(3), "weights": Vec(),
    }),
    "meshes": ListOf({
        "name": STR, "weights": Vec(),
        "primitives": ListOf({"attributes": MapOf(Ref("accessors")), "indices": Ref("accessors"),
                              "material": Ref("materials"), "mode": INT,
                              "targets": ListOf(MapOf(Ref("accessors"))),
                              "extensions": {"KHR_draco_mesh_compression": {
                                  "bufferView": Ref("bufferViews"), "attributes": MapOf(INT)}}}),
    }),
    "accessors": ListOf({
        "bufferView": Ref("bufferViews"), "byteOffset": INT, "componentType": INT, "normalized": BOOL,
        "count": INT, "type": STR,
        "sparse": {"count": INT,
                   "indices": {"bufferView": Ref("bufferViews"), "byteOffset": INT, "componentType": INT},
                   "values": {"bufferView": Ref("bufferViews"), "byteOffset": INT}},
    }),
    "bufferViews": ListOf({
        "buffer": Ref("buffers"), "byteOffset": INT, "byteLength": INT, "byteStride": INT,
        "extensions": {"EXT_meshopt_compression": {
            "buffer": Ref("buffers"), "byteOffset": INT, "byteLength": INT, "byteStride": INT, "count": INT,
            "mode": STR, "filter": STR}},
    }),
    "buffers": ListOf({"uri": STR, "byteLength": INT,
                       "extensions": {"EXT_meshopt_compression": {"fallback": BOOL}}}),
    "skins": ListOf({"name": STR, "joints": ListOf(Ref("nodes")), "inverseBindMatrices": Ref("accessors"),
                     "skeleton": Ref("nodes")}),
    "animations": ListOf({
        "name": STR,
        "channels": ListOf({"sampler": INT, "target": {"node": Ref("nodes"), "path": STR}}),
        "samplers": ListOf({"input": Ref("accessors"), "output": Ref("accessors"), "interpolation": STR}),
    }),
    "materials": ListOf({
        "name": STR, "doubleSided": BOOL,
        "pbrMetallicRoughness": {"baseColorFactor": Vec(4), "baseColorTexture": TEXTURE_INFO,
                                 "metallicRoughnessTexture": TEXTURE_INFO},
        "normalTexture": TEXTURE_INFO, "occlusionTexture": TEXTURE_INFO, "emissiveTexture": TEXTURE_INFO,
        "extensions": {"KHR_materials_unlit": {}, "KHR_materials_emissive_strength": {"emissiveStrength": NUM}},
    }),
    "textures": ListOf({"source": Ref("images"),
                        "extensions": {"KHR_texture_basisu": {"source": Ref("images")}}}),
    "images": ListOf({"uri": STR, "bufferView": Ref("bufferViews"), "mimeType": STR}),
}


def validate(path, gltf: JsonObject) -> None:
    """Raise ModelError naming the first property of the wrong type, a dangling index or a bad number."""
    sizes = {k: len(v) for k in ("scenes", "nodes", "meshes", "accessors", "bufferViews", "buffers", "skins",
                                 "animations", "materials", "textures", "images")
             if isinstance(v := gltf.get(k), list)}
    _Walker(path, sizes).object(gltf, SCHEMA, "")


class _Walker:
    """Checks each value against its spec and returns it normalised: an integer written as a
    float (``2.0``: JSON has one number type, and some writers print every number so) becomes the
    int the builders index with, written back into the document."""

    def __init__(self, path, sizes: dict[str, int]):
        self.path, self.sizes = path, sizes

    def fail(self, where: str, problem: str):
        raise ModelError(self.path, f"invalid glTF: {where or 'the document'} {problem}")

    def value(self, v, spec, where: str):
        if isinstance(spec, dict):
            self.object(v, spec, where)
        elif isinstance(spec, ListOf):
            if not isinstance(v, list):
                self.fail(where, f"is {_kind(v)}, expected an array")
            for i, item in enumerate(v):
                v[i] = self.value(item, spec.item, f"{where}[{i}]")
        elif isinstance(spec, MapOf):
            if not isinstance(v, JsonObject):
                self.fail(where, f"is {_kind(v)}, expected an object")
            for key in v._members:
                v._members[key] = self.value(v[key], spec.value, f"{where}.{key}")
        elif isinstance(spec, Ref):
            v = self.integer(v, where)
            size = self.sizes.get(spec.collection, 0)
            if v >= size:
                self.fail(where, f"is {v}, but there are {size} {spec.collection}")
        elif isinstance(spec, Vec):
            self.vector(v, spec, where)
        else:
            return self.scalar(v, spec, where)
        return v

    def object(self, v, spec: dict, where: str) -> None:
        if not isinstance(v, JsonObject):
            self.fail(where, f"is {_kind(v)}, expected an object")
        for key, sub in spec.items():
            if key in v:
                v._members[key] = self.value(v[key], sub, f"{where}.{key}" if where else key)

    def vector(self, v, spec: Vec, where: str) -> None:
        if not isinstance(v, list) or not all(_is_number(x) for x in v):
            self.fail(where, f"is {_kind(v)}, expected an array of numbers")
        if spec.length is not None and len(v) != spec.length:
            self.fail(where, f"has {len(v)} numbers, expected {spec.length}")
        if not all(math.isfinite(x) for x in v):
            self.fail(where, "holds a NaN or infinite number")

    def integer(self, v, where: str) -> int:
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail(where, f"is {_kind(v)}, expected an integer")
        if not 0 <= v < MAX_INT:
            self.fail(where, f"is {v}, expected an integer from 0 to 2^53")
        return v

    def scalar(self, v, spec: str, where: str):
        if spec == INT:
            return self.integer(v, where)
        if spec == STR and not isinstance(v, str):
            self.fail(where, f"is {_kind(v)}, expected a string")
        elif spec == BOOL and not isinstance(v, bool):
            self.fail(where, f"is {_kind(v)}, expected true or false")
        elif spec == NUM and not (_is_number(v) and math.isfinite(v)):
            self.fail(where, f"is {_kind(v)}, expected a finite number")
        return v


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _kind(v) -> str:
    if isinstance(v, JsonObject):
        return "an object"
    if isinstance(v, list):
        return "an array"
    if isinstance(v, str):
        return f"the string {v[:30]!r}"
    if v is None:
        return "null"
    return repr(v)[:30]
