"""Shared test helpers: the third-party models folder and running the CLI as a process."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest_plugins = ["tests.xwindow"]  # the `display` fixture (a private Xvfb) for the window tests

ROOT = Path(__file__).resolve().parent.parent
SHARED_MODELS = (ROOT / ".." / "shared" / "models").resolve()


def pytest_addoption(parser):
    parser.addoption("--update-goldens", action="store_true",
                     help="rewrite tests/render/goldens/*.png from the current renderer")


def shared_model(rel: str) -> Path:
    """A file under ../shared/models, or skip the test with the reason."""
    path = SHARED_MODELS / rel
    if not path.exists():
        pytest.skip(f"third-party model {rel} not present (../shared/models is absent)")
    return path


def shared_gltf_files() -> list[Path]:
    base = SHARED_MODELS / "gltf"
    if not base.exists():
        return []
    return sorted(p for p in base.rglob("*") if p.suffix in (".gltf", ".glb"))


def run_cli(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return subprocess.run([sys.executable, "-m", "viewer", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout, env=env)
