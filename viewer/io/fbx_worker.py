"""The FBX parse, run as a child process: ufbx reads the file, this writes plain arrays to stdout.

`python -m viewer.io.fbx_worker FILE [MAX_KEYS]` prints its output as viewer.io.fbx_protocol
defines it (a JSON header, then the arrays' raw bytes); viewer.io.fbx builds and validates the
runtime model from them. MAX_KEYS caps the keys added between the curves' own (fbx_stacks).
No numpy here: importing it would double the start-up of a process that lives for one file
(ufbx's lists give their bytes through the buffer protocol or the array module). ufbx's Python
bindings (ufbx 0.0.5) are young: some access patterns read freed memory and crash the process,
so the parse lives here, every intermediate object is held until the end, and the process
leaves through os._exit (their teardown at interpreter exit has crashed too). A failure prints
one line on stderr and exits 3; a crash is a signal the parent reports.

ufbx does the FBX semantics: binary and ASCII 6.x-7.x, the full transform chain (pre/post
rotation, pivots and offsets, rotation order) as each node's local TRS, inherit types
compensated (helper nodes where scale cannot be), axis system and unit converted to Y up,
right-handed, metres (into the geometry too, so no node carries the unit scale), and each
animation stack's keys, followed between keys by ufbx's evaluation of the curves (fbx_stacks).
"""

from __future__ import annotations

import array
import os
import sys

from . import fbx_protocol, fbx_stacks, fbx_worker_meshes
from .fbx_protocol import name

DEFAULT_MAX_KEYS = 200_000


class Extract:
    """One parse's output as it is gathered: the file, nodes and materials here, the meshes
    (fbx_worker_meshes) and the animation stacks (fbx_stacks), every binding object held."""

    def __init__(self, scene):
        self.scene = scene
        self.hold: list = [scene]  # every binding object stays alive until the process exits
        self.arrays: dict[str, bytes] = {}  # fbx_protocol name -> raw bytes
        self.meta: dict = {"warnings": []}

    def keep(self, obj):
        self.hold.append(obj)
        return obj

    def put(self, kind: str, data, *index: int) -> str:
        """``data``: an array.array, or a binding list exposing a C-contiguous buffer of the kind's dtype."""
        key = name(kind, *index)
        self.arrays[key] = memoryview(data).tobytes()
        return key

    def ints(self, kind: str, values, *index: int) -> str:
        # list() of a binding list takes its C fast path, several times quicker than iterating it
        return self.put(kind, array.array("q", list(values)), *index)

    def run(self, max_keys: int = DEFAULT_MAX_KEYS) -> None:
        self.file_info()
        self.nodes()
        self.materials()
        fbx_worker_meshes.extract(self)
        fbx_stacks.extract(self, max_keys)

    # -- the file and its nodes ---------------------------------------------------------

    def file_info(self):
        md, st = self.keep(self.scene.metadata), self.keep(self.scene.settings)
        self.meta["file"] = {"version": int(md.version), "ascii": bool(md.ascii), "creator": str(md.creator),
                             "fps": float(st.frames_per_second), "unit_m": float(st.original_unit_meters),
                             "axes": [int(a) for a in tuple(st.axes)]}
        for w in self.keep(md.warnings):
            self.meta["warnings"].append(str(w.description))

    def nodes(self):
        nodes = self.keep(self.scene.nodes)
        names, parents, inherit = [], [], []
        t, r, s = array.array("d"), array.array("d"), array.array("d")
        parent_of = {}
        for i in range(len(nodes)):
            node = self.keep(nodes[i])
            children = self.keep(node.children)
            for k in range(len(children)):
                child = self.keep(children[k])
                parent_of[int(child.typed_id)] = int(node.typed_id)
        for i in range(len(nodes)):
            node = self.keep(nodes[i])
            names.append(str(node.name))
            parents.append(parent_of.get(int(node.typed_id), -1))
            lt = node.local_transform
            t.extend(lt.translation)
            r.extend(lt.rotation)
            s.extend(lt.scale)
            inherit.append(int(node.inherit_mode))
        self.meta["nodes"] = {"names": names, "parents": parents, "inherit": inherit}
        self.put("node_t", t)
        self.put("node_r", r)
        self.put("node_s", s)
        self.node_list = nodes

    # -- materials and textures ---------------------------------------------------------

    def materials(self):
        out, self.textures = [], {}
        mats = self.keep(self.scene.materials)
        for i in range(len(mats)):
            mat = self.keep(mats[i])
            pbr = self.keep(mat.pbr)
            base = self.keep(pbr.base_color)
            factor = self.keep(pbr.base_factor)
            color = list(base.value_vec4) if base.has_value else [0.8, 0.8, 0.8, 1.0]
            f = float(factor.value_vec4.x) if factor.has_value else 1.0
            color = [c * f for c in color[:3]] + [color[3]]
            opacity = self.keep(pbr.opacity)
            if opacity.has_value:
                color[3] = float(opacity.value_vec4.x)
            tex = self.keep(base.texture) if base.texture is not None else None
            out.append({"name": str(mat.name), "color": color, "texture": self.texture(tex)})
        self.meta["materials"] = out
        self.material_index = {int(self.keep(mats[i]).typed_id): i for i in range(len(mats))}

    def texture(self, tex) -> int | None:
        if tex is None:
            return None
        key = int(tex.typed_id)
        if key not in self.textures:
            content = tex.content
            k = len(self.textures)
            entry = {"name": str(tex.name), "relative": str(tex.relative_filename),
                     "absolute": str(tex.absolute_filename), "content": None}
            if content is not None and len(content):
                entry["content"] = self.put("texture", bytes(content), k)
            self.textures[key] = k
            self.meta.setdefault("textures", []).append(entry)
        return self.textures[key]

    def write(self, stream) -> None:
        fbx_protocol.write(stream, self.meta, self.arrays)


def load_options(ufbx) -> dict:
    return {
        "target_axes": ufbx.axes_right_handed_y_up,
        "target_unit_meters": 1.0,
        "space_conversion": ufbx.SpaceConversion.MODIFY_GEOMETRY,
        "geometry_transform_handling": ufbx.GeometryTransformHandling.MODIFY_GEOMETRY,
        "inherit_mode_handling": ufbx.InheritModeHandling.COMPENSATE,
        "generate_missing_normals": True,
        "clean_skin_weights": False,
    }


MEMORY_FLOOR = 2 << 30  # bytes of address space the parse may use, at least
MEMORY_PER_FILE_BYTE = 24  # and this much per byte of the file (arrays, the DOM, baked keys)
MEMORY_HEADROOM = 1 << 30


def limit_memory(path: str) -> None:
    """Cap this process's address space so that a file lying about its sizes fails here, alone."""
    try:
        import resource

        cap = max(MEMORY_FLOOR, MEMORY_PER_FILE_BYTE * os.path.getsize(path) + MEMORY_HEADROOM)
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            cap = min(cap, hard)
        resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    except (ImportError, OSError, ValueError):
        pass  # no such limit on this platform: the parent's timeout still holds


def main(argv: list[str]) -> int:
    """Exits the process itself on success (see the module doc); returns the failure status."""
    if len(argv) not in (1, 2) or len(argv) == 2 and not argv[1].isdigit():
        print("usage: python -m viewer.io.fbx_worker FILE [MAX_KEYS]", file=sys.stderr)
        return 3
    limit_memory(argv[0])
    try:
        import ufbx
    except ImportError:
        print("the ufbx package is not installed (pip install ufbx)", file=sys.stderr)
        return 3
    try:
        scene = ufbx.load_file(argv[0], **load_options(ufbx))
        ex = Extract(scene)
        ex.run(int(argv[1]) if len(argv) == 2 else DEFAULT_MAX_KEYS)
    except Exception as e:  # the library's errors and the bindings' own: one line for the parent
        text = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        print(f"{type(e).__name__}: {text}"[:300], file=sys.stderr)
        return 3
    ex.write(sys.stdout.buffer)
    os._exit(0)  # now, while the scene and every object taken from it are still alive


if __name__ == "__main__":
    code = main(sys.argv[1:])
    sys.stderr.flush()
    os._exit(code)
