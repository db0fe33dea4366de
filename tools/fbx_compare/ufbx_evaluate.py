"""ufbx's own evaluation of an FBX scene at given times, for checking the viewer's runtime.

    python tools/fbx_compare/ufbx_evaluate.py MODEL.fbx STACK_INDEX OUT.npz T0 [T1 ...]

Writes, per time k: ``world{k}`` (N, 4, 4) every node's node_to_world (names in ``names``), and
``skinned{k}`` (C, 3) the first mesh's skinned positions per polygon corner (ufbx's skinning, all
influences), with ``bind`` (C, 3) the corners' bind positions and ``influences`` (C,) their weight
counts. Loaded with the viewer's load options, so the spaces are the same. Run in its own process:
ufbx's bindings can crash on exit.
"""

import os
import sys

import numpy as np
import ufbx

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
from viewer.io.fbx_worker import load_options  # noqa: E402


def matrix(m) -> np.ndarray:
    out = np.eye(4)
    out[:3, :4] = np.array([tuple(m.c0), tuple(m.c1), tuple(m.c2), tuple(m.c3)]).T
    return out


def main(path, stack_index, out, *times):
    hold = []
    scene = ufbx.load_file(path, **load_options(ufbx))
    # every intermediate binding object is held: a temporary's children read freed memory
    stacks = scene.anim_stacks
    stack = stacks[int(stack_index)]
    anim = stack.anim
    meshes = scene.meshes
    mesh = meshes[0]
    hold += [scene, stacks, stack, anim, meshes, mesh]
    vp = mesh.vertex_position
    values, indices = vp.values, vp.indices
    hold += [vp, values, indices]
    idx = np.fromiter(indices, np.int64)
    arrays = {"bind": np.asarray(values)[idx]}
    count = np.zeros(len(np.asarray(values)), np.int64)
    skins = mesh.skin_deformers
    hold.append(skins)
    if len(skins):
        skin = skins[0]
        clusters = skin.clusters
        hold += [skin, clusters]
        for c in range(len(clusters)):
            cl = clusters[c]
            hold.append(cl)
            cv, cw = cl.vertices, cl.weights
            hold += [cv, cw]
            v = np.fromiter(cv, np.int64)
            w = np.fromiter(cw, np.float64)
            np.add.at(count, v[w > 0], 1)
    arrays["influences"] = count[idx]
    names = []
    for k, t in enumerate(map(float, times)):
        ev = ufbx.evaluate_scene(scene, anim, t, evaluate_skinning=True)
        nodes, ev_meshes = ev.nodes, ev.meshes
        hold += [ev, nodes, ev_meshes]
        world = []
        for i in range(len(nodes)):
            n = nodes[i]
            hold.append(n)
            m = n.node_to_world
            hold.append(m)
            world.append(matrix(m))
            if k == 0:
                names.append(n.name)
        ev_mesh = ev_meshes[0]
        sp = ev_mesh.skinned_position
        sv, si = sp.values, sp.indices
        hold += [ev_mesh, sp, sv, si]
        arrays[f"world{k}"] = np.array(world)
        arrays[f"skinned{k}"] = np.asarray(sv)[np.fromiter(si, np.int64)]
    np.savez(out, names=np.array(names), **arrays)
    os._exit(0)


if __name__ == "__main__":
    main(*sys.argv[1:])
