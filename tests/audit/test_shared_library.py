"""The audit on real files: the shared models and broken copies of them (tools/make_audit_library.py),
each defect found by its code, the clean originals with no finding the README does not explain, and
the foot skate equal to retarget-report's measure of the same clip."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import viewer
from tests.conftest import ROOT, SHARED_MODELS, shared_model

pytestmark = pytest.mark.slow

# What the audit says of the untouched shared models, each explained in the README ("viewer audit").
EXPLAINED = {
    "bvh/01_01.bvh": {"warn.units", "clip.root-motion"},
    "fbx/mixamo.fbx": {"warn.empty-clip"},
    "fbx/animation_with_skeleton.fbx": {"skin.weight-sum", "skin.influences-4", "skeleton.roots"},
    "fbx/morph_test.fbx": set(),
    "fbx/spider.fbx": {"warn.texture", "skeleton.units"},
    "gltf/threejs/Horse.glb": {"skeleton.units"},
    "gltf/threejs/RobotExpressive.glb": {"skin.weight-sum", "clip.quat-flip", "clip.root-motion"},
    "gltf/khronos/AnimatedTriangle.gltf": {"clip.quat-flip"},
    "gltf/khronos/BoxAnimated.glb": {"clip.quat-flip"},
    "gltf/asset-generator/Animation_Node/Animation_Node_02.gltf": {"clip.scale-keys"},
    "gltf/asset-generator/Animation_NodeMisc/Animation_NodeMisc_03.gltf": {"warn.texture", "clip.duration"},
    "x/anim_test.x": {"warn.reference", "skin.unweighted", "skin.weight-sum", "skeleton.roots"},
    "x/malformed_skinweights_oob.x": {"load.error"},
    "x/tiny.x": {"skeleton.units"},
}
MISSING_TEXTURE = {"warn.texture"}  # the asset-generator's NodeMisc folder ships without its Textures/


def _library_tool():
    spec = importlib.util.spec_from_file_location("make_audit_library", ROOT / "tools" / "make_audit_library.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def audited(tmp_path_factory):
    if not (SHARED_MODELS / "gltf/khronos/CesiumMan.glb").exists():
        pytest.skip("../shared/models is absent")
    folder = tmp_path_factory.mktemp("library")
    manifest = _library_tool().build(folder, SHARED_MODELS, copies=1)
    out = tmp_path_factory.mktemp("audit")
    report = viewer.audit([str(folder), str(SHARED_MODELS)], out=out, jobs=2, thumbnails="still")
    return folder, manifest, {a.path: a for a in report.assets}


def test_each_broken_copy_is_found_by_its_code(audited):
    folder, manifest, records = audited
    for rel, entry in manifest.items():
        if entry["expect"] is None:
            continue
        got = {f.code for f in records[str(folder / rel)].findings}
        assert got == set(entry["expect"]), (rel, records[str(folder / rel)].findings)


def test_clean_originals_have_only_what_the_readme_explains(audited):
    _, _, records = audited
    for path, record in records.items():
        if not path.startswith(str(SHARED_MODELS)):
            continue
        rel = path[len(str(SHARED_MODELS)) + 1:]
        allowed = EXPLAINED.get(rel, set()) | (MISSING_TEXTURE if "Animation_NodeMisc" in rel else set())
        got = {f.code for f in record.findings}
        assert got == allowed, (rel, [f.message for f in record.findings])
        assert record.status == ("failed" if "malformed" in rel else "ok"), rel


def test_copies_with_renamed_joints_audit_like_their_originals(audited):
    folder, manifest, records = audited
    for rel, entry in manifest.items():
        if entry["expect"] is None:
            original = records[str(SHARED_MODELS / entry["from"])]
            copy = records[str(folder / rel)]
            assert [f.code for f in copy.findings] == [f.code for f in original.findings], rel
            assert copy.figures == original.figures, rel


def test_foot_skate_equals_retarget_reports_measure():
    """The same clip measured by both: the CMU take retargeted onto Xbot."""
    from viewer.audit.check_motion import measure_clip
    from viewer.audit.facts import gather
    from viewer.cli.retarget_report import measure

    source = viewer.load(shared_model("bvh/01_01.bvh")).model
    target = viewer.load(shared_model("gltf/threejs/Xbot.glb"))
    name = target.with_motion(None, {"motion": str(SHARED_MODELS / "bvh/01_01.bvh")})
    report = measure(source, target.model, name, frames=600)
    clip = target.model.clip(name)
    stats, _ = measure_clip(target.model, clip, gather(target.model))
    assert stats["frames_measured"] == 600  # 23 s at 30 frames a second, capped: the report's 600 frames
    for side in ("left", "right"):
        assert stats["foot_skate_cm_s"][side] == pytest.approx(report["foot_skate"][side]["raw_cm_s"], rel=1e-9)
    assert np.isfinite(stats["seam_cm"])


def test_joints_shared_by_two_skins_count_once(audited):
    _, _, records = audited
    robot = records[str(SHARED_MODELS / "gltf/threejs/RobotExpressive.glb")]
    model = viewer.load(SHARED_MODELS / "gltf/threejs/RobotExpressive.glb").model
    assert len(model.skins) == 2
    assert robot.figures["joints"] == len({int(j) for s in model.skins for j in s.joints})
    assert robot.figures["joints"] < sum(len(s.joints) for s in model.skins)
