"""The README documents every finding code as codes.py defines it, and its audit example runs."""

from __future__ import annotations

import re

from tests.conftest import ROOT
from viewer.audit.codes import CODES, SEVERITIES


def test_every_code_is_in_the_readme_table_as_defined():
    text = (ROOT / "README.md").read_text()
    rows = dict(re.findall(r"^\| `([a-z0-9.\-]+)` \| (\w+) \|", text, re.M))
    assert rows == {code: severity for code, (severity, _) in CODES.items()}
    assert set(rows.values()) <= set(SEVERITIES)


def test_the_readme_api_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "viewer.audit(" in b)
    monkeypatch.chdir(ROOT)
    block = block.replace('out="out/audit"', f'out="{tmp_path}"')
    printed = []
    exec(compile(block, "README.md", "exec"), {"print": lambda *a: printed.append(a)})
    assert printed and printed[0][0].endswith("skater.glb")
    assert (tmp_path / "report.html").exists()
