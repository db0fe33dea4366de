"""The shader's image and the --cpu-skinning image of the same frame agree.

Tolerance: a pixel may differ by at most 8 of 255 per channel (float rounding
moves a few edge pixels by one rasterisation step), and at most 0.2% of the
pixels may exceed that.
"""

import numpy as np
import pytest

from tests.conftest import shared_model
from viewer import resources
from viewer.anim.bounds import animated_bounds
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.render.camera import OrbitCamera
from viewer.render.headless import HeadlessView
from viewer.render.renderer import RenderOptions

PIXEL = 8
FRACTION = 0.002


def both(gl, model, clip, t, **opts):
    lo, hi = animated_bounds(model, clip)
    cam = OrbitCamera().frame(lo, hi, 4 / 3)
    pose = evaluate(model.skeleton, model.skins, clip, [t])
    view = HeadlessView(model, (320, 240), samples=0, ctx=gl)
    gpu = view.render(pose, cam, RenderOptions(**opts), ground=(lo, hi))
    cpu = view.render(pose, cam, RenderOptions(cpu_skinning=True, **opts), ground=(lo, hi))
    gpu_again = view.render(pose, cam, RenderOptions(**opts), ground=(lo, hi))
    view.release()
    return gpu, cpu, gpu_again


@pytest.mark.parametrize("skinning", ["lbs", "dqs"])
def test_bundled_character(gl, skinning):
    model = load(resources.bundled_character())
    gpu, cpu, again = both(gl, model, model.clip("walk"), 0.3, skinning=skinning)
    bad = (np.abs(gpu.astype(int) - cpu.astype(int)).max(2) > PIXEL).mean()
    assert bad <= FRACTION
    assert (gpu != options_background(gpu)).any()  # something was drawn
    np.testing.assert_array_equal(gpu, again)  # the CPU path restored the bind-pose buffers


def test_cesiumman(gl):
    model = load(shared_model("gltf/khronos/CesiumMan.glb"))
    gpu, cpu, _ = both(gl, model, model.clips[0], 0.7, max_influences=2)
    bad = (np.abs(gpu.astype(int) - cpu.astype(int)).max(2) > PIXEL).mean()
    assert bad <= FRACTION


def options_background(img):
    return img[0, 0]
