"""FBX meshes: one SkinnedMesh per node that instances a mesh, its primitives (fbx_mesh), skin
(fbx_skins) and morph targets (fbx_morph); each morphed node's rest weights for the MorphLayout."""

from __future__ import annotations

from ..anim.mesh import SkinnedMesh
from . import fbx_morph, fbx_skins
from .fbx_mesh import MeshBuilder


def read_meshes(ctx, material_count: int):
    """(meshes, skins, rest weights by joint, the worker's mesh entry of each mesh)."""
    meshes, skins, rest_weights, origin = [], [], {}, []
    for k, info in enumerate(ctx.meta.get("meshes", [])):
        built = MeshBuilder(ctx, k, info, material_count).build()
        if built is None:
            continue
        prims, corner_vertex = built
        skin_index = None
        if "skin" in info:
            prims, skin = fbx_skins.skin_primitives(ctx, k, info, prims, corner_vertex)
            if skin is not None:
                skins.append(skin)
                skin_index = len(skins) - 1
        morphed, names, weights = fbx_morph.read_targets(ctx, k, info, prims, corner_vertex)
        for node in info["nodes"]:
            joint = ctx.joint(node, "a mesh")
            node_prims, node_names = morphed, names
            if names and joint in rest_weights:  # a node's weights are one run of slots: one morphed mesh
                ctx.warnings.append(f"mesh {info['name']!r}: its node already draws a mesh with blend shapes; "
                                    "drawn without its own")
                node_prims, node_names = prims, ()
            elif names:
                rest_weights[joint] = weights
            meshes.append(SkinnedMesh(name=info["name"] or f"mesh{k}", node=joint, primitives=tuple(node_prims),
                                      skin=skin_index, source_node=int(node), target_names=node_names))
            origin.append(k)
    return meshes, skins, rest_weights, origin
