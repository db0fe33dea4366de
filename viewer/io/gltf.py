"""glTF 2.0 (.gltf / .glb) into the runtime model, one module per concept.

Spec rules implemented literally: every node becomes a skeleton joint (so joints outside the scene
and non-joint nodes inside a joint hierarchy just work), a skinned mesh ignores its node's
transform, skins without inverseBindMatrices use identities, CUBICSPLINE outputs hold (in, value,
out) triples. The document's shape is checked first (gltf_schema), then each concept builds its
part: gltf_nodes, gltf_skins, gltf_materials, gltf_meshes, gltf_animations.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ..anim.morph import build_layout
from ..model import Model
from .budget import Budget
from .gltf_animations import read_clips
from .gltf_context import GltfContext
from .gltf_document import SUPPORTED_EXTENSIONS, read_document
from .gltf_materials import read_material
from .gltf_meshes import read_meshes
from .gltf_nodes import default_scene_index, node_order, read_skeleton, scene_nodes
from .gltf_skins import read_skin


def load_gltf(path: str | Path) -> Model:
    budget = Budget(Path(path))
    ctx = GltfContext(read_document(path, budget), budget)
    g = ctx.g
    ctx.order, parents_doc = node_order(ctx)
    ctx.joint_of[ctx.order] = np.arange(len(ctx.order), dtype=np.int32)
    skeleton = read_skeleton(ctx, ctx.order, parents_doc)
    in_scene = scene_nodes(ctx, parents_doc)
    skins = [read_skin(ctx, i, s) for i, s in enumerate(g.skins or [])]
    materials = [read_material(ctx, i, m) for i, m in enumerate(g.materials or [])]
    meshes, rest_weights = read_meshes(ctx, skins, in_scene, len(materials))
    skeleton = dataclasses.replace(skeleton, morph=build_layout(skeleton.joint_count, rest_weights))
    clips = read_clips(ctx, skeleton.morph)
    ctx.warnings.extend(ctx.influence_stats.warnings())
    source = {
        "scenes": [{"name": s.name or f"scene{i}", "root_nodes": list(s.nodes or [])}
                   for i, s in enumerate(g.scenes or [])],
        "default_scene": default_scene_index(ctx),
        "node_count": len(ctx.nodes),
        "mesh_count": len(g.meshes or []),
        "morph_targets": any(p.targets for m in (g.meshes or []) for p in (m.primitives or [])),
        "extensions": {"used": list(g.extensionsUsed or []), "required": list(g.extensionsRequired or []),
                       "supported": sorted(SUPPORTED_EXTENSIONS & set(g.extensionsUsed or []))},
        "morph_weights": int(skeleton.morph.size),
        **ctx.influence_stats.as_dict(),
    }
    return Model(path=ctx.path, format="glb" if ctx.doc.is_glb else "gltf", skeleton=skeleton, skins=skins,
                 meshes=meshes, materials=materials, clips=clips, warnings=ctx.warnings, source=source)
