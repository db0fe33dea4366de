"""The saved page of a widget in a real browser (headless Chromium, WebGL2 on SwiftShader): it draws the
character, and at three times its silhouette matches ``viewer.render`` of the same pose from the same
camera (the widget's first camera is api.camera_for's: yaw 25, pitch 12, framing the clip's animated
bounds, at 480 x 360) with an intersection over union of at least 0.95; so does a palette streamed by
the Python-driven mode; morph weights move in both drivers; a late clip's scrubber spans its start to its
end; a new glb frees the old model and a closed view unhooks its handlers, frees the GPU side and its WebGL
context, and tells the kernel; the console stays clean. The page is opened from disk (file://): offline."""

from __future__ import annotations

import base64
import io
import time

import numpy as np
import pytest

import viewer
from tests.browser import console_errors
from tests.conftest import ROOT, shared_model

pytestmark = pytest.mark.usefixtures("bundle")
pytest.importorskip("anywidget", reason="the notebook extra is not installed (pip install -e '.[notebook]')")

SIZE = (480, 360)
BACKGROUND = (1.0, 0.0, 1.0)  # magenta: no character here wears it, the same bytes in both renderers
FRACTIONS = (0.15, 0.5, 0.85)  # of the first clip's span: the three times
CASES = {
    "skater": (lambda: ROOT / "assets" / "skater.glb", {}),
    "CesiumMan": (lambda: shared_model("gltf/khronos/CesiumMan.glb"), {}),
    "Xbot": (lambda: shared_model("gltf/threejs/Xbot.glb"), {}),
    "Xbot+01_01.bvh": (lambda: shared_model("gltf/threejs/Xbot.glb"),
                       {"motion": lambda: str(shared_model("bvh/01_01.bvh"))}),
}
IOU = {}  # (case, time) -> IoU, printed at the end of the module (pytest -s shows them)


def silhouette(image: np.ndarray) -> np.ndarray:
    """Pixels that are not the background."""
    bg = np.array(BACKGROUND) * 255
    return np.abs(image[..., :3].astype(float) - bg).sum(axis=-1) > 60


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def wait_ready(browser, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        state = browser.execute_script("return [document.body.dataset.ready, document.body.dataset.error]")
        if state[0] or state[1]:
            assert not state[1], state[1]
            return
        time.sleep(0.2)
    raise AssertionError("the page did not finish loading")


def page_image(browser) -> np.ndarray:
    from PIL import Image

    browser.execute_async_script("const done = arguments[0];"
                                 "requestAnimationFrame(() => requestAnimationFrame(() => done()));")
    png = browser.find_element("css selector", ".viewer-canvas").screenshot_as_png
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def set_trait(browser, name, value):
    browser.execute_script("window.viewerModel.set(arguments[0], arguments[1])", name, value)


@pytest.fixture(scope="module", params=list(CASES))
def case(request, tmp_path_factory):
    path, options = CASES[request.param]
    options = {k: v() for k, v in options.items()}
    character = viewer.load(path())
    widget = viewer.show(character, size=SIZE, playing=False, ground=False, background="#ff00ff", **options)
    page = tmp_path_factory.mktemp("page") / "widget.html"
    widget.save_html(page)
    yield request.param, character, widget, options, page
    widget.close()
    character.close()


def reference(character, widget, options, t) -> np.ndarray:
    pose = character.pose(widget.clip, time=t, loop=widget.loop, **options)
    return viewer.render(character, pose, size=SIZE, background=BACKGROUND, grid=False, shadow=False)


def times(widget) -> list[float]:
    info = widget.clip_info()
    return [info["start"] + f * info["length"] for f in FRACTIONS]


def test_the_saved_page_matches_viewer_render(browser, case):
    name, character, widget, options, page = case
    browser.get(page.as_uri())
    wait_ready(browser)
    for t in times(widget):
        set_trait(browser, "time", t)
        got, want = silhouette(page_image(browser)), silhouette(reference(character, widget, options, t))
        assert want.sum() > 1000, "the reference shows no character"
        IOU[(name, "browser", round(t, 3))] = score = iou(got, want)
        assert score >= 0.95, f"{name} at t={t:.3f}: IoU {score:.3f}"
    assert console_errors(browser) == []


def test_streamed_palettes_match_viewer_render(browser, case):
    # the Python-driven mode's bytes, handed to the page as the kernel would send them
    name, character, widget, options, page = case
    browser.get(page.as_uri())
    wait_ready(browser)
    set_trait(browser, "driver", "python")
    for t in times(widget)[1:2]:
        palette, _morph = widget.stream.frame(widget.clip, t)
        browser.execute_script("const raw = atob(arguments[0]); const b = new Uint8Array(raw.length);"
                               "for (let i = 0; i < raw.length; i++) b[i] = raw.charCodeAt(i);"
                               "window.viewerModel.set('palette', new DataView(b.buffer));",
                               base64.b64encode(palette).decode())
        got, want = silhouette(page_image(browser)), silhouette(reference(character, widget, options, t))
        IOU[(name, "python", round(t, 3))] = score = iou(got, want)
        assert score >= 0.95, f"{name} streamed at t={t:.3f}: IoU {score:.3f}"
    assert console_errors(browser) == []


def teardown_module():
    for key, value in sorted(IOU.items()):
        print("IoU", *key, f"{value:.4f}")


def test_the_controls_drive_the_traits(browser, tmp_path):
    # the page's model stands in for the kernel's: what a click or a drag sets is what Python reads back
    widget = viewer.show(ROOT / "assets" / "skater.glb", "walk", size=(320, 240), playing=True)
    page = tmp_path / "controls.html"
    widget.save_html(page)
    browser.get(page.as_uri())
    wait_ready(browser)
    get = "return window.viewerModel.get(arguments[0])"
    view_time = "return window.__viewerViews[0].time"
    t0 = browser.execute_script(view_time)
    time.sleep(0.5)
    assert browser.execute_script(view_time) != t0  # the mixer plays in the browser
    browser.find_element("css selector", ".viewer-play").click()
    assert browser.execute_script(get, "playing") is False
    paused = browser.execute_script(get, "time")
    assert abs(paused - browser.execute_script(view_time)) < 1e-9  # pausing sends the time back
    browser.execute_script("const s = document.querySelector('.viewer-scrub'); s.value = 0.75;"
                           "s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change'));")
    assert browser.execute_script(get, "time") == 0.75
    from selenium.webdriver.support.ui import Select

    Select(browser.find_element("css selector", ".viewer-clip")).select_by_value("idle")
    Select(browser.find_element("css selector", ".viewer-speed")).select_by_value("2")
    browser.find_element("css selector", ".viewer-skeleton").click()
    assert [browser.execute_script(get, k) for k in ("clip", "speed", "skeleton")] == ["idle", 2, True]
    assert console_errors(browser) == []


@pytest.fixture(scope="module")
def skater_page(tmp_path_factory):
    widget = viewer.show(ROOT / "assets" / "skater.glb", "walk", size=(160, 120), playing=True)
    page = tmp_path_factory.mktemp("skater") / "skater.html"
    widget.save_html(page)
    widget.close()
    return page


def test_a_view_tells_the_kernel_it_opened_and_closed(browser, skater_page):
    # the kernel's player streams only while a view shows the widget (ViewerWidget.streaming)
    browser.get(skater_page.as_uri())
    wait_ready(browser)
    opened = browser.execute_script("return window.viewerSent")
    assert [m["event"] for m in opened] == ["view"] and opened[0]["open"] is True
    browser.execute_script("window.viewerCleanup()")
    closed = browser.execute_script("return window.viewerSent")[-1]
    assert closed == {"event": "view", "id": opened[0]["id"], "open": False}
    assert console_errors(browser) == []


MEMORY = "const v = window.__viewerViews[0]; return v ? {...v.renderer.info.memory} : null"


def test_a_new_glb_frees_the_old_one(browser, skater_page):
    # set_options in the browser driver re-sends the glb: the page loads it and frees the previous model
    browser.get(skater_page.as_uri())
    wait_ready(browser)
    page_image(browser)
    first = browser.execute_script(MEMORY)
    assert first["geometries"] > 0
    for _ in range(3):
        browser.execute_async_script("const done = arguments[0]; window.__viewerViews[0].load().then(done);")
        page_image(browser)
    assert browser.execute_script(MEMORY) == first
    assert console_errors(browser) == []


def test_a_closed_view_lets_go_of_the_model_and_its_context(browser, skater_page):
    browser.get(skater_page.as_uri())
    wait_ready(browser)
    page_image(browser)
    view = "window.__closedView = window.__viewerViews[0];"
    browser.execute_script(view + "window.viewerCleanup();")
    hooked = browser.execute_script("return [...window.viewerListeners.values()].reduce((n, l) => n + l.length, 0)")
    assert hooked == 0  # the model's change handlers are gone with the view
    memory, lost = browser.execute_script("const r = window.__closedView.renderer;"
                                          "return [{...r.info.memory}, r.getContext().isContextLost()]")
    assert memory == {"geometries": 0, "textures": 0} and lost  # freed, and the WebGL context given back
    set_trait(browser, "camera", browser.execute_script("return window.viewerModel.get('camera')"))
    set_trait(browser, "time", 0.5)
    assert console_errors(browser) == []


def test_the_scrubber_spans_a_late_clip_from_its_start_to_its_end(browser, tmp_path):
    character = viewer.load(shared_model("gltf/threejs/Xbot.glb"))
    widget = viewer.show(character, "sad_pose", size=(160, 120), playing=True)
    info = widget.clip_info()
    page = tmp_path / "sad.html"
    widget.save_html(page)
    widget.close()
    browser.get(page.as_uri())
    wait_ready(browser)
    span = browser.execute_script("const s = document.querySelector('.viewer-scrub'); return [s.min, s.max]")
    assert [float(x) for x in span] == pytest.approx([info["start"], info["end"]], abs=1e-9)
    seen = []
    for _ in range(10):
        seen.append(browser.execute_script("return window.__viewerViews[0].time"))
        time.sleep(0.02)
    assert info["start"] - 1e-6 <= min(seen) and max(seen) <= info["end"] + 1e-6
    assert console_errors(browser) == []


INFLUENCES = ("const out = []; window.__viewerViews[0].gltf.scene.traverse((o) => {"
              "if (o.morphTargetInfluences) out.push(...o.morphTargetInfluences); }); return out")


def set_bytes(browser, name, data: bytes):
    browser.execute_script("const raw = atob(arguments[1]); const b = new Uint8Array(raw.length);"
                           "for (let i = 0; i < raw.length; i++) b[i] = raw.charCodeAt(i);"
                           "window.viewerModel.set(arguments[0], new DataView(b.buffer));",
                           name, base64.b64encode(data).decode())


def test_morph_weights_move_in_both_drivers(browser, tmp_path):
    # AnimatedMorphCube: morph targets, no skin; the exporter bakes weights channels the mixer plays, and
    # the Python driver's streamed weights move the targets though the (empty) palette never changes
    path = next(shared_model("gltf/khronos/AnimatedMorphCube").glob("*.gltf"))
    character = viewer.load(path)
    widget = viewer.show(character, size=(160, 120), playing=False)
    page = tmp_path / "morph.html"
    widget.save_html(page)
    browser.get(page.as_uri())
    wait_ready(browser)
    for t in times(widget)[:2]:
        set_trait(browser, "time", t)
        want = np.asarray(character.pose(widget.clip, time=t, loop="loop").morph_weights).ravel()
        np.testing.assert_allclose(browser.execute_script(INFLUENCES), want, atol=1e-4)
    set_trait(browser, "driver", "python")
    for t in (0.3, 2.0):
        _palette, morph = widget.stream.frame(widget.clip, t)
        set_bytes(browser, "morph", morph)
        np.testing.assert_allclose(browser.execute_script(INFLUENCES), np.frombuffer(morph, np.float32), atol=1e-6)
    widget.close()
    assert console_errors(browser) == []
