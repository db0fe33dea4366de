"""Undo / redo of panel edits (Ctrl+Z, Ctrl+Shift+Z or Ctrl+Y).

After every frame in which no widget is being edited, the editable state (the
AnimState but its clock and scheduled triggers, and the view settings a session keeps) is compared with
the last one; a difference is one step. A slider dragged over many frames is one
step: it is recorded when the drag ends. Playing, scrubbing and the camera are not
edits.
"""

from __future__ import annotations

import dataclasses
import json

from . import session_file as session

CLOCK = ("time", "playing", "triggers")  # moved by playback and events, not by edits (and costly to compare)
LIMIT = 200
SETTLE_FRAMES = 3  # the first frames' sliders round values to float32: not an edit


def snapshot(state, view) -> str:
    d = dataclasses.asdict(state)
    for k in CLOCK:
        d.pop(k, None)
    d["view"] = {k: getattr(view, k) for k in session.VIEW_KEYS if k not in ("panel_width",)}
    return json.dumps(d, sort_keys=True, default=str)


class History:
    def __init__(self):
        self.undo_stack: list[str] = []
        self.redo_stack: list[str] = []
        self.last: str | None = None
        self.frames = 0

    def after_frame(self, state, view, editing: bool) -> None:
        """Record a step when the editable state changed and no edit is in progress."""
        self.frames += 1
        if editing:
            return
        now = snapshot(state, view)
        if self.last is None or self.frames <= SETTLE_FRAMES:
            self.last = now
            return
        if now != self.last:
            self.undo_stack.append(self.last)
            del self.undo_stack[:-LIMIT]
            self.redo_stack.clear()
            self.last = now

    def undo(self, state, view) -> bool:
        return self._move(self.undo_stack, self.redo_stack, state, view)

    def redo(self, state, view) -> bool:
        return self._move(self.redo_stack, self.undo_stack, state, view)

    def _move(self, source: list[str], target: list[str], state, view) -> bool:
        if not source:
            return False
        target.append(snapshot(state, view))
        self.last = source.pop()
        restore(self.last, state, view)
        return True


def restore(snap: str, state, view) -> None:
    """Put a snapshot back into the live state objects (the clock keeps running where it is)."""
    d = json.loads(snap)
    session.apply_view(view, d.pop("view"))
    for k in CLOCK:
        d[k] = getattr(state, k)
    restored = session.state_from_dict(d)
    for f in dataclasses.fields(state):
        setattr(state, f.name, getattr(restored, f.name))
