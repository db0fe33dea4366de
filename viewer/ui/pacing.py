"""When the window may sleep: paused, with the scene drawn and shown again (app.scene_key the same),
no playblast recording and no input for a few frames, the loop waits for the next event (at most
IDLE_WAIT_S) instead of redrawing the panel as fast as it can (a paused window burnt a full core at
25-38 fps). Any input (the window's callbacks call ``input``) draws at full rate again.

No imgui here: the app asks ``wait_s`` before each frame and passes it to render.window.Window.wait.
"""

from __future__ import annotations

IDLE_WAIT_S = 0.1  # the longest sleep: notices, tooltips and the caret still update at 10 fps
SETTLE_FRAMES = 8  # frames at full rate after the last input or change (hover highlights, fades)


class Pacing:
    def __init__(self):
        self.quiet = 0  # frames in a row with nothing changing and no input

    def input(self, *_event) -> None:
        """A window event (key, mouse, scroll, resize, focus): draw at full rate again."""
        self.quiet = 0

    def after_frame(self, still: bool) -> None:
        """``still``: this frame changed nothing (paused, the same scene, nothing recording)."""
        self.quiet = self.quiet + 1 if still else 0

    def wait_s(self) -> float:
        """How long the next frame may wait for an event: 0 (poll and draw at once) or IDLE_WAIT_S."""
        return IDLE_WAIT_S if self.quiet > SETTLE_FRAMES else 0.0
