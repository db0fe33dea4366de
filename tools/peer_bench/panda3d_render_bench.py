"""Panda3D drawing the same crowd as `viewer bench MODEL --render --instances N`, headless.

    python tools/peer_bench/panda3d_render_bench.py MODEL.glb --instances N --frames F [--out shot.png]

Run with a Python that has panda3d and panda3d-gltf (tools/peer_bench/README.md). N Actors of
the model on the same kind of grid, each looping its clip at its own phase and speed, with
hardware skinning (hardware-animated-vertices, the shader generator) and a key + ambient
light, drawn into a 1280x720 offscreen buffer on Panda3D's EGL pipe (p3headlessgl: Mesa
llvmpipe here, like the viewer). The timed part is one whole frame: Panda3D's animation
update, culling, the draws, and reading the pixels back (so the GL work is finished inside the
frame, as the viewer's bench does with --readback).
"""

import argparse
import json
import math
import os
import time

import numpy as np
from panda3d.core import loadPrcFileData


def configure(size, hardware=True):
    loadPrcFileData("", f"""
window-type offscreen
load-display p3headlessgl
aux-display pandagl
win-size {size[0]} {size[1]}
framebuffer-multisample 0
hardware-animated-vertices {'true' if hardware else 'false'}
basic-shaders-only false
sync-video false
audio-library-name null
notify-level fatal
""")


def place(actors, spacing, seed, upside_down):
    rng = np.random.default_rng(seed)
    n, controls = len(actors), []
    cols = int(math.ceil(math.sqrt(n)))
    for i, actor in enumerate(actors):
        x = (i % cols + 0.5 - cols / 2) * spacing
        z = (i // cols + 0.5 - math.ceil(n / cols) / 2) * spacing
        actor.setPos(x, -z, 0)  # Panda3D is Z-up: the viewer's ground x / z is Panda3D's x / -y
        # panda3d-gltf stands CesiumMan on its head (its root node's rotation): roll it upright
        actor.setHpr(math.degrees(rng.uniform(-0.6, 0.6)), 0, 180 if upside_down else 0)
        # bound as panda3d_bench.py does (hierarchy-match flags -1): Actor.loop's default binding
        # leaves panda3d-gltf's characters in their bind pose
        bundle = actor.getPartBundle("modelRoot")
        control = bundle.bindAnim(actor.getAnimControl(actor.getAnimNames()[0]).getAnim(), -1)
        control.setPlayRate(rng.uniform(0.8, 1.25))
        control.loop(True, int(rng.integers(0, max(control.getNumFrames(), 1))), control.getNumFrames() - 1)
        controls.append(control)  # kept alive: the binding ends with its last reference
    return controls


def build_scene(base, args, size):
    """The Actors on their grid, a key and an ambient light, the camera framing them all."""
    from direct.actor.Actor import Actor
    from panda3d.core import AmbientLight, DirectionalLight, Filename

    path = Filename.fromOsSpecific(os.path.abspath(args.model))
    actors = [Actor(path) for _ in range(args.instances)]
    lo, hi = actors[0].getTightBounds()
    spacing = 1.4 * max(hi.x - lo.x, hi.y - lo.y, 0.4 * (hi.z - lo.z))
    root = base.render.attachNewNode("crowd")
    for a in actors:
        a.reparentTo(root)
    base.crowd_controls = place(actors, spacing, args.seed, args.upright_fix)
    sun = base.render.attachNewNode(DirectionalLight("key"))
    sun.setHpr(30, -50, 0)
    amb = base.render.attachNewNode(AmbientLight("ambient"))
    amb.node().setColor((0.35, 0.35, 0.4, 1))
    base.render.setLight(sun)
    base.render.setLight(amb)
    base.render.setShaderAuto()
    base.setBackgroundColor(0.15, 0.16, 0.19, 1)
    base.disableMouse()
    lo, hi = root.getTightBounds()
    center = (lo + hi) / 2
    radius = (hi - lo).length() / 2
    base.camLens.setFov(math.degrees(2 * math.atan(math.tan(math.radians(17.5)) * size[0] / size[1])), 35)
    yaw, pitch, dist = math.radians(25), math.radians(25), 0.72 * radius / math.sin(math.radians(17.5))
    base.camera.setPos(center.x + dist * math.cos(pitch) * math.sin(yaw),
                       center.y - dist * math.cos(pitch) * math.cos(yaw), center.z + dist * math.sin(pitch))
    base.camera.lookAt(center)


def differs(a, b, step: int = 7) -> bool:
    """Whether two screenshots differ anywhere on a sparse grid of pixels."""
    for y in range(0, a.getYSize(), step):
        for x in range(0, a.getXSize(), step):
            if (a.getXel(x, y) - b.getXel(x, y)).length() > 0.05:
                return True
    return False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("--instances", type=int, default=100)
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="also write the last frame as a PNG")
    ap.add_argument("--software-skinning", action="store_true",
                    help="Panda3D's CPU vertex animation instead of hardware-animated vertices")
    ap.add_argument("--no-upright-fix", dest="upright_fix", action="store_false",
                    help="leave the loader's orientation (CesiumMan comes out upside down)")
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    configure(size, not args.software_skinning)
    from direct.showbase.ShowBase import ShowBase
    from panda3d.core import Filename, PNMImage

    base = ShowBase()
    build_scene(base, args, size)
    image, first = PNMImage(), PNMImage()
    times, cpu = [], []
    for k in range(args.frames + 10):
        start, start_cpu = time.perf_counter(), time.process_time()
        base.taskMgr.step()  # the animation update, cull and draw
        base.win.getScreenshot(image)  # the pixels back: the frame is finished
        if k == 0:
            first.copyFrom(image)
        if k >= 10:
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
    if args.out:
        image.write(Filename.fromOsSpecific(os.path.abspath(args.out)))
    gsg = base.win.getGsg()
    ms = np.array(times) * 1e3
    print(json.dumps({"engine": "panda3d", "model": os.path.basename(args.model), "instances": args.instances,
                      "size": args.size, "renderer": gsg.getDriverRenderer(),
                      "hardware_animated_vertices": not args.software_skinning,
                      # a self-check: do the characters move between the first and the last frame?
                      "animated": differs(first, image),
                      "ms_per_frame_median": round(float(np.median(ms)), 3),
                      "ms_per_frame_p95": round(float(np.percentile(ms, 95)), 3),
                      # CPU time of all the process's threads (llvmpipe's too): the work, whatever the load
                      "cpu_ms_per_frame_median": round(float(np.median(cpu)) * 1e3, 3)}))


if __name__ == "__main__":
    main()
