"""The PBR look against what the metallic-roughness BRDF implies: normal maps equal the normals
they encode, smooth metal mirrors the studio and rough metal blurs it, the alpha modes, emissive,
exposure and tone maps, the ground shadow, and the fast look kept."""

from __future__ import annotations

import numpy as np
import pytest

import viewer.api as api
from tests.render.material_models import flat_normal_map, material_grid, quad

GOLD = (1.0, 0.766, 0.336, 1.0)


def shot(path, size=(96, 96), **options):
    character = api.load(path)
    options = {"grid": False, "shadow": False, "background": (0.0, 0.0, 0.0)} | options
    return api.render(character, character.pose(None, 0.0), size, yaw=0, pitch=0, msaa=0, **options)


def centre(img, r=12):
    h, w = img.shape[:2]
    return img[h // 2 - r:h // 2 + r, w // 2 - r:w // 2 + r].reshape(-1, 3).astype(float)


@pytest.mark.parametrize("direction,mirror", [((0.0, 0.45, 1.0), False), ((0.45, 0.0, 1.0), False),
                                              ((0.45, 0.0, 1.0), True), ((-0.3, -0.3, 1.0), False)])
def test_a_normal_map_shades_as_the_normal_it_encodes(tmp_path, direction, mirror):
    """A flat quad whose normal map tilts the normal looks like the quad whose vertex normals are
    tilted so: the derived tangent frame follows +u and the image's up (mirrored UVs too)."""
    d = np.asarray(direction) / np.linalg.norm(direction)
    geometric = d * (-1 if mirror else 1, 1, 1)  # u running right to left mirrors the map's x
    quad(tmp_path / "map.glb", (0, 0, 1), flat_normal_map(d), mirror_u=mirror)
    quad(tmp_path / "geo.glb", geometric, None)
    quad(tmp_path / "flat.glb", (0, 0, 1), None)
    mapped, geo, flat = (centre(shot(tmp_path / f"{n}.glb")).mean(0) for n in ("map", "geo", "flat"))
    assert np.abs(mapped - geo).max() <= 3, (mapped, geo)
    assert np.abs(flat - geo).max() > 10  # the tilt is visible at all


def sphere_pixels(img, background=0):
    mask = np.abs(img.astype(int) - background).sum(axis=2) > 6
    return img[mask].astype(float).mean(axis=1), mask


def test_smooth_metal_mirrors_rough_metal_blurs_and_dielectrics_keep_their_colour(tmp_path):
    specs = [dict(base=GOLD, metallic=1, roughness=r) for r in (0.05, 1.0)]
    specs += [dict(base=(0.8, 0.1, 0.1, 1), metallic=0, roughness=r) for r in (0.05, 1.0)]
    stats = []
    for k, spec in enumerate(specs):
        material_grid(tmp_path / f"s{k}.glb", [spec], columns=1)
        img = shot(tmp_path / f"s{k}.glb", (128, 128))
        lum, mask = sphere_pixels(img)
        assert mask.mean() > 0.1
        stats.append((lum.std(), img[mask].astype(float).mean(axis=0)))
    (smooth_std, _), (rough_std, gold), (_, red_smooth), (_, red_rough) = stats
    assert smooth_std > 2 * rough_std  # the studio's softboxes in sharp reflection, blurred when rough
    assert gold[0] > gold[1] > gold[2]  # metal reflects tinted by its base colour
    for red in (red_smooth, red_rough):
        assert red[0] > 2 * red[1] and red[0] > 2 * red[2]  # diffuse keeps the base colour


def test_alpha_modes(tmp_path):
    checker = np.zeros((64, 64, 4), np.uint8)
    checker[..., :3] = 255
    checker[..., 3] = np.where((np.arange(64)[:, None] // 16 + np.arange(64)[None] // 16) % 2 == 0, 255, 0)
    white = shot_of(tmp_path, "opaque", dict(base=(1, 1, 1, 0.3), roughness=0.5))
    blend = shot_of(tmp_path, "blend", dict(base=(1, 1, 1, 0.3), roughness=0.5, alpha_mode="BLEND"))
    masked = shot_of(tmp_path, "mask", dict(base=(1, 1, 1, 1), base_image=checker, alpha_mode="MASK"))
    c_white, c_blend = centre(white).mean(), centre(blend).mean()
    assert 10 < c_blend < 0.6 * c_white  # 30% of the sphere over black
    lum, mask = sphere_pixels(white)
    _, holes = sphere_pixels(masked)
    assert holes.sum() < 0.8 * mask.sum()  # the transparent squares are cut out
    assert holes.sum() > 0.3 * mask.sum()


def shot_of(tmp_path, name, spec, **options):
    material_grid(tmp_path / f"{name}.glb", [spec], columns=1)
    return shot(tmp_path / f"{name}.glb", (128, 128), **options)


def test_emissive_exposure_and_tone_maps(tmp_path):
    dark = dict(base=(0.02, 0.02, 0.02, 1), roughness=1.0)
    plain = centre(shot_of(tmp_path, "plain", dark)).mean(0)
    glowing = centre(shot_of(tmp_path, "glow", dark | dict(emissive=(1.0, 0.4, 0.1)))).mean(0)
    assert glowing[0] > plain[0] + 100 and glowing[0] > glowing[1] > glowing[2]
    grey = dict(base=(0.5, 0.5, 0.5, 1), roughness=0.6)
    base = centre(shot_of(tmp_path, "g0", grey)).mean()
    brighter = centre(shot_of(tmp_path, "g1", grey, exposure=1.0)).mean()
    aces = centre(shot_of(tmp_path, "g2", grey, tone_map="aces")).mean()
    assert brighter > base + 20
    assert abs(aces - base) > 3  # a different curve


def test_the_ground_shadow_darkens_the_floor_under_the_model(tmp_path):
    path = api.load("assets/skater.glb").model.path
    character = api.load(path)
    pose = character.pose("walk", 0.4)
    lit = api.render(character, pose, (160, 120), msaa=0, shadow=False, grid=False)
    shaded = api.render(character, pose, (160, 120), msaa=0, shadow=True, grid=False)
    diff = lit.astype(int).sum(2) - shaded.astype(int).sum(2)
    assert (diff > 15).sum() > 100  # a patch of floor darker
    assert (diff < -3).sum() == 0  # and nothing brighter


def test_fast_look_is_the_key_fill_ambient_shading(tmp_path):
    character = api.load("assets/skater.glb")
    pose = character.pose("walk", 0.4)
    fast = api.render(character, pose, (160, 120), msaa=0, look="fast")
    pbr = api.render(character, pose, (160, 120), msaa=0, look="pbr")
    assert np.abs(fast.astype(int) - pbr.astype(int)).max() > 20
    again = api.render(character, pose, (160, 120), msaa=0, look="fast")
    assert np.array_equal(fast, again)
