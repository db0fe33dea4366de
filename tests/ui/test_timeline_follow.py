"""A zoomed timeline follows the playhead (issue 25): when playing (or stepping, or looping round)
takes the playhead out of the zoomed span, the span turns a page so that it shows again."""

from __future__ import annotations

from tests.xwindow import BUNDLED
from viewer.io import load
from viewer.ui.timeline import TimelineView


def test_a_zoomed_span_turns_a_page_to_the_playhead():
    clip = load(BUNDLED).clip("walk")
    tl = TimelineView()
    assert tl.follow(clip, 0.7) == tl.span(clip) == (clip.start, clip.duration)  # not zoomed: the whole clip
    tl.zoom(clip, clip.start, 0.25)
    lo, hi = tl.span(clip)
    width = hi - lo
    assert width < 0.5 * (clip.duration - clip.start)
    now = hi + 0.3 * width  # played on past the right edge
    lo2, hi2 = tl.follow(clip, now)
    assert lo2 < now < hi2 and abs((hi2 - lo2) - width) < 1e-9 and abs(now - lo2 - 0.1 * width) < 1e-9
    lo3, hi3 = tl.follow(clip, clip.start)  # looped round to the start
    assert lo3 == clip.start and abs(hi3 - lo3 - width) < 1e-9
    assert tl.follow(clip, clip.start + 0.2 * width) == (lo3, hi3)  # inside: it stays put
    end = tl.follow(clip, clip.duration)  # never past the clip's end
    assert abs(end[1] - clip.duration) < 1e-9
