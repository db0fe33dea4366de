"""Every finding of the atheris fuzzers (tools/fuzz/) as a regression: the input, cut down by hand
to what triggers it, and the answer the reader now gives. The check is the fuzzers' own
(tools.fuzz.harness.check_input): a ModelError, or a model that poses finite; any other
exception or a Python warning fails. Inputs too awkward to write inline (binary) lie in
tests/io/fuzz_regressions/, each named for the finding, made here from the fuzzers' crash files.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tools.fuzz.harness import check_input, load_strict
from viewer.errors import ModelError

HERE = Path(__file__).resolve().parent / "fuzz_regressions"
XHEAD = "xof 0303txt 0032\n"
TRIANGLE = "3; 0;0;0;, 1;0;0;, 0;1;0;;"
HUGE = "1e308,0,0,0, 0,1e308,0,0, 0,0,1e308,0, 0,0,0,1"

BVH = (Path(__file__).resolve().parents[2] / "tools" / "fuzz" / "three_joints.bvh").read_text()

# (name, suffix, content, what the refusal says, or None where the file loads)
CASES = [
    # np.linalg.norm overflowed (RuntimeWarning) decomposing a frame matrix
    ("x_frame_matrix_1e308", ".x", XHEAD + f"Frame A {{ FrameTransformMatrix {{ {HUGE};; }} }}", "beyond 1e10"),
    ("x_anim_matrix_key_1e308", ".x", XHEAD + "Frame A { }\nAnimationSet { Animation { { A }\n"
     f"AnimationKey {{ 4; 1; 0;16;{HUGE};;; }} }} }}", "beyond 1e10"),
    ("gltf_node_matrix_1e308", ".gltf", '{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": '
     f'[{{"matrix": [{HUGE}]}}]}}', "beyond 1e10"),
    # ValueError from base64.b64decode: a str payload with a non-ASCII character
    ("gltf_data_uri_not_ascii", ".gltf", '{"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4, '
     '"uri": "data:application/octet-stream;base64,AA\u00e9A"}], "nodes": [{}]}', "not valid base64"),
    # (found with it: a document with no nodes posed to an empty bounds reduction; every command but
    # `info` refuses it first, api.check_showable, as the harness now does too)
    ("gltf_no_nodes", ".gltf", '{"asset": {"version": "2.0"}}', None),
    # np.linalg.norm overflowed (RuntimeWarning) on a node rotation of 1e306
    ("gltf_node_rotation_1e306", ".gltf", '{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": '
     '[{"rotation": [-0.13, 0.0, 0.01e308, 0.99]}]}', "rotation holds a value beyond 1e10"),
    ("x_anim_quaternion_key_1e306", ".x", XHEAD + "Frame A { }\nAnimationSet { Animation { { A }\n"
     "AnimationKey { 0; 1; 0;4;1e306,0,0,0;;; } } }", "quaternion holds a value beyond 1e10"),
    # np.linalg.norm overflowed (RuntimeWarning) in model_checks on a BVH offset or key of 1e308
    ("bvh_offset_1e308", ".bvh", BVH.replace("OFFSET 0 10 0", "OFFSET 0 10 -0.31e308"), "cannot be drawn"),
    ("bvh_position_key_1e308", ".bvh", BVH.replace("0 90 0 0 0 0", "0 90 1e308 0 0 0"), "cannot be drawn"),
    # IndexError: the vertex count used every number, leaving none for the face count
    ("x_mesh_without_face_count", ".x", XHEAD + f"Mesh M {{ {TRIANGLE} }}", "vertex count is 3"),
    ("x_normals_without_face_count", ".x", XHEAD + f"Mesh M {{ {TRIANGLE} 1; 3;0,1,2;;\n"
     "MeshNormals { 1; 0;0;1;; } }", "normal count is 1"),
    ("x_normals_empty", ".x", XHEAD + f"Mesh M {{ {TRIANGLE} 1; 3;0,1,2;;\nMeshNormals {{ }} }}", "MeshNormals"),
    # ValueError: a mesh with no faces broke the fan triangulation's broadcast
    ("x_mesh_no_faces", ".x", XHEAD + f"Mesh M {{ {TRIANGLE} 0; }}", None),
    # ValueError (np.full of -1): one material index for no faces
    ("x_material_index_for_no_faces", ".x", XHEAD + f"Mesh M {{ {TRIANGLE} 0;\n"
     "MeshMaterialList { 1; 1; 0;; Material { 1;1;1;1;; 1; 0;0;0;; 0;0;0;; } } }", None),
    ("x_material_list_empty", ".x", XHEAD + f"Mesh M {{ {TRIANGLE} 1; 3;0,1,2;;\nMeshMaterialList {{ }} }}",
     "MeshMaterialList"),
]


def _glb_morph_deltas_near_float32_max() -> bytes:
    """Two morph targets moving a triangle by 3e38 each: their sum overflowed float32 (a RuntimeWarning
    from model_checks._check_targets) before the reach check refused it."""
    import numpy as np

    from viewer.io.gltf_writer import GltfWriter

    w = GltfWriter()
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    big = np.full((3, 3), 3e38, np.float32)
    prim = {"attributes": {"POSITION": w.accessor(pos, min_max=True)},
            "targets": [{"POSITION": w.accessor(big)}, {"POSITION": w.accessor(big)}]}
    w.node("m", mesh=w.mesh([prim], weights=[1.0, 1.0]))
    w.scene([0])
    return w.glb_bytes()


def _generated() -> list:
    return [("glb_morph_deltas_near_float32_max", ".glb", _glb_morph_deltas_near_float32_max(), "cannot be drawn")]


def _files() -> list[tuple[str, str, bytes, str | None]]:
    """The stored inputs: NAME.SUFFIX, with NAME.expect holding the refusal's words (absent: loads)."""
    out = []
    for p in sorted(HERE.glob("*")) if HERE.exists() else []:
        if p.suffix != ".expect":
            expect = p.with_suffix(".expect")
            out.append((p.stem, p.suffix, p.read_bytes(), expect.read_text().strip() if expect.exists() else None))
    return out


@pytest.mark.parametrize(("suffix", "content", "refusal"),
                         [pytest.param(*c[1:], id=c[0]) for c in CASES + _generated() + _files()])
def test_a_fuzz_finding_keeps_the_promise(tmp_path, suffix, content, refusal):
    data = content.encode() if isinstance(content, str) else content
    path = tmp_path / f"model{suffix}"
    check_input(data, path)  # raises on anything but the promise
    if refusal is None:
        load_strict(path)
    else:
        with pytest.raises(ModelError, match=refusal):
            load_strict(path)


@pytest.mark.slow
def test_thirty_thousand_sibling_frames_load_in_seconds(tmp_path):
    """The .x fuzzer's one timeout (28,681 frames 'A' under one root, past 10 s instrumented): 0.6 s
    uninstrumented, linear in the frames; held here to a few seconds."""
    import time

    data = (XHEAD + "Frame R {\n" + "Frame A { }\n" * 30000 + "}\n").encode()
    start = time.perf_counter()
    check_input(data, tmp_path / "model.x")
    assert time.perf_counter() - start < 5.0
