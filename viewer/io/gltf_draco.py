"""KHR_draco_mesh_compression: primitives stored as Draco streams, decoded by the PyPI ``DracoPy``
bindings of Google's Draco in a forked child (``isolated``), so a malformed stream cannot crash the
viewer. The decoded attributes and triangles replace the data of the primitive's accessors, which
the rest of the reader then reads and checks as if they had been in the file.
"""

from __future__ import annotations

import numpy as np

EXTENSION = "KHR_draco_mesh_compression"


def draco_extension(prim):
    return prim.extensions.get(EXTENSION) if prim.extensions is not None else None


def decode_primitive(ctx, prim, what: str) -> None:
    """Decode the primitive's Draco stream (once per bufferView) into its accessors."""
    ext = draco_extension(prim)
    attrs = ext.attributes
    if ext.bufferView is None or attrs is None:
        ctx.fail(f"{what}: {EXTENSION} needs a bufferView and attributes")
    wanted = {name: uid for name, uid in attrs._members.items() if getattr(prim.attributes, name, None) is not None}
    accessors = ctx.g.accessors or []
    declared = sum(accessors[getattr(prim.attributes, name)].count or 0 for name in wanted)
    ctx.budget.charge(declared * 16 + (accessors[prim.indices].count or 0 if prim.indices is not None else 0) * 4,
                      f"{what} (Draco)")
    data = ctx.buffer_view_bytes(ext.bufferView, f"{what} {EXTENSION}")
    if ext.bufferView not in ctx.draco:
        import DracoPy  # noqa: F401  imported here, so the child inherits it instead of importing it

        from .isolated import run_isolated

        ctx.draco[ext.bufferView] = run_isolated(_decode, (bytes(data), sorted(set(wanted.values()))),
                                                model=ctx.path, what="Draco decoder")
    faces, by_uid = ctx.draco[ext.bufferView]
    for name, uid in wanted.items():
        if uid not in by_uid:
            ctx.fail(f"{what}: the Draco stream has no attribute {uid} for {name}")
        ctx.acc.substitute(getattr(prim.attributes, name), by_uid[uid])
    if prim.indices is not None:
        ctx.acc.substitute(prim.indices, faces.reshape(-1, 1))


def _decode(job):
    import DracoPy

    data, uids = job
    mesh = DracoPy.decode(data)
    faces = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), np.int64)
    by_uid = {}
    for uid in uids:
        attr = mesh.get_attribute_by_unique_id(uid)
        if attr is not None:
            by_uid[uid] = np.asarray(attr["data"])
    return faces, by_uid
