"""glTF accessors decoded to numpy: byteOffset, byteStride, every component type,
``normalized``, matrix column padding and sparse substitution, each bound checked
before a byte is read.
"""

from __future__ import annotations

import numpy as np

from ..errors import ModelError
from .budget import Budget
from .gltf_document import Document, buffer_data

COMPONENT_DTYPES = {
    5120: np.dtype(np.int8),
    5121: np.dtype(np.uint8),
    5122: np.dtype("<i2"),
    5123: np.dtype("<u2"),
    5125: np.dtype("<u4"),
    5126: np.dtype("<f4"),
}
TYPE_SHAPES = {"SCALAR": (1,), "VEC2": (2,), "VEC3": (3,), "VEC4": (4,),
               "MAT2": (2, 2), "MAT3": (3, 3), "MAT4": (4, 4)}


def _int(value, what: str, model, minimum: int = 0) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise ModelError(model, f"{what} is {value!r}, expected an integer >= {minimum}")
    return value


class AccessorReader:
    """Decodes accessors of one document, caching each result (read-only arrays)."""

    def __init__(self, doc: Document, budget: Budget | None = None):
        self.doc = doc
        self.path = doc.path
        self.budget = budget if budget is not None else Budget(doc.path)
        self._cache: dict[tuple[int, bool], np.ndarray] = {}
        # Accessors whose data comes from elsewhere (KHR_draco_mesh_compression): index -> raw elements
        self._substitutes: dict[int, np.ndarray] = {}

    def substitute(self, index: int, data: np.ndarray) -> None:
        """Decoded data for an accessor that has none in the file: it must match the accessor's count and
        type, and is then read (normalized, checked) as if it had been there."""
        acc = self.doc.gltf.accessors[index]
        dtype, shape = COMPONENT_DTYPES.get(acc.componentType), TYPE_SHAPES.get(acc.type)
        if dtype is None or shape is None or len(shape) != 1:
            raise ModelError(self.path, f"accessor {index}: type {acc.type!r} / componentType {acc.componentType!r} "
                                        "cannot hold decoded Draco data")
        data = np.asarray(data).reshape(len(data), -1)
        if data.shape != (acc.count, shape[0]):
            raise ModelError(self.path, f"accessor {index}: the decoded data has shape {data.shape}, the accessor "
                                        f"says ({acc.count}, {shape[0]})")
        self._substitutes[index] = data.astype(dtype) if dtype.kind != "f" or data.dtype.kind != "f" else data
        self._cache.pop((index, True), None)
        self._cache.pop((index, False), None)

    def count(self) -> int:
        return len(self.doc.gltf.accessors or [])

    def read(self, index, as_float: bool = True, what: str = "") -> np.ndarray:
        """Accessor ``index`` as (count, width) (matrices as (count, rows, cols) column vectors).

        ``as_float`` turns normalized integers into float32 in [0, 1] / [-1, 1]; plain
        integer components stay integers. Float data must be finite.
        """
        accessors = self.doc.gltf.accessors or []
        label = f"{what}: " if what else ""
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(accessors):
            raise ModelError(self.path, f"{label}accessor {index!r} does not exist "
                                        f"(the file has {len(accessors)})")
        key = (index, as_float)
        if key not in self._cache:
            arr = self._decode(index, as_float)
            arr.setflags(write=False)
            self._cache[key] = arr
        return self._cache[key]

    # -- decoding -----------------------------------------------------------------

    def _decode(self, index: int, as_float: bool) -> np.ndarray:
        acc = self.doc.gltf.accessors[index]
        name = f"accessor {index}"
        dtype = COMPONENT_DTYPES.get(acc.componentType)
        if dtype is None:
            raise ModelError(self.path, f"{name} has unknown componentType {acc.componentType!r}")
        shape = TYPE_SHAPES.get(acc.type)
        if shape is None:
            raise ModelError(self.path, f"{name} has unknown type {acc.type!r}")
        count = _int(acc.count, f"{name} count", self.path, 1)
        if index in self._substitutes:
            data = self._substitutes[index]
        elif acc.bufferView is None:
            self._charge(name, count, shape, dtype)
            data = np.zeros((count,) + shape, dtype)
        else:
            data = self._strided(name, acc.bufferView, acc.byteOffset or 0, count, shape, dtype)
        if acc.sparse is not None:
            data = self._apply_sparse(name, acc.sparse, data, shape, dtype)
        if len(shape) == 2:
            # glTF matrices are column-major: element (row r, col c) is stored at c * rows + r.
            data = np.swapaxes(data, -1, -2)
        if dtype.kind == "f":
            data = data.astype(np.float32, copy=False)
            if not np.all(np.isfinite(data)):
                bad = int(np.argmax(~np.isfinite(data).reshape(count, -1).all(axis=1)))
                raise ModelError(self.path, f"{name} contains NaN or infinite values (element {bad})")
        elif as_float and acc.normalized:
            data = _normalize(data, dtype)
        return np.ascontiguousarray(data)

    def _charge(self, name: str, count: int, shape: tuple, dtype: np.dtype) -> None:
        # Before allocating: an accessor without a bufferView is `count` zeros for free, and any
        # number of accessors may read one bufferView, so file size alone bounds nothing.
        self.budget.charge(count * int(np.prod(shape)) * max(dtype.itemsize, 4), name)

    def _view(self, name: str, view_index) -> tuple[bytes, int, int, int | None]:
        views = self.doc.gltf.bufferViews or []
        if not isinstance(view_index, int) or isinstance(view_index, bool) \
                or not 0 <= view_index < len(views):
            raise ModelError(self.path, f"{name} uses bufferView {view_index!r}, which does not exist")
        view = views[view_index]
        vname = f"bufferView {view_index}"
        if view_index in self.doc.decoded_views:  # EXT_meshopt_compression, decoded at load
            data = self.doc.decoded_views[view_index]
            return data, 0, len(data), view.byteStride
        buf_index = view.buffer
        if not isinstance(buf_index, int) or not 0 <= buf_index < len(self.doc.buffers):
            raise ModelError(self.path, f"{vname} uses buffer {buf_index!r}, which does not exist")
        offset = _int(view.byteOffset or 0, f"{vname} byteOffset", self.path)
        length = _int(view.byteLength, f"{vname} byteLength", self.path, 1)
        buf = buffer_data(self.path, self.doc.buffers, buf_index, vname)
        if offset + length > len(buf):
            raise ModelError(self.path, f"{vname} reads past buffer {buf_index} "
                                        f"(needs {offset + length} bytes, has {len(buf)})")
        stride = view.byteStride
        if stride is not None:
            stride = _int(stride, f"{vname} byteStride", self.path, 4)
        return buf, offset, length, stride

    def _strided(self, name, view_index, byte_offset, count, shape, dtype) -> np.ndarray:
        buf, view_offset, view_length, stride = self._view(name, view_index)
        byte_offset = _int(byte_offset, f"{name} byteOffset", self.path)
        comp = dtype.itemsize
        if len(shape) == 2:
            rows, cols = shape
            col_stride = (rows * comp + 3) & ~3  # columns start on 4-byte boundaries
            elem = col_stride * cols
        else:
            rows, cols, col_stride = shape[0], 1, shape[0] * comp
            elem = shape[0] * comp
        stride = stride or elem
        if stride < elem:
            raise ModelError(self.path, f"{name}: byteStride {stride} is smaller than "
                                        f"its element ({elem} bytes)")
        need = byte_offset + stride * (count - 1) + elem
        if need > view_length:
            raise ModelError(
                self.path,
                f"{name} reads past bufferView {view_index} (needs {need} bytes, has {view_length})",
            )
        start = view_offset + byte_offset
        self._charge(name, count, shape, dtype)
        if len(shape) == 2:
            arr = np.ndarray((count, cols, rows), dtype=dtype, buffer=buf, offset=start,
                             strides=(stride, col_stride, comp))
        else:
            arr = np.ndarray((count, rows), dtype=dtype, buffer=buf, offset=start,
                             strides=(stride, comp))
        return np.array(arr)  # own, aligned copy

    def _apply_sparse(self, name, sparse, data, shape, dtype) -> np.ndarray:
        count = _int(sparse.count, f"{name} sparse count", self.path, 1)
        if count > len(data):
            raise ModelError(self.path, f"{name}: sparse count {count} exceeds the accessor count "
                                        f"{len(data)}")
        ind = sparse.indices
        idx_dtype = COMPONENT_DTYPES.get(getattr(ind, "componentType", None))
        if idx_dtype is None or idx_dtype.kind != "u":
            raise ModelError(self.path, f"{name}: sparse indices must be unsigned integers")
        idx = self._strided(f"{name} sparse indices", ind.bufferView, ind.byteOffset or 0, count,
                            (1,), idx_dtype)[:, 0].astype(np.int64)
        if np.any(idx >= len(data)):
            raise ModelError(self.path, f"{name}: sparse index {int(idx.max())} is out of range "
                                        f"(count {len(data)})")
        vals = sparse.values
        values = self._strided(f"{name} sparse values", vals.bufferView, vals.byteOffset or 0,
                               count, shape, dtype)
        data = np.array(data)
        data.reshape(len(data), -1)[idx] = values.reshape(count, -1)
        return data


def _normalize(data: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """glTF's normalized integer -> float rules (signed types clamp at -1)."""
    info = np.iinfo(dtype)
    out = data.astype(np.float32) / np.float32(info.max)
    if info.min < 0:
        out = np.maximum(out, -1.0)
    return out
