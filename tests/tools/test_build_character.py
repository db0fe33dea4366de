"""tools/build_character.py writes assets/skater.glb byte for byte (the asset is reproducible)."""

import subprocess
import sys

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.slow


def test_the_script_reproduces_the_bundled_character(tmp_path):
    out = tmp_path / "skater.glb"
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "build_character.py"), str(out)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    built, shipped = out.read_bytes(), (ROOT / "assets" / "skater.glb").read_bytes()
    assert len(built) == len(shipped), "run `make character` and commit assets/skater.glb"
    assert built == shipped, "run `make character` and commit assets/skater.glb"
