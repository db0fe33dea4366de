"""Mesh nodes are not bones (issue 25): the Bones tree and the bone dropdowns list skin joints, animated
nodes and their ancestors, not the nodes that only carry a mesh (RobotExpressive has a mesh node and
a bone both named "Head", ...)."""

from __future__ import annotations

from imgui_bundle import imgui

from tests.conftest import ROOT, shared_model
from tests.ui.test_panel import fake_app, frames
from viewer.io import load
from viewer.playback.state import AnimState
from viewer.ui import panel
from viewer.ui.bones import bone_mask


def _listed(app, monkeypatch) -> tuple[list[str], list[list[str]]]:
    imgui.get_io().display_size = (1280, 30000)  # every section open and in view: the tree is drawn
    nodes, combos = [], []
    real_tree, real_combo = imgui.tree_node_ex, panel._combo
    monkeypatch.setattr(imgui, "tree_node_ex", lambda label, *a: (nodes.append(label.split("##")[0]),
                                                                   real_tree(label, *a))[1])
    monkeypatch.setattr(panel, "_combo", lambda label, i, items: (combos.append(list(items)),
                                                                 real_combo(label, i, items))[1])
    frames(app, 1)
    return nodes, combos


def test_the_bone_list_leaves_out_mesh_nodes(gui, monkeypatch):
    robot = load(shared_model("gltf/threejs/RobotExpressive.glb"))
    nodes, combos = _listed(fake_app(robot, AnimState()), monkeypatch)
    assert nodes.count("Head") == 1 and nodes.count("Torso") == 1  # the bones; their mesh nodes gone
    assert "Head_end" in nodes and nodes.count("Foot.L") == 1 and len(nodes) == int(bone_mask(robot).sum())
    bone_combo = next(c for c in combos if "(whole skeleton)" in c)
    assert bone_combo.count("Head") == 1 and bone_combo.count("Foot.L") == 1
    skater = load(ROOT / "assets" / "skater.glb")
    nodes, _ = _listed(fake_app(skater, AnimState()), monkeypatch)
    assert "skater_mesh" not in nodes and "pelvis" in nodes


def test_a_model_of_nodes_only_keeps_them():
    box = load(shared_model("gltf/khronos/BoxAnimated.glb"))
    mask = bone_mask(box)
    animated = {int(t) for c in box.clips for tr in c.tracks for t in tr.targets}
    assert all(mask[j] for j in animated)
