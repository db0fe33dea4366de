"""The FBX reader: the shared files, ufbx's own evaluation of them, and broken files.

The runtime's poses are checked against ufbx.evaluate_scene (the library's direct evaluation of
the FBX transform chain and skinning, no baking): node world matrices and skinned vertices. That
checks this reader's extraction, keys and the runtime; tests/io/test_fbx_threejs.py checks
against an implementation that shares nothing with ufbx. Vertices with more than four
influences are left out of the skinning comparison (the runtime keeps eight; these files have
at most four). Between frames: tests/io/test_fbx_sampling.py.
"""

import subprocess
import sys

import numpy as np
import pytest

from tests.conftest import ROOT, run_cli, shared_model
from tests.io.test_bad_input import assert_one_line_error
from tests.io.test_fbx_threejs import match_corners, our_vertices
from viewer.anim.pose import evaluate
from viewer.errors import ModelError
from viewer.io import fbx_process as fbx_reader
from viewer.io import load

SHARED = ["mixamo.fbx", "animation_with_skeleton.fbx", "morph_test.fbx", "spider.fbx"]


@pytest.fixture(scope="module", params=SHARED)
def shared(request):
    return load(shared_model(f"fbx/{request.param}"))


def test_shared_files_load_y_up_in_metres(shared):
    lo = np.full(3, np.inf)
    hi = -lo
    pose = evaluate(shared.skeleton, shared.skins, None, [0.0])
    for m in shared.meshes:
        for p in m.primitives:
            w = pose.world[0, m.node] if m.skin is None else np.eye(4)
            q = p.positions @ w[:3, :3].T + w[:3, 3]
            lo, hi = np.minimum(lo, q.min(0)), np.maximum(hi, q.max(0))
            assert len(p.indices) % 3 == 0 and p.indices.max() < p.vertex_count
            assert np.allclose(np.linalg.norm(p.normals, axis=1), 1, atol=1e-5)
    assert np.all(np.isfinite(lo)) and shared.source["fbx_version"] >= 7000
    assert shared.source["up"].startswith("Y")
    if shared.path.name == "mixamo.fbx":
        assert 1.5 < hi[1] - lo[1] < 2.0  # a standing person, in metres
        assert [c.name for c in shared.clips] == ["mixamo.com"]
        assert shared.source["max_influences"] <= 4 and len(shared.skins) == 2
    if shared.path.name == "morph_test.fbx":
        # the blend shape is a morph target of its mesh, as glTF's are (no longer kept aside in source)
        assert shared.source["morph_targets"]
        (mesh,) = [m for m in shared.meshes if m.target_names]
        assert mesh.target_names == ("Key 1",) and shared.skeleton.morph.size == 1
        moved = np.abs(mesh.primitives[0].targets.positions[0]).max(axis=1) > 0
        assert 0 < moved.sum() < mesh.primitives[0].vertex_count


# Key times (frame multiples) must agree exactly; between keys the clip interpolates keys that
# follow ufbx's evaluation of the curves (fbx_sampling): a bounded difference, checked tightly
# in tests/io/test_fbx_sampling.py.
@pytest.mark.slow
@pytest.mark.parametrize("name, times, tolerance", [
    ("mixamo.fbx", [0.0, 2.5, 16.5], 1e-4), ("mixamo.fbx", [7.77, 3.0166], 1e-2),
    ("animation_with_skeleton.fbx", [0.0, 0.25, 0.5, 0.8333333333], 1e-4),
    ("animation_with_skeleton.fbx", [0.2, 0.81], 1e-2)])
def test_poses_agree_with_ufbx_evaluation(tmp_path, name, times, tolerance):
    path = shared_model(f"fbx/{name}")
    model = load(path)
    clip = model.clips[0]
    stack = {"mixamo.fbx": 1, "animation_with_skeleton.fbx": 0}[name]
    out = tmp_path / "ufbx.npz"
    subprocess.run([sys.executable, str(ROOT / "tools/fbx_compare/ufbx_evaluate.py"), str(path), str(stack),
                    str(out), *map(str, times)], check=True, capture_output=True, timeout=120)
    ref = np.load(out)
    names = list(ref["names"])
    assert names[0] == "" and "" not in model.skeleton.names  # ufbx's synthetic root is no joint here
    ref_rows = [i for i, n in enumerate(names) if n]
    index = [model.skeleton.names.index(names[i]) for i in ref_rows]
    mesh = model.meshes[0]
    cand = match_corners(our_vertices(model, clip, times[0])[model.skeleton.names[mesh.node]][0],
                         ref["bind"], 1e-6)
    few = ref["influences"] <= 4
    assert few.mean() > 0.3
    for k, t in enumerate(times):
        pose = evaluate(model.skeleton, model.skins, clip, [t])
        world = ref[f"world{k}"][ref_rows]
        size = np.ptp(world[:, :3, 3], axis=0).max()
        world_tolerance = 1e-9 if tolerance <= 1e-4 else tolerance
        assert np.abs(pose.world[0, index, :3, :] - world[:, :3, :]).max() <= world_tolerance * max(size, 1)
        ours = our_vertices(model, clip, t)[model.skeleton.names[mesh.node]][1]
        theirs = ref[f"skinned{k}"]
        err = np.linalg.norm(ours[np.maximum(cand, 0)] - theirs[:, None], axis=2)
        err = np.where(cand >= 0, err, np.inf).min(axis=1)[few]
        assert err.max() <= tolerance * np.ptp(theirs, axis=0).max(), (t, err.max())


def broken_copies(tmp_path):
    data = shared_model("fbx/mixamo.fbx").read_bytes()
    rng = np.random.default_rng(5)
    corrupt = bytearray(data)
    for i in rng.choice(np.arange(64, len(data)), len(data) // 300, replace=False):
        corrupt[i] = int(rng.integers(256))
    cases = {"truncated.fbx": data[: len(data) // 3], "header_only.fbx": data[:27],
             "corrupted.fbx": bytes(corrupt), "empty.fbx": b"", "text.fbx": b"this is not an FBX file\n" * 10,
             "ascii_broken.fbx": b"; FBX 7.4.0 project file\nFBXHeaderExtension:  {\n  FBXVersion: 7400\n"}
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
    return list(cases)


def test_broken_files_give_one_line_and_exit_2(tmp_path):
    for name in broken_copies(tmp_path):
        result = run_cli("info", tmp_path / name)
        if result.returncode == 0:  # a damaged file ufbx still reads: it must then load cleanly
            assert "Traceback" not in result.stderr
            continue
        assert_one_line_error(result, name)


def test_a_crash_in_the_library_is_an_error_line(tmp_path, monkeypatch):
    path = tmp_path / "crash.fbx"
    path.write_bytes(b"Kaydara FBX Binary  \x00")

    def crashed(*args, **kwargs):
        return subprocess.CompletedProcess(args, -11, b"", b"")

    monkeypatch.setattr(fbx_reader.subprocess, "run", crashed)
    with pytest.raises(ModelError, match=r"crashed reading the file \(signal 11\)"):
        load(path)


def test_a_hanging_parse_is_stopped(tmp_path, monkeypatch):
    path = tmp_path / "hang.fbx"
    path.write_bytes(b"Kaydara FBX Binary  \x00")

    def hung(*args, **kwargs):
        raise subprocess.TimeoutExpired(args, kwargs.get("timeout"))

    monkeypatch.setattr(fbx_reader.subprocess, "run", hung)
    with pytest.raises(ModelError, match="took longer than"):
        load(path)


def test_cli_info_reports_fbx_facts():
    result = run_cli("info", shared_model("fbx/mixamo.fbx"))
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "FBX 7.7 binary" in out and "30 fps" in out and "max influences per vertex" in out
    assert "clip 0 'mixamo.com'" in out


def test_the_worker_s_memory_cap_fails_cleanly():
    """A parse that needs more than the cap (here a tiny one) is one line and status 3, not a crash."""
    code = ("import sys, viewer.io.fbx_worker as w; w.MEMORY_FLOOR = 30 << 20; w.MEMORY_HEADROOM = 0; "
            "w.MEMORY_PER_FILE_BYTE = 0; sys.exit(w.main([sys.argv[1]]))")
    p = subprocess.run([sys.executable, "-c", code, str(shared_model("fbx/mixamo.fbx"))], capture_output=True,
                       timeout=120, cwd=ROOT)
    assert p.returncode == 3 and p.stdout == b""
    assert p.stderr.decode().strip().count("\n") == 0 and "memory" in p.stderr.decode().lower()


def test_a_parser_that_cannot_start_is_an_error_line(tmp_path, monkeypatch):
    path = tmp_path / "any.fbx"
    path.write_bytes(b"Kaydara FBX Binary  \x00")

    def cannot(*args, **kwargs):
        raise OSError(12, "Cannot allocate memory")

    monkeypatch.setattr(fbx_reader.subprocess, "run", cannot)
    with pytest.raises(ModelError, match="cannot start the FBX parser"):
        load(path)
