"""The README's Python API example, run as written (from the repo root, where its paths point)."""

import os
import re
import subprocess
import sys

from tests.conftest import ROOT


def python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, re.S)


def test_the_readme_api_example_runs():
    blocks = python_blocks((ROOT / "README.md").read_text())
    example = next(b for b in blocks if "viewer.render(" in b)
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    r = subprocess.run([sys.executable, "-c", example], cwd=ROOT, capture_output=True, text=True, timeout=120,
                       env=env)
    assert r.returncode == 0, r.stderr
    assert "'walk'" in r.stdout and "(26, 4, 4)" in r.stdout


def test_import_viewer_is_cheap():
    code = ("import sys, viewer; heavy = [m for m in ('numba', 'moderngl', 'glfw', 'imgui_bundle', 'PIL') "
            "if m in sys.modules]; print(heavy)")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr


def test_a_pose_renders_itself_for_notebooks():
    import viewer

    model = viewer.load(ROOT / "assets" / "skater.glb")
    pose = model.pose("wave", 1.0, speed=1.0, blend=("idle", 0.25))
    png = pose._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    from io import BytesIO

    from PIL import Image

    assert Image.open(BytesIO(png)).size == (640, 480)


def test_unknown_options_and_clips_are_one_line_errors():
    import pytest

    import viewer
    from viewer.errors import ModelError, UsageError

    model = viewer.load(ROOT / "assets" / "skater.glb")
    with pytest.raises(UsageError, match="unknown option"):
        model.pose(0, 0.1, wobble=3)
    with pytest.raises(ModelError, match="no clip named 'moonwalk'"):
        model.pose("moonwalk")
    with pytest.raises(ModelError, match="no clip named 'moonwalk'"):
        model.pose("walk", crossfade="moonwalk")


def test_viewer_render_stays_the_function_once_the_render_package_is_imported():
    import viewer
    import viewer.render.renderer  # noqa: F401  (the package of the same name, imported by any render)

    character = viewer.load(ROOT / "assets" / "skater.glb")
    pose = character.pose(clip=0, time=0.5)
    for _ in range(2):
        assert viewer.render(character, pose, size=(64, 48)).shape == (48, 64, 3)
    from viewer.render.renderer import RenderOptions

    assert viewer.render.renderer.RenderOptions is RenderOptions
