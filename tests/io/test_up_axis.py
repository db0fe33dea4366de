"""--up: a Z-up model stands up under auto, the turn is exact, and Y-up files are left alone."""

import re

import numpy as np
import pytest

from tests.conftest import run_cli, shared_model
from viewer.anim.pose import evaluate
from viewer.io import load
from viewer.io.up_axis import apply_up, rest_points

# tiny.x wrapped in an unanimated frame turned a quarter about X (row vectors, .x order): the
# DirectX SDK's tiny_4anim.x-like case of a character that is Z up in its file.
LYING = {"+z": "1,0,0,0,0,0,1,0,0,-1,0,0,0,0,0,1", "-z": "1,0,0,0,0,0,-1,0,0,1,0,0,0,0,0,1"}


def lying_tiny(tmp_path, which: str):
    text = shared_model("x/tiny.x").read_text()
    head, sep, rest = text.partition("\nFrame Scene_Root {")
    frames, sep2, anims = rest.partition("\nAnimationSet {")
    assert sep and sep2
    text = (head + f"\nFrame Lying {{\n FrameTransformMatrix {{ {LYING[which]};; }}\n Frame Scene_Root {{"
            + frames + "}\n" + sep2 + anims)
    out = tmp_path / f"tiny_{'pz' if which == '+z' else 'nz'}.x"
    out.write_text(text)
    for f in shared_model("x/tiny.x").parent.glob("*.dds"):
        (tmp_path / f.name).symlink_to(f)
    return out


def standing(model) -> bool:
    """Taller along Y than Z, head above the feet, in the first frame of the walk."""
    pts = rest_points(model)
    ext = np.ptp(pts, axis=0)
    head = model.skeleton.index("Bip01_Head")
    foot = model.skeleton.index("Bip01_L_Foot")
    world = evaluate(model.skeleton, model.skins, model.clips[0], [0.0]).world[0, :, :3, 3]
    return ext[1] > ext[2] and world[head, 1] > world[foot, 1] + 0.5 * ext[1]


@pytest.mark.parametrize("which", ["+z", "-z"])
def test_a_lying_tiny_stands_up_under_auto(tmp_path, which):
    path = lying_tiny(tmp_path, which)
    assert not standing(load(path, up="y"))
    model = load(path)  # auto
    assert "taller along Z" in model.source["up"]
    assert standing(model), model.source["up"]


def test_shared_tiny_already_stands_and_auto_leaves_it():
    model = load(shared_model("x/tiny.x"))
    assert model.source["up"].startswith("Y") and standing(model)


def test_the_turn_is_exact_for_animated_roots():
    base = load(shared_model("bvh/01_01.bvh"), up="y")
    turned = apply_up(load(shared_model("bvh/01_01.bvh"), up="y"), "z")
    r = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # +Z -> +Y
    for t in (0.0, 3.3, 11.0):
        a = evaluate(base.skeleton, [], base.clips[0], [t]).world[0]
        b = evaluate(turned.skeleton, [], turned.clips[0], [t]).world[0]
        np.testing.assert_allclose(b[:, :3, :3], r @ a[:, :3, :3], atol=1e-12)
        np.testing.assert_allclose(b[:, :3, 3], a[:, :3, 3] @ r.T, atol=1e-12)


def test_gltf_is_y_up_by_its_spec_and_cli_reports_up():
    from viewer import resources

    assert load(resources.bundled_character()).source["up"] == "Y (glTF is Y up)"
    out = run_cli("info", shared_model("x/tiny.x"), "--up", "z")
    assert out.returncode == 0 and re.search(r"up: Z \(--up\)", out.stdout), out.stdout
    bad = run_cli("info", shared_model("x/tiny.x"), "--up", "w")
    assert bad.returncode == 2
