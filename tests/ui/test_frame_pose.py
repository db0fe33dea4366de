"""F frames the pose in the 3D view (issue 25): the box fits the viewport right of the panel and
above the timeline, not the window's shape (a wide panel left a narrow view that cut a low, wide
figure's feet off at the sides)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from tests.ui.inprocess_app import windowless_app
from tests.xwindow import BUNDLED
from viewer.io import load
from viewer.render.camera import OrbitCamera


def test_the_framed_box_fits_the_view_not_the_window(monkeypatch, tmp_path):
    app = windowless_app(monkeypatch, tmp_path, load(BUNDLED))
    app.window = SimpleNamespace(framebuffer_size=lambda: (1280, 720), size=lambda: (1280, 720))
    view = app.session.view
    view.panel_width, view.timeline_height, view.menu_height = 860.0, 140.0, 19.0  # a wide panel
    app.session.camera = OrbitCamera(yaw=25.0, pitch=12.0)
    lo, hi = np.array([-1.0, 0.0, -1.0]), np.array([1.0, 0.4, 1.0])  # low and wide: a spider, its feet out
    app.session.frame_camera((lo, hi))  # the session frames for the window's 3D view (App.view_aspect)
    _, _, w, h = app.viewports(1)[0]
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    clip = corners @ app.session.camera.view_projection(w / h).T
    ndc = clip[:, :2] / clip[:, 3:]
    assert np.abs(ndc).max() < 1.0, ndc  # every corner, the feet's included, inside the view
