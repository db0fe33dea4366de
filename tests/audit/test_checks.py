"""Each check of the audit finds its defect, by its code, and nothing else: on files made here with
one defect each (tests/audit/defects.py), audited in-process."""

from __future__ import annotations

import pytest

from tests.audit.defects import DEFECTS, chain
from viewer.audit.asset import audit_asset
from viewer.audit.codes import CODES


@pytest.mark.parametrize("name", sorted(DEFECTS))
def test_each_defect_is_found_by_its_code_and_nothing_else(tmp_path, name):
    kw, expected = DEFECTS[name]
    path = tmp_path / name
    chain(**kw).save_glb(path)
    record = audit_asset(str(path), "none")["record"]
    assert record["status"] == "ok"
    assert {f["code"] for f in record["findings"]} == expected, record["findings"]
    for f in record["findings"]:
        assert f["severity"] == CODES[f["code"]][0]
        assert f["message"]


def test_figures_count_what_is_drawn(tmp_path):
    path = tmp_path / "chain.glb"
    chain(joints=5, influences=2).save_glb(path)
    record = audit_asset(str(path), "none")["record"]
    fig = record["figures"]
    assert (fig["vertices"], fig["triangles"], fig["draw_calls"], fig["joints"], fig["clips"]) == (10, 8, 1, 5, 1)
    assert fig["keys"] == 3 and fig["height"] == pytest.approx(1.8, abs=1e-6)
    # positions 10x3 float32, indices 24 uint32, joints 10x4 uint16, weights 10x4 float32, normals 10x3
    assert fig["bytes"]["geometry"] == 10 * 12 + 24 * 4 + 10 * 8 + 10 * 16 + 10 * 12
    assert fig["bytes"]["animation"] == 3 * 8 + 3 * 4 * 8  # times and xyzw values in float64
    (clip,) = record["clips"]
    assert clip["name"] == "bend" and clip["seam_cm"] == pytest.approx(0.0, abs=1e-6)


def test_a_file_that_does_not_open_is_one_finding_with_the_readers_line(tmp_path):
    path = tmp_path / "broken.glb"
    path.write_bytes(b"glTF\x02\x00\x00\x00garbage")
    record = audit_asset(str(path), "still")["record"]
    assert record["status"] == "failed" and record["format"] == "glb"
    (finding,) = record["findings"]
    assert finding["code"] == "load.error" and finding["message"].startswith("broken.glb: ")


def test_thumbnail_is_a_png_of_the_character(tmp_path):
    import io

    import numpy as np
    from PIL import Image

    path = tmp_path / "chain.glb"
    chain().save_glb(path)
    images = audit_asset(str(path), "clips")["images"]
    still = np.asarray(Image.open(io.BytesIO(images["still"])))
    assert still.shape == (192, 192, 3)
    assert len(np.unique(still.reshape(-1, 3), axis=0)) > 20  # shaded geometry, not a flat fill
    gif = Image.open(io.BytesIO(images["clips"]["bend"]))
    assert gif.n_frames == 12 and gif.size == (128, 128)


def test_a_valid_document_with_no_nodes_is_described_not_failed(tmp_path):
    path = tmp_path / "empty.gltf"
    path.write_text('{"asset": {"version": "2.0"}}')
    record = audit_asset(str(path), "still")["record"]
    assert record["status"] == "ok" and record["figures"]["nodes"] == 0
    assert [f["code"] for f in record["findings"]] == ["load.nothing"]
