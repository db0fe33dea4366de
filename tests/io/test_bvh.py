"""The BVH reader on small files written here: channel orders, end sites, units, bad input."""

import numpy as np
import pytest

from tests.conftest import run_cli, shared_model
from tests.io.test_bad_input import assert_one_line_error
from viewer.cli.pose import pose_arrays
from viewer.errors import ModelError
from viewer.io import load
from viewer.io.bvh import UNITS, load_bvh, unit_scale

ORDERS = ["Xrotation Yrotation Zrotation", "Zrotation Xrotation Yrotation", "Yrotation Zrotation Xrotation",
          "Zrotation Yrotation Xrotation", "Xrotation Zrotation Yrotation", "Yrotation Xrotation Zrotation"]


def axis_matrix(axis: str, degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    m = np.eye(4)
    i, j = {"X": (1, 2), "Y": (2, 0), "Z": (0, 1)}[axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def write_chain(tmp_path, order: str, frames: np.ndarray, name="chain.bvh") -> str:
    """Root (6 channels) -> Arm (3 rotations in ``order``) -> End Site."""
    text = f"""HIERARCHY
ROOT Root
{{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition {order}
  JOINT Arm
  {{
    OFFSET 0 10 0
    CHANNELS 3 {order}
    End Site
    {{
      OFFSET 0 0 5
    }}
  }}
}}
MOTION
Frames: {len(frames)}
Frame Time: 0.04
""" + "\n".join(" ".join(f"{v:.6f}" for v in row) for row in frames) + "\n"
    p = tmp_path / name
    p.write_text(text)
    return p


def naive_world(order: str, row: np.ndarray) -> dict:
    """The textbook reading: local = T R1 R2 R3 in the listed order, End Site at its offset."""
    axes = [c[0] for c in order.split()]
    root = np.eye(4)
    root[:3, 3] = row[:3]
    for a, v in zip(axes, row[3:6], strict=True):
        root = root @ axis_matrix(a, v)
    arm = np.eye(4)
    arm[:3, 3] = [0, 10, 0]
    for a, v in zip(axes, row[6:9], strict=True):
        arm = arm @ axis_matrix(a, v)
    arm = root @ arm
    end = arm @ np.array([0, 0, 5, 1.0])
    return {"Root": root[:3, 3], "Arm": arm[:3, 3], "EndSite_Arm": end[:3]}


@pytest.mark.parametrize("order", ORDERS)
def test_every_rotation_order_matches_the_textbook_product(tmp_path, order):
    rng = np.random.default_rng(3)
    frames = np.concatenate([rng.uniform(-5, 5, (4, 3)), rng.uniform(-170, 170, (4, 6))], axis=1).round(6)
    model = load_bvh(write_chain(tmp_path, order, frames), units=1.0)
    assert model.skeleton.names == ("Root", "Arm", "EndSite_Arm")
    assert model.clips[0].duration == pytest.approx(0.12)
    for k, row in enumerate(frames):
        world = pose_arrays(model, model.clips[0], k * 0.04)["node_world"][:, :3, 3]
        ref = naive_world(order, row)
        np.testing.assert_allclose(world, [ref[n] for n in model.skeleton.names], atol=1e-9)


def test_between_frames_rotations_take_the_short_way(tmp_path):
    frames = np.zeros((2, 9))
    frames[:, 6] = [179.0, -179.0]  # Arm's first rotation crosses +-180: 2 degrees apart
    model = load_bvh(write_chain(tmp_path, ORDERS[0], frames), units=1.0)
    mid = pose_arrays(model, model.clips[0], 0.02)["node_world"][2, :3, 3]
    np.testing.assert_allclose(mid, naive_world(ORDERS[0], np.r_[0, 0, 0, 0, 0, 0, 180, 0, 0])["EndSite_Arm"],
                               atol=1e-9)


def test_units_explicit_named_and_guessed(tmp_path):
    p = write_chain(tmp_path, ORDERS[0], np.zeros((1, 9)))
    assert load_bvh(p, units="cm").skeleton.rest_translation[1, 1] == pytest.approx(0.1)
    assert load_bvh(p, units=2.0).skeleton.rest_translation[1, 1] == pytest.approx(20.0)
    assert unit_scale("auto", 170.0)[0] == UNITS["cm"]
    assert unit_scale("auto", 1.8)[0] == 1.0
    assert unit_scale("auto", 67.0)[0] == UNITS["in"]
    with pytest.raises(ModelError, match="unknown unit"):
        load_bvh(p, units="furlong")


def test_cmu_file_is_guessed_in_cmu_units_and_stands_about_human_height():
    model = load(shared_model("bvh/01_01.bvh"))
    assert model.source["unit_m"] == pytest.approx(UNITS["cmu"])
    world = pose_arrays(model, None, 0.0)["node_world"][:, :3, 3]
    assert 1.2 < np.ptp(world[:, 1]) < 2.0  # head to toe at rest
    assert model.skeleton.joint_count == 38 and model.clips[0].duration == pytest.approx(2751 * 0.0083333)


def test_fewer_frames_than_declared_is_a_warning(tmp_path):
    p = write_chain(tmp_path, ORDERS[0], np.zeros((3, 9)))
    p.write_text(p.read_text().replace("Frames: 3", "Frames: 5"))
    model = load_bvh(p, units=1.0)
    assert model.source["frames"] == 3
    assert any("declares 5 frames but holds 3" in w for w in model.warnings)


def test_huge_frame_count_allocates_by_the_text_not_the_header(tmp_path):
    p = write_chain(tmp_path, ORDERS[0], np.zeros((2, 9)))
    p.write_text(p.read_text().replace("Frames: 2", "Frames: 4000000000000"))
    assert load_bvh(p, units=1.0).source["frames"] == 2


@pytest.mark.parametrize("edit, fragment", [
    (lambda t: t.replace("HIERARCHY", "HIERARCHX"), "not a BVH file"),
    (lambda t: t.split("MOTION")[0], "no MOTION section"),
    (lambda t: t.replace("Frame Time: 0.04", "Frame Time: -1"), "Frame Time"),
    (lambda t: t.replace("Frame Time: 0.04", "Frame Time: abc"), "bad MOTION header"),
    (lambda t: t.replace("CHANNELS 3", "CHANNELS 3 Wrotation", 1).replace(" Yrotation Zrotation\n  End", "\n  End"),
     "unknown channel"),
    (lambda t: t.replace("OFFSET 0 10 0", "OFFSET 0 ten 0"), "not a number"),
    (lambda t: t.replace("}\nMOTION", "MOTION"), "open joint"),
    (lambda t: t.replace("0.000000", "nan", 1), "NaN"),
    (lambda t: t.replace("0.000000", "oops", 3), "not a number"),
])
def test_bad_files_give_one_line(tmp_path, edit, fragment):
    p = write_chain(tmp_path, ORDERS[0], np.zeros((2, 9)), name="bad.bvh")
    p.write_text(edit(p.read_text()))
    with pytest.raises(ModelError, match=fragment):
        load_bvh(p)


def test_cli_bad_bvh_exit_2(tmp_path):
    p = tmp_path / "t.bvh"
    p.write_text("HIERARCHY\nROOT a\n{\n OFFSET 0 0\nMOTION\nFrames: 1\nFrame Time: 1\n")
    assert_one_line_error(run_cli("info", p), "t.bvh", "HIERARCHY ends inside")


def test_position_channels_on_a_child_in_any_order_replace_its_offset(tmp_path):
    text = """HIERARCHY
ROOT Root
{
  OFFSET 0 0 0
  CHANNELS 3 Yrotation Xrotation Zrotation
  JOINT Arm
  {
    OFFSET 0 10 0
    CHANNELS 6 Zposition Xposition Yposition Yrotation Zrotation Xrotation
    End Site
    {
      OFFSET 1 2 3
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 7 8 9 0 0 0
30 0 0 7 8 9 90 0 0
"""
    p = tmp_path / "pos.bvh"
    p.write_text(text)
    model = load_bvh(p, units=1.0)
    arm = model.skeleton.index("Arm")
    w0 = pose_arrays(model, model.clips[0], 0.0)["node_world"]
    np.testing.assert_allclose(w0[arm, :3, 3], [8, 9, 7], atol=1e-12)  # Z, X, Y listed: (x, y, z) = (8, 9, 7)
    w1 = pose_arrays(model, model.clips[0], 0.5)["node_world"]
    want = axis_matrix("Y", 30) @ np.array([8, 9, 7, 1.0])
    np.testing.assert_allclose(w1[arm, :3, 3], want[:3], atol=1e-12)
    tip = axis_matrix("Y", 30) @ _t([8, 9, 7]) @ axis_matrix("Y", 90) @ np.array([1, 2, 3, 1.0])
    np.testing.assert_allclose(w1[model.skeleton.index("EndSite_Arm"), :3, 3], tip[:3], atol=1e-12)


def _t(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m
