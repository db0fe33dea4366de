"""Panda3D's animation core on the same task as `viewer bench`, for a side-by-side figure.

    python tools/peer_bench/panda3d_bench.py MODEL.glb --instances N --frames F

Run with a Python that has panda3d and panda3d-gltf (not project dependencies:
see tools/peer_bench/README.md). Every instance blends two AnimControls of the
model's clip (the same clip at two offsets when it has one) at its own
staggered time; the timed part is setting the controls and Character's forced
update (sampling, blending, joint hierarchy and skinning matrices in C++).
Panda3D has no additive procedural layer on top of its animation, so the
shake is not included: the figure favours Panda3D.
"""

import argparse
import json
import sys
import time

import numpy as np
from panda3d.core import loadPrcFileData

loadPrcFileData("", "window-type none\naudio-library-name null\nnotify-level fatal\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("--instances", type=int, default=1)
    ap.add_argument("--frames", type=int, default=100)
    args = ap.parse_args()
    from direct.showbase.ShowBase import ShowBase

    ShowBase(windowType="none")  # panda3d-gltf registers its .glb loader by entry point
    import os

    from direct.actor.Actor import Actor
    from panda3d.core import Filename

    path = Filename.fromOsSpecific(os.path.abspath(args.model))
    first = Actor(path)
    anims = first.getAnimNames()
    if not anims:
        sys.exit("no animations")
    actors = [first] + [Actor(path) for _ in range(args.instances - 1)]
    rigs = []
    for actor in actors:
        bundle = actor.getPartBundle("modelRoot")
        bundle.setAnimBlendFlag(True)
        anim_bundle = actor.getAnimControl(anims[0]).getAnim()
        a = bundle.bindAnim(anim_bundle, -1)
        b = bundle.bindAnim(actor.getAnimControl(anims[1 if len(anims) > 1 else 0]).getAnim(), -1)
        rigs.append((actor.find("**/+Character").node(), bundle, a, b))
    frames_a = rigs[0][2].getNumFrames()
    frames_b = rigs[0][3].getNumFrames()
    joints = len(first.getJoints())
    idx = np.arange(args.instances)
    times = []
    for k in range(args.frames + 5):
        start = time.perf_counter()
        t = k / 30.0 + idx * 0.137
        w = 0.5 + 0.5 * np.sin(0.8 * t + idx)
        fa = (t * 24.0) % frames_a
        fb = (t * 24.0 + frames_b / 2) % frames_b
        for (char, bundle, a, b), wa, x, y in zip(rigs, w.tolist(), fa.tolist(), fb.tolist(), strict=True):
            a.pose(x)
            b.pose(y)
            bundle.setControlEffect(a, 1.0 - wa)
            bundle.setControlEffect(b, wa)
            char.forceUpdate()
        if k >= 5:
            times.append(time.perf_counter() - start)
    median = float(np.median(times))
    print(json.dumps({"engine": "panda3d", "model": args.model.split("/")[-1], "instances": args.instances,
                      "joints": joints, "ms_per_frame_median": round(median * 1e3, 4),
                      "ns_per_joint": round(median * 1e9 / (args.instances * joints), 1)}))


if __name__ == "__main__":
    main()
