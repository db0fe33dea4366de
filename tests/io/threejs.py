"""three.js (npm `three`) run in node as an independent reference for FBX and BVH poses.

`make test` installs three.js into .venv/node_three (outside the sources, with npm); tests that
need it skip with the reason when node or that install is missing.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
NODE_DIR = ROOT / ".venv" / "node_three"
SCRIPTS = ROOT / "tools" / "threejs_reference"


def require_three() -> Path:
    if shutil.which("node") is None:
        pytest.skip("node is not installed (make test installs nodejs and npm)")
    if not (NODE_DIR / "node_modules" / "three" / "package.json").exists():
        pytest.skip(f"three.js is not installed in {NODE_DIR} (run make test, or: "
                    f"npm install --prefix {NODE_DIR} three@0.170)")
    return NODE_DIR


def run_script(name: str, args: list, tmp_path: Path, timeout: float = 300) -> tuple[dict, np.ndarray]:
    """Run tools/threejs_reference/NAME beside three.js; returns its JSON and float32 data."""
    folder = require_three()
    script = folder / name
    shutil.copyfile(SCRIPTS / name, script)  # ESM resolves `three` from the script's own folder
    prefix = tmp_path / "three"
    subprocess.run(["node", str(script), str(args[0]), str(prefix), *map(str, args[1:])], check=True,
                   capture_output=True, timeout=timeout, cwd=folder)
    info = json.loads(Path(f"{prefix}.json").read_text())
    return info, np.fromfile(f"{prefix}.bin", np.float32)
