"""Golden screenshots: fixed (model, clip, time, camera, size) shots against committed PNGs.

A pixel fails when any channel differs by more than THRESHOLD (of 255); a shot
fails when more than MAX_FAILING of its pixels fail. On failure the actual,
expected and diff images are written to tests/_failures/. After an intended
change of the renderer, regenerate with `make goldens`
(pytest tests/render/test_goldens.py --update-goldens).
"""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.conftest import ROOT, SHARED_MODELS, run_cli

GOLDENS = Path(__file__).parent / "goldens"
FAILURES = ROOT / "tests" / "_failures"
THRESHOLD = 24
MAX_FAILING = 0.005
BUNDLED = ROOT / "assets" / "skater.glb"

SHOTS = {
    "skater_walk": (BUNDLED, ["--clip", "walk", "--time", "0.4"]),
    "skater_ride_skeleton": (BUNDLED, ["--clip", "ride", "--time", "1.0", "--yaw", "-35", "--skeleton"]),
    "skater_wave_dqs": (BUNDLED, ["--clip", "wave", "--time", "1.2", "--skinning", "dqs", "--yaw", "0"]),
    "cesiumman": (SHARED_MODELS / "gltf/khronos/CesiumMan.glb", ["--time", "0.5"]),
    "riggedfigure": (SHARED_MODELS / "gltf/khronos/RiggedFigure.glb", ["--time", "0.6", "--yaw", "60"]),
    "boxanimated": (SHARED_MODELS / "gltf/khronos/BoxAnimated.glb", ["--time", "1.2", "--pitch", "25"]),
    "tiny_x": (SHARED_MODELS / "x/tiny.x", ["--time", "0.4", "--yaw", "-20"]),
    # the fast look (lit.frag) and the PBR look's other tone map
    "cesiumman_fast": (SHARED_MODELS / "gltf/khronos/CesiumMan.glb", ["--time", "0.5", "--look", "fast"]),
    "skater_walk_aces": (BUNDLED, ["--clip", "walk", "--time", "0.4", "--tone-map", "aces", "--exposure", "0.5"]),
}


def compare_images(actual: np.ndarray, expected: np.ndarray):
    if actual.shape != expected.shape:
        return 1.0, None
    diff = np.abs(actual.astype(int) - expected.astype(int)).max(axis=2)
    return float((diff > THRESHOLD).mean()), diff


@pytest.mark.parametrize("name", sorted(SHOTS))
def test_golden(name, tmp_path, request):
    model, args = SHOTS[name]
    if not model.exists():
        pytest.skip(f"{model} is absent (../shared/models not here)")
    out = tmp_path / f"{name}.png"
    r = run_cli("shot", model, "--size", "480x360", "--out", out, *args)
    assert r.returncode == 0, r.stderr
    actual = np.asarray(Image.open(out).convert("RGB"))
    golden = GOLDENS / f"{name}.png"
    if request.config.getoption("--update-goldens"):
        GOLDENS.mkdir(exist_ok=True)
        Image.fromarray(actual).save(golden)
        return
    assert golden.exists(), f"no golden {golden.name}; run `make goldens`"
    expected = np.asarray(Image.open(golden).convert("RGB"))
    failing, diff = compare_images(actual, expected)
    if failing > MAX_FAILING:
        FAILURES.mkdir(parents=True, exist_ok=True)
        Image.fromarray(actual).save(FAILURES / f"{name}_actual.png")
        Image.fromarray(expected).save(FAILURES / f"{name}_expected.png")
        if diff is not None:
            Image.fromarray(np.clip(diff * 4, 0, 255).astype(np.uint8)).save(FAILURES / f"{name}_diff.png")
    assert failing <= MAX_FAILING, (f"{name}: {failing:.2%} of pixels differ by more than {THRESHOLD} "
                                    f"(allowed {MAX_FAILING:.2%}); see {FAILURES}")


def test_the_comparison_catches_a_change():
    a = np.zeros((100, 100, 3), np.uint8)
    b = a.copy()
    b[:10, :10] = 200  # 1% of the pixels
    assert compare_images(a, a)[0] == 0.0
    assert compare_images(a, b)[0] == pytest.approx(0.01)
