"""FBX clips follow the authored curves between the file's keys (viewer/io/fbx_sampling.py): against
ufbx's own evaluation halfway between the frames of a fast Mixamo clip and at other fractions of
a frame, within 1e-4 of the size; and the subdivision itself on curves whose answer is known."""

import math
import subprocess
import sys

import numpy as np
import pytest

from tests.conftest import ROOT, shared_model
from tests.io.fbx_ascii import fbx74
from tests.io.test_fbx_threejs import match_corners, our_vertices
from viewer.anim import quat
from viewer.anim.clip import Channel as ClipChannel
from viewer.anim.clip import build_clip
from viewer.anim.pose import evaluate
from viewer.anim.sampling import sample_track
from viewer.io import fbx_animations, load
from viewer.io.fbx_sampling import MAX_DEPTH, Channel, fit_cubic, refine


def ufbx_reference(tmp_path, path, stack, times):
    out = tmp_path / "ufbx.npz"
    subprocess.run([sys.executable, str(ROOT / "tools/fbx_compare/ufbx_evaluate.py"), str(path), str(stack),
                    str(out), *map(str, times)], check=True, capture_output=True, timeout=180)
    return np.load(out)


@pytest.mark.slow
def test_a_fast_clip_agrees_with_ufbx_between_frames(tmp_path):
    """Before: keys at the frames, linear between: 3.9e-3 of the size off halfway between frames."""
    path = shared_model("fbx/mixamo.fbx")
    model = load(path)
    clip, fps = model.clip("mixamo.com"), model.source["frame_rate"]
    rng = np.random.default_rng(7)
    frames = rng.choice(int(clip.duration * fps) - 1, 10, replace=False)
    times = [*(frames[:6] + 0.5) / fps, *(frames[6:] + rng.uniform(0.05, 0.95, 4)) / fps]
    ref = ufbx_reference(tmp_path, path, 1, times)
    mesh = model.meshes[0]
    name = model.skeleton.names[mesh.node]
    cand = match_corners(our_vertices(model, clip, times[0])[name][0], ref["bind"], 1e-6)
    worst = 0.0
    for k, t in enumerate(times):
        theirs = ref[f"skinned{k}"]
        err = np.linalg.norm(our_vertices(model, clip, t)[name][1][np.maximum(cand, 0)] - theirs[:, None], axis=2)
        worst = max(worst, float(np.where(cand >= 0, err, np.inf).min(axis=1).max() / np.ptp(theirs, axis=0).max()))
    assert worst <= 1e-4, worst
    assert model.source["curve_keys_added"] > 0


def cubic_spin(tmp_path, degrees=(0.0, 90.0, 45.0)):
    """A node turning about Y through ``degrees`` at 0, 1, 2 s on an auto-tangent cubic curve."""
    curve = {"node": 10, "axis": "Y", "times": [0.0, 1.0, 2.0], "degrees": list(degrees)}
    text = fbx74([{"id": 10, "name": "Spin", "props": {"Lcl Translation": [0, 1, 0]}, "mesh": True}],
                 rotation_curve=curve).replace("a: 260\n", "a: 264\n")  # KeyAttrFlags: cubic, auto tangents
    path = tmp_path / "cubic.fbx"
    path.write_text(text)
    return path


def test_a_cubic_curve_is_followed_between_its_keys(tmp_path):
    path = cubic_spin(tmp_path)
    model = load(path)
    # followed through the curve's slopes (a linear clip on the three keys is far off below)
    assert model.source["curve_keys_added"] > 0 or "CUBICSPLINE" in model.clips[0].interpolations
    times = [0.1, 0.37, 0.5, 1.23, 1.5, 1.9]
    ref = ufbx_reference(tmp_path, path, 0, times)
    j = model.skeleton.names.index("Spin")
    row = list(ref["names"]).index("Spin")
    for k, t in enumerate(times):
        ours = evaluate(model.skeleton, [], model.clips[0], [t]).world[0, j]
        assert np.abs(ours[:3, :3] - ref[f"world{k}"][row, :3, :3]).max() < 1e-4, t


def test_the_key_cap_stops_the_subdivision_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.setattr(fbx_animations, "MAX_ADDED_KEYS", 2)
    model = load(cubic_spin(tmp_path, (0.0, 3000.0, 0.0)))  # 100 degrees a frame: too fast for one cubic a frame
    assert model.source["curve_keys_added"] == 2
    assert any("the key budget is spent" in w for w in model.warnings)


def scalar(f, keys, tolerance=1e-4):
    return Channel("w", [(t, (f(t),)) for t in keys], lambda t: (f(t),), tolerance)


def interpolated(ch, t):
    keys = ch.merged()
    times = np.array([k[0] for k in keys])
    return np.interp(t, times, np.array([k[1][0] for k in keys]))


def test_a_smooth_curve_gets_keys_until_it_agrees():
    ch = scalar(lambda t: math.sin(3 * t), [0.0, 0.25, 0.5, 0.75, 1.0])
    added, capped = refine([ch], 10_000)
    assert added > 0 and not capped
    t = np.random.default_rng(1).uniform(0, 1, 2000)
    # the error of a lerp is largest about an interval's middle, where it was checked
    assert np.abs(interpolated(ch, t) - np.sin(3 * t)).max() <= 1.1e-4


def test_a_straight_line_needs_no_keys():
    ch = scalar(lambda t: 2 * t + 1, [0.0, 1.0, 3.0])
    assert refine([ch], 10_000) == (0, False) and ch.merged() == ch.keys


def test_a_rotation_is_compared_as_the_runtime_slerps_it():
    def q(t):  # about a tilted axis, the angle accelerating: slerp between keys is not the curve
        a = 2.0 * t * t
        return (0.6 * math.sin(a / 2), 0.8 * math.sin(a / 2), 0.0, math.cos(a / 2))

    ch = Channel("r", [(t, q(t)) for t in (0.0, 0.5, 1.0)], q, 1e-4)
    refine([ch], 10_000)
    keys = ch.merged()
    times = np.array([k[0] for k in keys])
    values = np.array([k[1] for k in keys])
    t = np.random.default_rng(2).uniform(0, 1, 500)
    i = np.clip(np.searchsorted(times, t, "right") - 1, 0, len(times) - 2)
    got = quat.slerp(values[i], values[i + 1], (t - times[i]) / (times[i + 1] - times[i]))
    want = np.array([q(x) for x in t])
    angle = 2 * np.arccos(np.clip(np.abs((got * want).sum(axis=1)), 0, 1))
    assert angle.max() <= 1.1e-4 and len(keys) > 10


def test_a_jump_inside_an_interval_stops_at_the_depth_limit():
    ch = scalar(lambda t: 0.0 if t < 0.3 else 1.0, [0.0, 1.0])
    added, capped = refine([ch], 10_000)
    assert not capped and added <= MAX_DEPTH  # one failing half per level, never the whole interval


def test_the_cap_is_reported():
    ch = scalar(lambda t: math.sin(40 * t), [0.0, 1.0])
    assert refine([ch], 3) == (3, True)


def test_the_evaluations_are_capped_too(monkeypatch):
    from viewer.io import fbx_sampling

    monkeypatch.setattr(fbx_sampling, "CHECKS_FLOOR", 50)
    ch = scalar(lambda t: 2 * t, [k / 100 for k in range(101)])  # 100 intervals, nothing to add
    assert refine([ch], 0) == (0, True)
    assert refine([scalar(lambda t: 2 * t, [0.0, 0.5, 1.0])], 0) == (0, False)


def test_step_keys_are_left_alone():
    ch = scalar(lambda t: 0.0 if t < 1.0 else 1.0, [0.0, 1.0 - 1e-9, 1.0])
    assert refine([ch], 100) == (0, False)


# -- cubic keys (fit_cubic): T / R / S as the runtime's CUBICSPLINE, checked through its sampler --

def cubic_track(path, rows):
    times = np.array([r[0] for r in rows])
    values = np.array([[r[1], r[2], r[3]] for r in rows])
    return build_clip("c", [ClipChannel(0, path, "CUBICSPLINE", times, values)]).tracks[0]


def vector(f, keys, tolerance=1e-4):
    return Channel("t", [(t, (f(t), 0.0, 0.0)) for t in keys], lambda t: (f(t), 0.0, 0.0), tolerance)


def test_cubic_keys_follow_a_smooth_curve_with_fewer_keys_than_lines():
    keys = [0.0, 0.25, 0.5, 0.75, 1.0]
    (rows,), added, capped = fit_cubic([vector(lambda t: math.sin(3 * t), keys)], 10_000)
    linear = scalar(lambda t: math.sin(3 * t), keys)
    assert not capped and added < refine([linear], 10_000)[0]
    t = np.random.default_rng(1).uniform(0, 1, 2000)
    got = sample_track(cubic_track("translation", rows), t, "auto")[:, 0, 0]
    assert np.abs(got - np.sin(3 * t)).max() <= 1.1e-4  # the runtime's Hermite on the rows, everywhere


def test_cubic_rotation_keys_follow_the_curve_as_the_runtime_reads_them():
    def q(t):  # as in the linear test above: about a tilted axis, the angle accelerating
        a = 2.0 * t * t
        return (0.6 * math.sin(a / 2), 0.8 * math.sin(a / 2), 0.0, math.cos(a / 2))

    (rows,), _, capped = fit_cubic([Channel("r", [(t, q(t)) for t in (0.0, 0.5, 1.0)], q, 1e-4)], 10_000)
    t = np.random.default_rng(2).uniform(0, 1, 500)
    got = sample_track(cubic_track("rotation", rows), t, "auto")[:, 0]
    want = np.array([q(x) for x in t])
    angle = 2 * np.arccos(np.clip(np.abs((got * want).sum(axis=1)), 0, 1))
    assert not capped and angle.max() <= 1.1e-4


def test_cubic_rotation_keys_stay_on_one_side_of_the_sphere():
    flipped = [(0.0, (0.0, 0.0, 0.0, 1.0)), (1.0, (0.0, 0.0, -0.1, -0.995))]  # q and -q are one rotation
    (rows,), _, _ = fit_cubic([Channel("r", flipped, lambda t: (0.0, 0.0, 0.0, 1.0), 1.0)], 10)
    assert rows[1][2][3] > 0


def test_cubic_keys_keep_a_kink_at_a_key_without_adding_any():
    (rows,), added, _ = fit_cubic([vector(lambda t: abs(t - 0.5), [0.0, 0.5, 1.0])], 100)
    assert added == 0
    assert rows[1][1][0] == pytest.approx(-1.0) and rows[1][3][0] == pytest.approx(1.0)  # in and out slopes


def test_cubic_keys_stop_at_the_depth_limit_on_a_jump_and_at_the_caps():
    (rows,), added, capped = fit_cubic([vector(lambda t: 0.0 if t < 0.3 else 1.0, [0.0, 1.0])], 10_000)
    assert not capped and added <= MAX_DEPTH
    assert fit_cubic([vector(lambda t: math.sin(40 * t), [0.0, 1.0])], 3)[1:] == (3, True)


def test_a_slope_that_breaks_at_a_key_is_taken_from_the_right_side_too():
    def f(t):  # two parabolas meeting at 0.5 with slopes 1 (left) and -1 (right)
        return t * t if t < 0.5 else 0.25 + 3 * (t - 0.5) ** 2 - (t - 0.5)

    (rows,), added, _ = fit_cubic([vector(f, [0.0, 0.5, 1.0], 1e-5)], 100)
    assert added == 0  # a Hermite with the true slopes is a parabola exactly
    assert rows[1][1][0] == pytest.approx(1.0, abs=1e-4) and rows[1][3][0] == pytest.approx(-1.0, abs=1e-4)
