"""Files shipped with the package: shaders and the bundled character.

Installed, they live in the `viewer.shaders` / `viewer.assets` packages of the
wheel; in a source checkout they are the repo's top-level shaders/ and assets/.
"""

from __future__ import annotations

from functools import cache
from importlib import resources
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
CHARACTER = "skater.glb"


def _package_dir(package: str, fallback: str) -> Path:
    try:
        path = Path(str(resources.files(package)))
        if path.is_dir():
            return path
    except (ModuleNotFoundError, TypeError):
        pass
    return REPO_ROOT / fallback


@cache
def shader_dir() -> Path:
    return _package_dir("viewer.shaders", "shaders")


@cache
def asset_dir() -> Path:
    return _package_dir("viewer.assets", "assets")


def shader_source(name: str) -> str:
    return (shader_dir() / name).read_text()


def bundled_character() -> Path:
    return asset_dir() / CHARACTER
