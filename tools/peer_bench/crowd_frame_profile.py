"""Where a crowd frame's CPU time goes: each stage of `viewer bench MODEL --render --instances N`
timed apart, as CPU time over all the process's threads (llvmpipe's included), minimum of R runs.

    .venv/bin/python tools/peer_bench/crowd_frame_profile.py [MODEL] [--instances N] [--repeats R]

CPU time, not wall time: on a machine shared with other programs the wall time mostly measures
the neighbours; the CPU time is the work this frame asks for.
"""

import argparse
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from viewer.cli.crowd import camera_for, options_for
from viewer.cli.crowd_options import build_crowd
from viewer.io import load
from viewer.render.crowd_renderer import HeadlessCrowd

ROOT = Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model", nargs="?", default=str(ROOT.parent / "shared/models/gltf/khronos/CesiumMan.glb"))
    ap.add_argument("--instances", type=int, default=100)
    ap.add_argument("--repeats", type=int, default=8)
    args = ap.parse_args()
    n, size = args.instances, (1280, 720)
    opts = SimpleNamespace(instances=n, seed=0, spacing=None, scatter=False, clip=None, no_shake=False, threads=None,
                           backend="auto", interp="auto", shake=None, shake_set=[], yaw=25.0, pitch=25.0,
                           distance=None, no_grid=False, background="0.15,0.16,0.19")
    crowd = build_crowd(opts, load(args.model))
    aspect = size[0] / size[1]
    cam, options = camera_for(opts, crowd, aspect), options_for(opts)
    view = HeadlessCrowd(crowd.model, size, n, 0)
    r, ctx = view.renderer, view.ctx
    vp = cam.view_projection(aspect)
    visible = crowd.visible(vp)
    palettes = crowd.animation.palettes(0.3, visible)

    def cpu_ms(f):
        f()
        ctx.finish()
        best = np.inf
        for _ in range(args.repeats):
            start = time.process_time()
            f()
            ctx.finish()
            best = min(best, time.process_time() - start)
        return round(best * 1e3, 2)

    def skin(prims):
        def run():
            view.target.use()
            r.upload(palettes)
            r.palette.use(0)
            for p in prims:
                p.skin(len(visible))
        return run

    options.grid = False
    stages = {
        "cull": lambda: crowd.visible(vp),
        "pose (kernel + placement)": lambda: crowd.animation.palettes(0.3, visible),
        "palette upload": lambda: r.upload(palettes),
        "clear": lambda: (view.target.use(), ctx.clear(0.1, 0.1, 0.1, 1.0)),
        "grid": lambda: (view.target.use(), r.base._draw_grid(vp, crowd.lo, crowd.hi)),
        "readback": view.read_rgb,
        "skinning pass, full meshes": skin(r.prims),
        "skinning pass, coarse meshes": skin(r.lod_prims),
        "frame without grid, full meshes": lambda: view.draw(palettes, cam, options, None, near=len(visible)),
        "frame without grid, coarse meshes": lambda: view.draw(palettes, cam, options, None, near=0),
    }
    print(f"{crowd.model.path.name} x {n} ({len(visible)} visible) at {size[0]}x{size[1]} on "
          f"{ctx.info.get('GL_RENDERER', '?')}: CPU ms, minimum of {args.repeats}")
    for name, f in stages.items():
        print(f"  {name:36s} {cpu_ms(f):8.2f}")
    view.release()


if __name__ == "__main__":
    main()
