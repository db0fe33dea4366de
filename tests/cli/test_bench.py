"""`viewer bench`: the JSON it prints, for both CPU backends, the renderer and the parser."""

import json

import pytest

from tests.conftest import ROOT, run_cli

BUNDLED = ROOT / "assets" / "skater.glb"


@pytest.mark.parametrize("instances", [1, 40])
@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_cpu_bench_json(instances, backend):
    if backend == "numba":
        pytest.importorskip("numba")
    r = run_cli("bench", BUNDLED, "--instances", instances, "--frames", "5", "--backend", backend, "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["backend"] == backend and out["instances"] == instances and out["joints"] == 26
    assert out["ms_per_frame_median"] > 0 and out["ns_per_joint"] > 0
    assert out["machine"]["model"] and isinstance(out["machine"]["vector_extensions"], list)
    if backend == "numba":
        assert out["machine"]["numba_target"]["cpu_name"]


def test_render_and_parse_bench_json():
    r = run_cli("bench", BUNDLED, "--render", "--frames", "3", "--size", "160x90", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["ms_per_frame_median"] > 0
    r = run_cli("bench", BUNDLED, "--parse", "--frames", "2", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["load_s_median"] > 0


def _dump(tmp_path, name, *options):
    path = tmp_path / f"{name}.npz"
    r = run_cli("bench", BUNDLED, "--instances", "24", "--frames", "2", "--warmup", "0", "--json",
                "--dump", path, *options)
    assert r.returncode == 0, r.stderr
    import numpy as np

    return json.loads(r.stdout), dict(np.load(path))


def test_cpu_bench_honours_clip_blend_interp_and_shake(tmp_path):
    import numpy as np

    base, a = _dump(tmp_path, "base", "--backend", "numpy", "--clip", "ride", "--blend", "wave:0.25")
    assert (base["clip_a"], base["clip_b"], base["weight"]) == ("ride", "wave", "fixed/0.25")
    assert np.all(a["weight_b"] == 0.25)
    info, near = _dump(tmp_path, "near", "--backend", "numpy", "--clip", "ride", "--blend", "wave:0.25",
                       "--interp", "nearest")
    assert info["interp"] == "nearest" and not np.allclose(near["palettes"], a["palettes"])
    info, calm = _dump(tmp_path, "calm", "--backend", "numpy", "--clip", "ride", "--blend", "wave:0.25",
                       "--no-shake")
    assert info["shake"] == "none" and np.all(calm["shake"] == 0) and not np.allclose(calm["palettes"], a["palettes"])
    info, shiver = _dump(tmp_path, "shiver", "--backend", "numpy", "--clip", "ride", "--shake", "shiver",
                         "--shake-set", "amplitude=0.7")
    assert info["shake"].startswith("shiver")
    assert np.abs(shiver["shake"]).max() > np.abs(a["shake"]).max()  # arm-shake's amplitude is 0.3
    info, loop = _dump(tmp_path, "once", "--backend", "numpy", "--clip", "wave", "--loop", "once", "--time", "50")
    assert info["loop"] == "once" and np.allclose(loop["time_a"], loop["time_a"][0])  # all held at the end


@pytest.mark.parametrize("interp", ["auto", "nearest", "cubic"])
def test_cpu_bench_kernel_matches_numpy_under_options(tmp_path, interp):
    pytest.importorskip("numba")
    import numpy as np

    opts = ("--clip", "walk", "--crossfade", "ride", "--at", "0.5", "--interp", interp, "--shake", "head-bob")
    _, ref = _dump(tmp_path, "ref", "--backend", "numpy", *opts)
    _, fast = _dump(tmp_path, "fast", "--backend", "numba", "--threads", "2", *opts)
    np.testing.assert_allclose(fast["palettes"], ref["palettes"], atol=2e-6)
    assert 0 < fast["weight_b"].max() and fast["weight_b"].min() < 1


@pytest.mark.parametrize("option", [("--layer", "wave:spine"), ("--additive", "wave"), ("--then", "ride"),
                                    ("--spring", "spine"), ("--threads", "0"), ("--clip", "nope"),
                                    ("--clip", "none"), ("--blend", "ride:0.5", "--crossfade", "wave")])
def test_cpu_bench_refuses_what_it_cannot_honour(option):
    r = run_cli("bench", BUNDLED, "--instances", "4", "--frames", "1", *option)
    assert r.returncode == 2 and r.stderr.startswith("error: ") and len(r.stderr.strip().splitlines()) == 1, \
        r.stderr


def test_render_bench_honours_animation_options():
    a = run_cli("bench", BUNDLED, "--render", "--frames", "2", "--size", "64x36", "--json", "--clip", "wave",
                "--shake", "arm-shake")
    assert a.returncode == 0, a.stderr
    assert json.loads(a.stdout)["clip"] == "wave"
    bad = run_cli("bench", BUNDLED, "--render", "--frames", "2", "--size", "64x36", "--layer", "nope:spine")
    assert bad.returncode == 2 and bad.stderr.startswith("error: ")


@pytest.mark.parametrize("load,spin", [(0.3, "300000"), (40.0, "0")])
def test_the_pool_spins_only_where_a_core_is_free(monkeypatch, load, spin):
    import os

    from viewer.cli.crowd_options import polite_thread_pool

    for name in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT"):  # set, then removed: restored after the test
        monkeypatch.setenv(name, "")
        monkeypatch.delenv(name)
    monkeypatch.setattr(os, "getloadavg", lambda: (load, load, load))
    polite_thread_pool()
    assert os.environ["OMP_WAIT_POLICY"] == "PASSIVE" and os.environ["GOMP_SPINCOUNT"] == spin


def test_the_in_place_inputs_are_the_tasks_inputs():
    """The default task's frame inputs written in place (many characters, a few) equal CrowdTask.inputs."""
    import argparse

    import numpy as np

    from viewer.anim.crowd import CrowdPipeline
    from viewer.cli import bench
    from viewer.cli.bench_task import CrowdTask

    p = argparse.ArgumentParser()
    bench.add_arguments(p)
    task = CrowdTask.from_args(p.parse_args([str(BUNDLED), "--clip", "walk"]))
    pipe = CrowdPipeline(task.model.skeleton, task.skin, task.clip_a, task.clip_b, task.modifiers, task.shake.trans,
                         task.shake.rot, task.unit, "numpy")
    for n in (3, 100):
        call = pipe.prepare(n)
        task.fill(call)(3.7)
        ta, tb, w, f = task.inputs(n)(3.7)
        np.testing.assert_allclose(call.times, np.stack([ta, tb], 1), rtol=0, atol=1e-12)
        np.testing.assert_allclose(call.weights, np.stack([1 - w, w], 1), rtol=0, atol=1e-12)
        np.testing.assert_allclose(call.shake, f, rtol=0, atol=1e-12)
