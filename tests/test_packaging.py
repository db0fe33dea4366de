"""The wheel carries every package, the shaders and the bundled character."""

import subprocess
import sys
import zipfile

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.slow  # builds the wheel


def test_wheel_contents(tmp_path):
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                        "-q", "-w", str(tmp_path), str(ROOT)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    wheel = next(tmp_path.glob("viewer-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    sources = {p.relative_to(ROOT).as_posix() for p in (ROOT / "viewer").rglob("*.py")}
    missing = sorted(s for s in sources if s not in names)
    assert not missing, f"modules missing from the wheel (add their packages to pyproject): {missing}"
    for shader in (ROOT / "shaders").glob("*.*"):
        if shader.suffix in (".vert", ".frag"):
            assert f"viewer/shaders/{shader.name}" in names
    assert "viewer/assets/skater.glb" in names
