"""Reading morph targets: deltas, names, default weights (node over mesh), weights channels, and
bad files (one error line or a warning, never a crash)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from tests.conftest import shared_model
from tests.render.models import morph_chain_model
from viewer.errors import ModelError
from viewer.io import load


def save(w, tmp_path, name="m.glb"):
    path = tmp_path / name
    w.save_glb(path)
    return path


def test_simple_morph_reads_its_targets_and_mesh_weights():
    model = load(shared_model("gltf/khronos/SimpleMorph/SimpleMorph.gltf"))
    mesh = model.meshes[0]
    assert mesh.target_names == ("target 0", "target 1")  # no extras.targetNames: numbered
    prim = mesh.primitives[0]
    assert prim.targets.positions.shape == (2, prim.vertex_count, 3) and prim.targets.normals is None
    np.testing.assert_array_equal(model.skeleton.morph.rest, [0.5, 0.5])


def test_target_names_and_default_weights(tmp_path):
    model = load(save(morph_chain_model(), tmp_path))
    mesh = model.meshes[0]
    assert mesh.target_names == tuple(f"shape{t}" for t in range(5))
    np.testing.assert_array_equal(model.skeleton.morph.rest, [0.25] * 5)
    assert model.source["morph_weights"] == 5


def test_node_weights_override_the_meshes(tmp_path):
    path = tmp_path / "m.gltf"
    morph_chain_model().save_gltf(path)
    doc = json.loads(path.read_text())
    doc["nodes"][-1]["weights"] = [1.0, 0.0, 0.5, 0.0, 0.0]  # pygltflib's Node has no weights member
    path.write_text(json.dumps(doc))
    model = load(path)
    np.testing.assert_array_equal(model.skeleton.morph.rest, [1.0, 0.0, 0.5, 0.0, 0.0])


def test_weights_of_the_wrong_length_are_padded_with_a_warning(tmp_path):
    w = morph_chain_model()
    w.doc.meshes[0].weights = [0.5, 0.5]
    model = load(save(w, tmp_path))
    np.testing.assert_array_equal(model.skeleton.morph.rest, [0.5, 0.5, 0, 0, 0])
    assert any("2 morph weights for 5 targets" in m for m in model.warnings)


def test_bad_target_names_fall_back_with_a_warning(tmp_path):
    w = morph_chain_model()
    w.doc.meshes[0].extras = {"targetNames": ["a", 3]}
    model = load(save(w, tmp_path))
    assert model.meshes[0].target_names[0] == "target 0"
    assert any("targetNames" in m for m in model.warnings)
    w.doc.meshes[0].extras = "not an object"  # extras may hold anything
    assert load(save(w, tmp_path, "b.glb")).meshes[0].target_names[0] == "target 0"


def test_a_weights_channel_of_the_wrong_width_is_ignored_with_a_warning(tmp_path):
    w = morph_chain_model(targets=5)
    w.doc.meshes[0].primitives[0].targets = w.doc.meshes[0].primitives[0].targets[:4]
    w.doc.meshes[0].weights = [0.0] * 4
    w.doc.meshes[0].extras = {}
    model = load(save(w, tmp_path))
    assert not model.clips[0].morph_tracks
    assert any("animates 5 morph weights" in m and "4 targets" in m for m in model.warnings)


def test_targets_of_the_wrong_length_are_one_error(tmp_path):
    w = morph_chain_model()
    w.doc.meshes[0].primitives[0].targets[1]["POSITION"] = w.accessor(np.zeros((3, 3), np.float32))
    with pytest.raises(ModelError, match="target 1 POSITION"):
        load(save(w, tmp_path))


def test_primitives_with_different_target_counts_are_one_error(tmp_path):
    w = morph_chain_model()
    mesh = w.doc.meshes[0]
    import copy

    second = copy.deepcopy(mesh.primitives[0])
    second.targets = second.targets[:2]
    mesh.primitives.append(second)
    with pytest.raises(ModelError, match="different morph target counts"):
        load(save(w, tmp_path))


def test_non_finite_deltas_are_refused(tmp_path):
    w = morph_chain_model()
    prim = w.doc.meshes[0].primitives[0]
    count = w.doc.accessors[prim.attributes.POSITION].count
    bad = np.zeros((count, 3), np.float32)
    bad[3, 1] = np.inf
    prim.targets[0]["POSITION"] = w.accessor(bad)
    with pytest.raises(ModelError, match="NaN or infinite|morph positions"):
        load(save(w, tmp_path))


def test_cli_bad_morph_file_is_one_line(tmp_path):
    w = morph_chain_model()
    w.doc.meshes[0].primitives[0].targets[0]["NORMAL"] = w.accessor(np.zeros((2, 3), np.float32))
    path = save(w, tmp_path)
    r = subprocess.run([sys.executable, "-m", "viewer", "info", str(path)], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("error: ") and "target 0 NORMAL" in r.stderr


def test_many_targets_naming_one_accessor_are_charged_to_the_budget(tmp_path):
    """3000 targets on one 200k-vertex accessor of zeros (decoded once): 7 GB if stacked; refused."""
    import time

    from tests.conftest import run_cli
    from tests.io.test_bad_input import assert_one_line_error, gltf_json

    def edit(doc):
        doc["accessors"].append({"componentType": 5126, "count": 199_998, "type": "VEC3"})
        big = len(doc["accessors"]) - 1
        prim = doc["meshes"][0]["primitives"][0]
        prim["attributes"] = {"POSITION": big}
        prim.pop("indices", None)
        prim["targets"] = [{"POSITION": big} for _ in range(3000)]
    p = gltf_json(tmp_path, "targets.gltf", edit)
    start = time.perf_counter()
    assert_one_line_error(run_cli("info", p), "targets.gltf", "morph targets", "budget")
    assert time.perf_counter() - start < 20
