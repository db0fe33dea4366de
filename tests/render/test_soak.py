"""Memory soak: load / pose / render / close cycles in one process keep resident memory flat and
leave no GL object of a closed model behind (RenderDoc's Repeat_Load test in miniature).

The models: the bundled skater, synthetic files of each renderer path (a skinned chain, morph
targets with eight influences, the file's tangents and a normal map, textured PBR materials, a
bare BVH skeleton) and, where ../shared/models is present, the six models of tools/soak.py.
``tools/soak.py --cycles 1000`` is the long run behind the README's figures.
"""

from __future__ import annotations

import gc
import sys
from pathlib import Path

import moderngl
import numpy as np
import pytest

import viewer
from tests.conftest import ROOT, SHARED_MODELS
from tests.render.material_models import material_grid
from tests.render.models import chain_model, morph_chain_model, tangent_chain_model

# what the Context makes that holds GL memory (a renderer uses these; the rest is there for safety)
CREATORS = ("buffer", "texture", "depth_texture", "texture_array", "texture3d", "texture_cube", "renderbuffer",
            "depth_renderbuffer", "framebuffer", "vertex_array", "program", "sampler", "query")
SHARED = ("gltf/khronos/CesiumMan.glb", "gltf/threejs/Xbot.glb", "x/tiny.x", "fbx/mixamo.fbx",
          "bvh/01_01.bvh", "gltf/threejs/Horse.glb")
BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 8 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.1
0 0 0 0 0 0 0 0 0
0 1 0 10 0 5 20 0 0
0 2 0 20 0 10 40 0 0
"""


@pytest.fixture
def made(gl, monkeypatch) -> dict:
    """Every GL object the context makes from here on (id -> object), kept alive by this dict so
    that one dropped without release is still seen as not released."""
    objects = {}
    for name in CREATORS:
        original = getattr(moderngl.Context, name, None)
        if original is None:
            continue

        def record(self, *args, _original=original, **kwargs):
            obj = _original(self, *args, **kwargs)
            objects[id(obj)] = obj
            return obj

        monkeypatch.setattr(moderngl.Context, name, record)
    return objects


def live(objects: dict) -> list:
    """The recorded GL objects not released yet."""
    return [o for o in objects.values() if not isinstance(o.mglo, moderngl.InvalidObject)]


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory) -> list[Path]:
    """The bundled character and one small file per renderer path."""
    folder = tmp_path_factory.mktemp("soak")
    chain_model(12, twist=1.0, path=folder / "chain.glb")
    morph_chain_model(folder / "morph.glb")
    tangent_chain_model(folder / "tangents.glb")
    rng = np.random.default_rng(3)
    image = rng.integers(0, 255, (32, 32, 4), dtype=np.uint8)
    material_grid(folder / "materials.glb", [{"base_image": image, "mr_image": image, "roughness": 0.3},
                                             {"alpha_mode": "BLEND", "base": (1, 0.5, 0.2, 0.5)}])
    (folder / "mocap.bvh").write_text(BVH)
    return [ROOT / "assets" / "skater.glb", *(folder / n for n in ("chain.glb", "morph.glb", "tangents.glb",
                                                                  "materials.glb", "mocap.bvh"))]


def shared_models() -> list[Path]:
    """The six models of tools/soak.py, or none where ../shared/models is absent."""
    paths = [SHARED_MODELS / rel for rel in SHARED]
    return paths if all(p.exists() for p in paths) else []


def cycle(path: Path, k: int, size=(96, 72)) -> None:
    with viewer.load(path) as character:
        pose = character.pose(time=0.15 * (k % 7))
        image = viewer.render(character, pose, size=size)
        assert image.shape == (size[1], size[0], 3)


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) / 1024 for line in f if line.startswith("VmRSS:"))


def test_a_closed_character_leaves_no_gl_object(made, synthetic):
    for k, path in enumerate(synthetic + shared_models()[:3]):
        with viewer.load(path) as character:
            pose = character.pose(time=0.2)
            for size in ((64, 48), (80, 60)):  # two views, both released by close
                viewer.render(character, pose, size=size)
            viewer.render(character, pose, size=(64, 48), look="fast", skinning="dqs", cpu_skinning=k % 2 == 1)
            assert live(made), "the renders made GL objects"
        assert live(made) == [], f"{path.name}: {len(live(made))} GL objects outlive close()"


def test_a_dropped_character_releases_its_gl_objects_when_collected(made, synthetic):
    character = viewer.load(synthetic[0])
    viewer.render(character, character.pose(time=0.3), size=(64, 48))
    assert live(made)
    del character
    gc.collect()
    assert live(made) == []


def test_a_character_keeps_a_few_views_and_renders_again_after_close(made, synthetic):
    from viewer.api import MAX_VIEWS

    character = viewer.load(synthetic[1])
    pose = character.pose(time=0.3)
    first = viewer.render(character, pose, size=(64, 48))
    one_view = len(live(made))
    for w in range(80, 80 + 16 * (MAX_VIEWS + 3), 16):
        viewer.render(character, pose, size=(w, 48))
    assert len(character._views) == MAX_VIEWS  # the least recently used were released
    assert len(live(made)) == MAX_VIEWS * one_view
    character.close()
    assert live(made) == []
    np.testing.assert_array_equal(viewer.render(character, pose, size=(64, 48)), first)
    character.close()
    assert live(made) == []


def test_a_headless_crowd_releases_everything(made, synthetic):
    from viewer.io import load
    from viewer.render.crowd_renderer import HeadlessCrowd

    model = load(synthetic[1])
    with HeadlessCrowd(model, (64, 48), capacity=4, samples=0) as crowd:
        assert crowd.renderer.prims
    assert live(made) == []


def test_a_view_that_fails_half_way_releases_what_it_made(made, synthetic, monkeypatch):
    from viewer.io import load
    from viewer.render import renderer
    from viewer.render.headless import HeadlessView

    model = load(synthetic[4])  # textured materials: meshes, palettes and textures are up by then

    def fail(*args, **kwargs):
        raise MemoryError("the line overlay's buffer")

    monkeypatch.setattr(renderer, "LineBatch", fail)
    with pytest.raises(MemoryError):
        HeadlessView(model, (64, 48), samples=4)
    assert made and live(made) == []


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_resident_memory_stays_flat_over_load_render_cycles(gl, synthetic):
    """Two rounds of warm-up (allocator pools, shader compiles, the studio's IBL), then four more:
    the end within 1.25x of the warmed-up level (before, each model rendered kept an EGL context
    and its uploads: ~14 MB a model)."""
    models = synthetic + shared_models()
    k = 0
    for _ in range(2):
        for path in models:
            cycle(path, k)
            k += 1
    gc.collect()
    warm = rss_mb()
    for _ in range(4):
        for path in models:
            cycle(path, k)
            k += 1
    gc.collect()
    end = rss_mb()
    assert end <= 1.25 * warm, f"resident {warm:.0f} MB after warm-up, {end:.0f} MB after {k} cycles"


class _Window:
    """What opening a model asks of the window: its size and title."""

    def framebuffer_size(self) -> tuple[int, int]:
        return (320, 240)

    def size(self) -> tuple[int, int]:  # window pixels, the framebuffer's here (F frames the 3D view)
        return (320, 240)

    def set_title(self, title: str) -> None:
        self.title = title


def _app_on(gl, model):
    """The window's App without a window: its session's model-open path, the renderer made on the headless context."""
    from viewer.app import App
    from viewer.render.renderer import ModelRenderer
    from viewer.session import SessionOptions, ViewerSession

    app = App.__new__(App)
    app.ctx, app.window, app.renderer = gl, _Window(), ModelRenderer(gl, model)
    app.session = ViewerSession(model, options=SessionOptions(keep=False), aspect=app.view_aspect)
    app.session.opened.append(app._model_opened)  # as App.__init__ listens
    return app


@pytest.mark.slow
def test_the_window_opening_the_next_model_releases_the_old_ones(gl, made, synthetic, tmp_path, monkeypatch):
    from viewer.io import load
    from viewer.render.offscreen import Offscreen
    from viewer.render.renderer import RenderOptions

    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path))  # the recent-files list
    target = Offscreen(gl, (64, 48), 0)  # the window's framebuffer, here
    mine = {id(o) for o in live(made)}
    models = synthetic + shared_models()
    app = _app_on(gl, load(models[0]))

    def draw() -> set[int]:
        target.use()
        s = app.session
        app.renderer.draw(s.engine.evaluate(0.1), s.camera, 4 / 3, RenderOptions(), ground=s.bounds)
        return {id(o) for o in live(made)} - mine

    first = draw()
    for path in models[1:] + models[:1]:
        before = {id(o) for o in live(made)} - mine
        app.session.open(str(path))
        assert app.session.model.path == path, "the model did not open"
        now = draw()
        assert not before & now, f"opening {path.name}: {len(before & now)} GL objects of the last model remain"
    assert len(now) == len(first)  # the first model again: as many objects as the first time
    app.renderer.release()
    target.release()
    assert live(made) == []
