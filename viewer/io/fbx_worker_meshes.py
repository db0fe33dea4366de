"""The meshes, in the worker: each mesh some node instances, its attributes (values and an index per
polygon corner), faces and material slots, its first skin's clusters and its blend shapes' sparse
offsets, as fbx_protocol arrays (pure Python, as the rest of the worker)."""

from __future__ import annotations

import array


def extract(ex) -> None:
    """Every mesh that some node instances into ``ex`` (fbx_worker.Extract): meta["meshes"] and its arrays."""
    out = []
    meshes = ex.keep(ex.scene.meshes)
    for i in range(len(meshes)):
        mesh = ex.keep(meshes[i])
        instances = ex.keep(mesh.instances)
        nodes = [int(ex.keep(instances[k]).typed_id) for k in range(len(instances))]
        if not nodes:
            continue
        out.append(_mesh(ex, len(out), mesh, nodes))
    ex.meta["meshes"] = out


def _attribute(ex, k: int, kind: str, attr) -> str | None:
    attr = ex.keep(attr)
    if not attr.exists:
        return None
    values = ex.keep(attr.values)
    indices = ex.keep(attr.indices)
    ex.put(kind, values, k)
    ex.ints(kind + "_idx", indices, k)
    return kind


def _mesh(ex, k: int, mesh, nodes: list[int]) -> dict:
    faces = ex.keep(mesh.faces)
    ex.put("faces", faces, k)  # (index_begin, num_indices) as uint32 pairs
    ex.ints("face_mat", ex.keep(mesh.face_material), k)
    mats = ex.keep(mesh.materials)
    info = {"name": str(mesh.name), "nodes": nodes,
            "materials": [ex.material_index.get(int(ex.keep(mats[j]).typed_id)) for j in range(len(mats))],
            "attributes": [a for a in (
                _attribute(ex, k, "pos", mesh.vertex_position),
                _attribute(ex, k, "nrm", mesh.vertex_normal),
                _attribute(ex, k, "uv", mesh.vertex_uv),
                _attribute(ex, k, "col", mesh.vertex_color)) if a]}
    skins = ex.keep(mesh.skin_deformers)
    if len(skins):
        if len(skins) > 1:
            ex.meta["warnings"].append(f"mesh {mesh.name!r} has {len(skins)} skin deformers; "
                                       "the first is used")
        info["skin"] = _skin(ex, k, ex.keep(skins[0]))
    info["blend_shapes"] = _blend_shapes(ex, k, mesh)
    return info


def _skin(ex, k: int, skin) -> dict:
    clusters = ex.keep(skin.clusters)
    bones = []
    ibm, verts, weights, slot = array.array("d"), array.array("q"), array.array("d"), array.array("q")
    for c in range(len(clusters)):
        cl = ex.keep(clusters[c])
        bone = cl.bone_node
        if bone is None:
            continue
        bone = ex.keep(bone)
        v, w = ex.keep(cl.vertices), ex.keep(cl.weights)
        verts.extend(list(v))
        weights.extend(list(w))
        slot.extend([len(bones)] * len(v))
        bones.append(int(bone.typed_id))
        ibm.extend(_matrix(cl.geometry_to_bone))
    ex.put("skin_v", verts, k)
    ex.put("skin_w", weights, k)
    ex.put("skin_c", slot, k)
    ex.put("skin_ibm", ibm, k)
    return {"name": str(skin.name), "bones": bones}


def _blend_shapes(ex, k: int, mesh) -> list[dict]:
    out = []
    deformers = ex.keep(mesh.blend_deformers)
    for d in range(len(deformers)):
        channels = ex.keep(ex.keep(deformers[d]).channels)
        for c in range(len(channels)):
            ch = ex.keep(channels[c])
            shape = ch.target_shape
            if shape is None:
                continue
            shape = ex.keep(shape)
            b = len(out)
            v, p = ex.keep(shape.offset_vertices), ex.keep(shape.position_offsets)
            n = ex.keep(shape.normal_offsets)
            ex.ints("shape_v", v, k, b)
            ex.put("shape_p", p, k, b)
            if len(n) == len(v) and len(n):
                ex.put("shape_n", n, k, b)
            out.append({"name": str(ch.name), "weight": float(ch.weight), "element": int(ch.element_id),
                        "in_betweens": max(len(ex.keep(ch.keyframes)) - 1, 0)})
    return out


def _matrix(m) -> list[float]:
    """ufbx's affine matrix (four column vectors) as 16 numbers, row-major, for column vectors."""
    c = [tuple(m.c0), tuple(m.c1), tuple(m.c2), tuple(m.c3)]
    return [c[j][i] for i in range(3) for j in range(4)] + [0.0, 0.0, 0.0, 1.0]
