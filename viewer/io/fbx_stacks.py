"""The animation stacks, in the worker: per stack, every animated node's T / R / S keys and every
animated blend channel's weight keys (0..1), as ufbx's bake gives them at the curves' own key
times; T / R / S as cubic keys with the curves' slopes (fbx_sampling.fit_cubic), weights as linear
keys, each with the keys that make the runtime's interpolation follow the curves (fbx_sampling)."""

from __future__ import annotations

import array

from . import fbx_sampling
from .fbx_sampling import Channel

TRS_KEYS = (("t", "translation_keys", "constant_translation"), ("r", "rotation_keys", "constant_rotation"),
            ("s", "scale_keys", "constant_scale"))


def extract(ex, max_keys: int) -> None:
    """Every stack into ``ex`` (fbx_worker.Extract): meta["clips"] and the keys_* arrays, with at most
    ``max_keys`` keys added between ufbx's over the whole file."""
    import ufbx

    stacks = ex.keep(ex.scene.anim_stacks)
    ex.meta["clips"] = []
    if not len(stacks):
        return  # nor the sizes below (a pass over every vertex)
    size, reach = fbx_sampling.reaches(ex.scene, ex.hold)
    blend_channels = ex.keep(ex.scene.blend_channels)
    by_id = {int(ex.keep(blend_channels[i]).element_id): ex.keep(blend_channels[i])
             for i in range(len(blend_channels))}
    fps = ex.meta["file"]["fps"] or 30.0
    clips = []
    for i in range(len(stacks)):
        stack = ex.keep(stacks[i])
        anim = ex.keep(stack.anim)
        # keys closer than a frame merged (a take's curves key one frame a float32 rounding apart)
        bake = ex.keep(ufbx.bake_anim(ex.scene, anim, resample_rate=fps, maximum_sample_rate=max(fps, 1.0)))
        nodes = _node_channels(ex, ufbx, anim, bake, size, reach)
        weights = _weight_channels(ex, ufbx, anim, bake, by_id)
        authored = sorted({t for _, ch in nodes + weights for t, _ in ch.keys})
        ex.put("key_times", array.array("d", authored), i)
        cubic, added, capped = fbx_sampling.fit_cubic([ch for _, ch in nodes], max_keys)
        more, capped_w = fbx_sampling.refine([ch for _, ch in weights], max_keys - added)
        added += more
        capped = capped or capped_w
        max_keys -= added
        if capped:
            ex.meta["warnings"].append(f"animation {stack.name!r}: the key budget is spent; between some keys "
                                       "the clip interpolates instead of following the curves")
        for path in ("t", "r", "s"):
            _put_cubic(ex, i, path, [(node, rows) for (node, ch), rows in zip(nodes, cubic, strict=True)
                                     if ch.path == path])
        _put_runs(ex, i, "w", weights)
        clips.append({"name": str(stack.name), "begin": float(stack.time_begin), "end": float(stack.time_end),
                      "added_keys": added})
    ex.meta["clips"] = clips


def _node_channels(ex, ufbx, anim, bake, size: float, reach: dict) -> list:
    """(node typed id, Channel) for each T / R / S of each baked node; a constant one keeps one key."""
    out = []
    baked = ex.keep(bake.nodes)
    scene_nodes = ex.keep(ex.scene.nodes)
    moved = fbx_sampling.TOLERANCE * size
    for b in range(len(baked)):
        node = ex.keep(baked[b])
        index = int(node.typed_id)
        turned = moved / reach.get(index, size)
        scene_node = ex.keep(scene_nodes[index])
        for field, (path, attr, constant) in enumerate(TRS_KEYS):
            keys = [(kf.time, tuple(kf.value)) for kf in ex.keep(getattr(node, attr))]
            if getattr(node, constant):
                keys = keys[:1]  # nothing to follow

            def at(t: float, node=scene_node, field=field) -> tuple:
                # a Transform is named tuples of plain values (copied out of ufbx): nothing to hold
                return ufbx.evaluate_transform(anim, node, t)[field]

            out.append((index, Channel(path, keys, at, moved if path == "t" else turned)))
    return out


def _weight_channels(ex, ufbx, anim, bake, by_id: dict) -> list:
    """(blend channel element id, Channel) for each baked DeformPercent, as weights 0..1."""
    out = []
    elements = ex.keep(bake.elements)
    for e in range(len(elements)):
        element = ex.keep(elements[e])
        channel = by_id.get(int(element.element_id))
        props = ex.keep(element.props)
        for p in range(len(props)):
            prop = ex.keep(props[p])
            if str(prop.name) != "DeformPercent" or channel is None:
                continue
            keys = [(kf.time, (kf.value[0] / 100.0,)) for kf in ex.keep(prop.keys)]

            def at(t: float, channel=channel) -> tuple:
                return (ufbx.evaluate_blend_weight(anim, channel, t),)

            out.append((int(element.element_id), Channel("w", keys, at, fbx_sampling.TOLERANCE)))
    return out


def _put_cubic(ex, c: int, path: str, channels: list) -> None:
    """One array of rows (time, in slope, value, out slope) for all channels of ``path``, with each
    run's target and length."""
    targets, counts, rows = [], [], array.array("d")
    for target, keys in channels:
        for t, a, v, b in keys:
            rows.append(t)
            rows.extend(a)
            rows.extend(v)
            rows.extend(b)
        targets.append(target)
        counts.append(len(keys))
    ex.put("cubic_" + path, rows, c)
    ex.ints("targets_" + path, targets, c)
    ex.ints("counts_" + path, counts, c)


def _put_runs(ex, c: int, path: str, channels: list) -> None:
    """One array of rows (time, value...) for all channels of ``path``, with each run's target and length."""
    targets, counts, rows = [], [], array.array("d")
    for target, ch in channels:
        keys = ch.merged()
        for t, v in keys:
            rows.append(t)
            rows.extend(v)
        targets.append(target)
        counts.append(len(keys))
    ex.put("keys_" + path, rows, c)
    ex.ints("targets_" + path, targets, c)
    ex.ints("counts_" + path, counts, c)
