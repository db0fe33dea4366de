"""Describe a model: scenes, nodes, skins, meshes, influences, clips and warnings."""

from __future__ import annotations

import json

from .common import add_load_arguments, load_model


def add_arguments(p):
    p.add_argument("model", help="a .gltf / .glb file")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_load_arguments(p)


def summarize(model) -> dict:
    src = model.source
    skel = model.skeleton
    meshes = []
    for m in model.meshes:
        meshes.append({
            "name": m.name,
            "node": m.source_node,
            "skin": m.skin,
            "in_scene": m.in_scene,
            "primitives": [{"vertices": p.vertex_count, "triangles": len(p.indices) // 3,
                            "material": p.material, "skinned": p.skinned,
                            "textured": p.texcoords is not None, "tangents": p.tangents is not None}
                           for p in m.primitives],
            "vertices": m.vertex_count,
            "morph_targets": list(m.target_names),
            "morph_weights": [float(w) for w in skel.morph.rest[skel.morph.slots(m.node)]]
            if m.target_count else [],
        })
    return {
        "file": str(model.path),
        "format": model.format,
        "scenes": src.get("scenes", []),
        "default_scene": src.get("default_scene"),
        "nodes": skel.joint_count,
        "skins": [{"name": s.name, "joints": len(s.joints)} for s in model.skins],
        "meshes": meshes,
        "vertices": sum(m.vertex_count for m in model.meshes),
        "max_influences": src.get("max_influences", 0),
        "influences_reduced_vertices": src.get("reduced_vertices", 0),
        "weights_renormalized_vertices": src.get("renormalized_vertices", 0),
        "materials": [{"name": m.name, "base_color_factor": list(m.base_color_factor),
                       "texture": None if m.base_color_texture is None
                       else list(m.base_color_texture.shape[1::-1])} for m in model.materials],
        "clips": [{"name": c.name, "duration": c.duration, "channels": c.channel_count,
                   "morph_channels": len(c.morph_channels),
                   "interpolations": list(c.interpolations), "keys": int(len(c.key_times))}
                  for c in model.clips],
        "extensions": src.get("extensions", {"used": [], "required": [], "supported": []}),
        "warnings": list(model.warnings),
        "up": src.get("up"),
        "summary": src.get("summary"),
    }


def run(args) -> int:
    model = load_model(args.model, args, report_warnings=False, showable=False)  # an empty file is described
    info = summarize(model)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"{info['file']} ({info['format']})")
    scenes = info["scenes"]
    if model.format in ("gltf", "glb"):
        print(f"  scenes: {len(scenes)}" + (f", default {info['default_scene']}" if scenes else ""))
    elif model.format == "x":
        src = model.source
        print(f"  .x {src['x_version']} {src['x_encoding']} ({src['float_bits']}-bit floats), "
              f"{src['ticks_per_second']:g} ticks per second")
    ext = info["extensions"]
    if ext["used"]:
        shown = ", ".join(e + ("" if e in ext["supported"] else " (not supported)") for e in ext["used"])
        print(f"  extensions: {shown}")
    if info["summary"]:
        print(f"  {info['summary']}")
    print(f"  up: {info['up']}")
    print(f"  nodes: {info['nodes']}")
    for i, s in enumerate(info["skins"]):
        print(f"  skin {i} {s['name']!r}: {s['joints']} joints")
    for m in info["meshes"]:
        where = "" if m["in_scene"] else " (not in the scene)"
        skin = f", skin {m['skin']}" if m["skin"] is not None else ""
        tangents = sum(p["tangents"] for p in m["primitives"])
        tangents = f", tangents in the file on {tangents} of them" if tangents else ""
        print(f"  mesh {m['name']!r} on node {m['node']}{skin}: {len(m['primitives'])} primitives, "
              f"{m['vertices']} vertices{tangents}{where}")
        if m["morph_targets"]:
            targets = ", ".join(f"{n!r} {w:g}" for n, w in zip(m["morph_targets"], m["morph_weights"], strict=True))
            print(f"    {len(m['morph_targets'])} morph targets (default weights): {targets}")
    print(f"  max influences per vertex: {info['max_influences']}"
          f" ({info['influences_reduced_vertices']} vertices reduced to 8)")
    for i, c in enumerate(info["clips"]):
        print(f"  clip {i} {c['name']!r}: {c['duration']:.4g} s, {c['channels']} channels, "
              f"{'/'.join(c['interpolations']) or 'no keys'}")
    if not info["clips"]:
        print("  clips: none")
    for w in info["warnings"]:
        print(f"  warning: {w}")
    return 0
