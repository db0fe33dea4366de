"""The front end ships built, with three's licence, inside the package; a missing build says how to make it."""

from __future__ import annotations

import subprocess
import sys
import zipfile

import pytest

from tests.conftest import ROOT
from viewer.errors import UsageError
from viewer.notebook import frontend

pytestmark = pytest.mark.usefixtures("bundle")


def test_the_bundle_is_self_contained():
    text = frontend.bundle_text()
    assert "Three.js Authors" in text and "SPDX-License-Identifier: MIT" in text
    assert "import " not in text.split("export{")[0][:2000]  # three is inside: no imports to resolve
    assert not any(cdn in text for cdn in ("unpkg.com", "jsdelivr", "cdnjs", "esm.sh", "skypack"))
    assert "MIT License" in frontend.LICENSE.read_text()


def test_a_missing_bundle_names_the_build(monkeypatch, tmp_path):
    monkeypatch.setattr(frontend, "BUNDLE", tmp_path / "widget.js")
    with pytest.raises(UsageError, match="build_notebook_js"):
        frontend.bundle_text()


@pytest.mark.slow  # builds the wheel
def test_the_wheel_carries_the_front_end(tmp_path):
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                        "-w", str(tmp_path), str(ROOT)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    names = set(zipfile.ZipFile(next(tmp_path.glob("viewer-*.whl"))).namelist())
    assert {"viewer/notebook/static/widget.js", "viewer/notebook/static/THREE_LICENSE"} <= names
