"""glTF's metallic-roughness material read whole: factors, the five textures, alpha, emissive strength;
bad numbers are one error line, out-of-range ones clamped with a warning."""

from __future__ import annotations

import base64
import io

import pytest
from PIL import Image

from tests.conftest import run_cli
from tests.io.test_bad_input import assert_one_line_error, gltf_json
from viewer.io import load


def _png_uri(colour) -> str:
    buf = io.BytesIO()
    Image.new("RGBA", (4, 4), colour).save(buf, "PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def with_material(material: dict, images: int = 0):
    def edit(doc):
        if images:
            doc["images"] = [{"uri": _png_uri((40 * i, 80, 120, 255))} for i in range(images)]
            doc["textures"] = [{"source": i} for i in range(images)]
        doc["materials"] = [material]
        for mesh in doc["meshes"]:
            for prim in mesh["primitives"]:
                prim["material"] = 0
    return edit


def test_every_field_is_read(tmp_path):
    material = {
        "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1, 0.5], "metallicFactor": 0.75,
                                 "roughnessFactor": 0.125, "baseColorTexture": {"index": 0},
                                 "metallicRoughnessTexture": {"index": 1}},
        "normalTexture": {"index": 2, "scale": 0.5}, "occlusionTexture": {"index": 3, "strength": 0.25},
        "emissiveTexture": {"index": 4}, "emissiveFactor": [1, 0.5, 0],
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 6.0}},
        "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": True,
    }
    m = load(gltf_json(tmp_path, edit=with_material(material, images=5))).materials[0]
    assert m.base_color_factor == (0.5, 0.25, 1.0, 0.5)
    assert (m.metallic_factor, m.roughness_factor) == (0.75, 0.125)
    assert (m.normal_scale, m.occlusion_strength, m.emissive_strength) == (0.5, 0.25, 6.0)
    assert m.emissive_factor == (1.0, 0.5, 0.0)
    assert (m.alpha_mode, m.alpha_cutoff, m.double_sided) == ("MASK", 0.3, True)
    images = [m.base_color_texture, m.metallic_roughness_texture, m.normal_texture, m.occlusion_texture,
              m.emissive_texture]
    assert all(i is not None and i.shape == (4, 4, 4) for i in images)
    assert [int(i[0, 0, 0]) for i in images] == [0, 40, 80, 120, 160]  # each its own image


def test_the_spec_defaults(tmp_path):
    m = load(gltf_json(tmp_path, edit=with_material({}))).materials[0]
    assert (m.metallic_factor, m.roughness_factor, m.alpha_mode, m.alpha_cutoff) == (1.0, 1.0, "OPAQUE", 0.5)
    assert m.emissive_factor == (0.0, 0.0, 0.0) and m.emissive_strength == 1.0
    assert m.normal_texture is None and m.occlusion_strength == 1.0


@pytest.mark.parametrize("material,fragment", [
    ({"pbrMetallicRoughness": {"metallicFactor": "shiny"}}, "metallicFactor"),
    ({"normalTexture": {"index": 0, "scale": [1]}}, "normalTexture.scale"),
    ({"normalTexture": {"index": 7}}, "normalTexture.index is 7"),
    ({"emissiveFactor": [1, 2]}, "emissiveFactor"),
    ({"alphaCutoff": None, "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": "x"}}},
     "emissiveStrength"),
])
def test_bad_values_are_one_error_line(tmp_path, material, fragment):
    path = gltf_json(tmp_path, edit=with_material(material, images=1))
    assert_one_line_error(run_cli("info", path), path.name, fragment)


def test_out_of_range_values_are_clamped_with_a_warning(tmp_path):
    material = {"pbrMetallicRoughness": {"roughnessFactor": 3.0}, "alphaMode": "GLASS"}
    model = load(gltf_json(tmp_path, edit=with_material(material)))
    m = model.materials[0]
    assert m.roughness_factor == 1.0 and m.alpha_mode == "OPAQUE"
    assert any("roughnessFactor" in w for w in model.warnings)
    assert any("GLASS" in w for w in model.warnings)
