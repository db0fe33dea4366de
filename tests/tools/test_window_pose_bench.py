"""tools/window_pose_bench.py: the window's pose cost per state, with the path each took (in-process)."""

import json

import pytest

from tests.conftest import ROOT
from tools import window_pose_bench


def test_every_state_is_timed_and_the_mixes_take_the_kernel(capsys):
    pytest.importorskip("numba")
    assert window_pose_bench.main([str(ROOT / "assets" / "skater.glb"), "--frames", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["states"]) == 4 and out["machine"]["model"]
    for name, row in out["states"].items():
        assert row["route"] == "kernel", name  # three clips blended included
        assert 0 < row["ms_min"] <= row["ms_median"]
