"""Panda3D drawing one character, framed as `viewer shot` / `viewer bench MODEL --render` frame it.

    python tools/peer_bench/panda3d_frame_bench.py MODEL.glb [--look auto|pbr] [--msaa N] [--frames F]

Run with a Python that has panda3d, panda3d-gltf and panda3d-simplepbr (tools/peer_bench/README.md;
panda3d-gltf installs simplepbr). One Actor looping its first clip, hardware skinning, 1280x720,
an offscreen buffer on Panda3D's EGL pipe (p3headlessgl: Mesa llvmpipe here, like the viewer),
a 35 degree vertical field of view at yaw 25, pitch 12, the bounding sphere framed with the
viewer's margin. Looks:

- ``auto``: Panda3D's shader generator (per-pixel key + ambient light), the peer of ``--look fast``;
- ``pbr``: panda3d-simplepbr (metallic-roughness, the key light, its HDR buffer and tone map pass),
  the peer of ``--look pbr``. simplepbr has no built-in environment, so its IBL term is empty,
  and a shadow-casting light crashes Panda3D's headless EGL pipe here, so it draws no shadow:
  the figure favours Panda3D.

``--msaa N`` asks for a multisampled framebuffer; with the ``auto`` look Panda3D's headless
offscreen buffer here comes out pixel-identical to no MSAA (checked on CesiumMan), so only
``--look pbr`` (simplepbr's own multisampled buffer) antialiases. simplepbr's hardware skinning
also distorts CesiumMan here (its frames still cost what they cost).

The timed part is one whole frame: the animation update, culling, the draws and reading the
pixels back, as `viewer bench --render --readback` does. Prints one JSON line.
"""

import argparse
import json
import math
import os
import time

import numpy as np
from panda3d.core import loadPrcFileData


def configure(size, msaa):
    loadPrcFileData("", f"""
window-type offscreen
load-display p3headlessgl
aux-display pandagl
win-size {size[0]} {size[1]}
framebuffer-multisample {1 if msaa > 1 else 0}
{f"multisamples {msaa}" if msaa > 1 else ""}
hardware-animated-vertices true
basic-shaders-only false
sync-video false
audio-library-name null
notify-level {os.environ.get("PANDA_NOTIFY", "fatal")}
""")


def light(base, look, msaa):
    from panda3d.core import AmbientLight, DirectionalLight

    sun = base.render.attachNewNode(DirectionalLight("key"))
    sun.setHpr(30, -50, 0)
    base.render.setLight(sun)
    if look == "pbr":
        import simplepbr

        # no shadow map: a shadow-casting light segfaults Panda3D 1.10.16's headless EGL pipe here
        simplepbr.init(msaa_samples=msaa if msaa > 1 else 0, enable_shadows=False)
        return
    amb = base.render.attachNewNode(AmbientLight("ambient"))
    amb.node().setColor((0.35, 0.35, 0.4, 1))
    base.render.setLight(amb)
    base.render.setShaderAuto()


def frame(base, actor, size, yaw=25.0, pitch=12.0, fov_y=35.0, margin=1.12):
    """The viewer's OrbitCamera.frame: the bounding sphere of the rest pose's tight bounds fits the
    view (Panda3D is Z-up). Called before the clip plays: with hardware skinning the CPU-side
    bounds of a playing Actor do not follow the drawn mesh."""
    lo, hi = actor.getTightBounds(base.render)
    center, radius = (lo + hi) / 2, max((hi - lo).length() / 2, 1e-3)
    aspect = size[0] / size[1]
    base.camLens.setFov(2 * math.degrees(math.atan(math.tan(math.radians(fov_y) / 2) * aspect)), fov_y)
    half = math.radians(fov_y) / 2
    dist = margin * radius / math.sin(min(half, math.atan(math.tan(half) * aspect)))
    base.camLens.setNearFar(max(dist - 4 * radius, dist * 0.01), dist + 8 * radius)
    y, p = math.radians(yaw), math.radians(pitch)
    # the viewer's front is +Z (Y-up), Panda3D's -Y (Z-up): its eye at (sin yaw, -cos yaw) around
    base.camera.setPos(center.x + dist * math.cos(p) * math.sin(y), center.y - dist * math.cos(p) * math.cos(y),
                       center.z + dist * math.sin(p))
    base.camera.lookAt(center)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model")
    ap.add_argument("--look", default="auto", choices=["auto", "pbr"])
    ap.add_argument("--msaa", type=int, default=0)
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=10)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--out", default=None, help="also write the last frame as a PNG")
    ap.add_argument("--roll", type=float, default=0.0,
                    help="degrees about the view axis: 180 for CesiumMan, which panda3d-gltf stands on its head")
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    configure(size, args.msaa)
    from direct.actor.Actor import Actor
    from direct.showbase.ShowBase import ShowBase
    from panda3d.core import Filename, PNMImage
    from panda3d_render_bench import differs  # run as a script: its folder is on the path

    base = ShowBase()
    actor = Actor(Filename.fromOsSpecific(os.path.abspath(args.model)))
    actor.reparentTo(base.render)
    actor.setR(args.roll)
    base.setBackgroundColor(0.15, 0.16, 0.19, 1)
    base.disableMouse()
    frame(base, actor, size)
    anims = actor.getAnimNames()
    if anims:
        actor.loop(anims[0])
    light(base, args.look, args.msaa)
    image, first = PNMImage(), PNMImage()
    times = []
    for k in range(args.warmup + args.frames):
        start = time.perf_counter()
        base.taskMgr.step()  # the animation update, cull and draw
        base.win.getScreenshot(image)  # the pixels back: the frame is finished
        if k >= args.warmup:
            times.append(time.perf_counter() - start)
        if k == args.warmup:
            first.copyFrom(image)
    if args.out:
        image.write(Filename.fromOsSpecific(os.path.abspath(args.out)))
    ms = np.array(times) * 1e3
    print(json.dumps({"engine": "panda3d", "look": args.look, "model": os.path.basename(args.model),
                      "size": args.size, "msaa": args.msaa, "renderer": base.win.getGsg().getDriverRenderer(),
                      "hardware_animated_vertices": True, "frames": args.frames,
                      # a self-check: does the character move between the first and the last frame?
                      "animated": differs(first, image),
                      "ms_per_frame_median": round(float(np.median(ms)), 3),
                      "ms_per_frame_p95": round(float(np.percentile(ms, 95)), 3)}))


if __name__ == "__main__":
    main()
