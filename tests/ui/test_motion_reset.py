"""Opening another model after a retarget (issue 25, item 7): the motion settings and the "load
motion..." path were the last rig's; what the engine finds playing (no legs to lock) is a notice."""

from __future__ import annotations

from tests.conftest import shared_model
from tests.ui.inprocess_app import windowless_app
from tests.xwindow import BUNDLED
from viewer.io import load
from viewer.playback.state import MotionSettings
from viewer.ui import motion_panel


def test_another_model_starts_with_fresh_motion_settings(monkeypatch, tmp_path):
    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED))
    motion_panel._MEMORY["path"] = str(shared_model("bvh/01_01.bvh"))
    app.load_motion(motion_panel._MEMORY["path"])
    m = app.engine.state.motion
    m.foot_lock, m.root_motion, m.follow = 1.0, "in-place", True
    app.open(str(shared_model("gltf/threejs/RobotExpressive.glb")))
    assert app.engine.state.motion == MotionSettings(follow=True)  # the camera's follow is the user's
    assert motion_panel._MEMORY["path"] == ""


def test_the_engines_warnings_are_notices_once(monkeypatch, tmp_path):
    from viewer.ui.notify import engine_warnings

    app = windowless_app(monkeypatch, tmp_path, load(shared_model("gltf/threejs/RobotExpressive.glb")))
    app.engine.state.motion.foot_lock = 1.0
    app.engine.evaluate(0.1)
    seen = engine_warnings(app.view, app.model.path.name, app.engine.warnings, set())
    texts = [n[1] for n in app.view.notices]
    assert "warning: RobotExpressive.glb: foot lock: no leg with a thigh, shin and foot found in this skeleton" \
        in texts
    app.view.notices.clear()  # dismissed
    engine_warnings(app.view, app.model.path.name, app.engine.warnings, seen)
    assert app.view.notices == []
