"""viewer.show from the package's top (loaded lazily, as load / audit are) and the README's notebook
example, run as written from a scratch folder."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from tests.conftest import ROOT

pytestmark = pytest.mark.usefixtures("bundle")
pytest.importorskip("anywidget", reason="the notebook extra is not installed (pip install -e '.[notebook]')")


def test_show_is_lazy_and_documented():
    code = ("import sys, viewer; "
            "print(callable(viewer.show), 'anywidget' in sys.modules, 'viewer.notebook' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.stdout.split() == ["True", "False", "False"], r.stderr
    import viewer

    assert "driver" in viewer.show.__doc__ and "show" in viewer.__all__


@pytest.mark.slow
def test_the_readme_notebook_example_runs(tmp_path):
    text = (ROOT / "README.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "viewer.show(" in b)
    code = block.replace('"assets/', f'"{ROOT}/assets/') + "\nprint(w.time, len(live.palette) > 0)\n"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["0.8", "True"] and (tmp_path / "skater.html").is_file()
