"""DirectX .x materials as PBR: diffuse -> base colour, the specular power -> roughness, metallic 0."""

import pytest

from tests.conftest import shared_model
from viewer.io import load
from viewer.io.xfile_materials import roughness_from_power


@pytest.mark.parametrize("power,roughness", [(0.0, 1.0), (2.0, 0.8409), (30.0, 0.5), (1e6, 0.0376)])
def test_roughness_from_the_phong_power(power, roughness):
    assert roughness_from_power(power) == pytest.approx(roughness, abs=1e-3)


def test_tiny_is_a_rough_dielectric_with_its_texture():
    model = load(shared_model("x/tiny.x"))
    m = model.materials[0]
    assert m.metallic_factor == 0.0 and 0.0 < m.roughness_factor <= 1.0
    assert m.base_color_texture is not None and m.alpha_mode == "OPAQUE"
