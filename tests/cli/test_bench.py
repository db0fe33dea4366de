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


def test_render_and_parse_bench_json():
    r = run_cli("bench", BUNDLED, "--render", "--frames", "3", "--size", "160x90", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["ms_per_frame_median"] > 0
    r = run_cli("bench", BUNDLED, "--parse", "--frames", "2", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["load_s_median"] > 0
