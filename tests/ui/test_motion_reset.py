"""Opening another model after a retarget (issue 25, item 7): the motion settings and the "load
motion..." path were the last rig's; what the engine finds playing (no legs to lock) is a notice."""

from __future__ import annotations

from tests.conftest import shared_model
from tests.ui.inprocess_app import windowless_session
from tests.xwindow import BUNDLED
from viewer.io import load
from viewer.playback.state import MotionSettings
from viewer.ui import motion_panel


def test_another_model_starts_with_fresh_motion_settings(monkeypatch, tmp_path):
    session = windowless_session(monkeypatch, tmp_path, load(BUNDLED))
    motion_panel._MEMORY["path"] = str(shared_model("bvh/01_01.bvh"))
    session.load_motion(motion_panel._MEMORY["path"])
    m = session.engine.state.motion
    m.foot_lock, m.root_motion, m.follow = 1.0, "in-place", True
    session.open(str(shared_model("gltf/threejs/RobotExpressive.glb")))
    assert session.engine.state.motion == MotionSettings(follow=True)  # the camera's follow is the user's
    assert motion_panel._MEMORY["path"] == ""


def test_the_engines_warnings_are_notices_once(monkeypatch, tmp_path):
    from viewer.ui.notify import engine_warnings

    session = windowless_session(monkeypatch, tmp_path, load(shared_model("gltf/threejs/RobotExpressive.glb")))
    session.engine.state.motion.foot_lock = 1.0
    session.engine.evaluate(0.1)
    seen = engine_warnings(session.view, session.model.path.name, session.engine.warnings, set())
    texts = [n[1] for n in session.view.notices]
    assert "warning: RobotExpressive.glb: foot lock: no leg with a thigh, shin and foot found in this skeleton" \
        in texts
    session.view.notices.clear()  # dismissed
    engine_warnings(session.view, session.model.path.name, session.engine.warnings, seen)
    assert session.view.notices == []
