"""Every hostile input in ../shared/fuzz-found gives a model or one clean error line, within 20 s and a
4 GB address space, for each command that reads a model (the promise in the README)."""

import resource
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

FOUND = (ROOT / ".." / "shared" / "fuzz-found").resolve()
MODELS = sorted(p for p in FOUND.glob("*/model.*")) if FOUND.exists() else []
ADDRESS_SPACE = 4_000_000_000


def _limit():
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))


def run_limited(*args, cwd):
    return subprocess.run([sys.executable, "-m", "viewer", *map(str, args)], capture_output=True, text=True,
                          timeout=20, cwd=cwd, preexec_fn=_limit, env={"PATH": "/usr/bin:/bin"})


def assert_model_or_one_line(r):
    lines = r.stderr.splitlines()
    if r.returncode == 0:
        assert all(line.startswith("warning: ") for line in lines), r.stderr
    else:
        assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: "), r.stderr


@pytest.mark.slow  # a limited process per file
@pytest.mark.skipif(not MODELS, reason="../shared/fuzz-found is absent")
@pytest.mark.parametrize("model", MODELS, ids=lambda p: p.parent.name)
def test_hostile_input_gives_a_model_or_one_line(model, tmp_path):
    assert_model_or_one_line(run_limited("pose", model, "--out", tmp_path / "p.npz", cwd=tmp_path))
    if model.parent.name.startswith("13_"):  # the one that used to break only in `shot`
        assert_model_or_one_line(run_limited("shot", model, "--out", tmp_path / "s.png", "--size", "64x48",
                                             cwd=tmp_path))


@pytest.mark.skipif(not MODELS, reason="../shared/fuzz-found is absent")
def test_the_sdk_texture_folder_case_loads_with_a_warning(tmp_path):
    model = Path(FOUND / "04_x_texture_in_missing_folder" / "model.x")
    r = run_limited("pose", model, "--out", tmp_path / "p.npz", cwd=tmp_path)
    assert r.returncode == 0 and r.stderr.count("warning: ") == 1 and "not found" in r.stderr, r.stderr
