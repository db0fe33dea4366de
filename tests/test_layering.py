"""DESIGN.md's quarantine: only viewer/render imports moderngl, only viewer/ui imports imgui;
viewer/anim is numpy alone."""

import ast
from pathlib import Path

from tests.conftest import ROOT

PACKAGE = ROOT / "viewer"


def imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
    return names


def test_gl_and_imgui_stay_in_their_packages():
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        found = imports(path)
        if not rel.startswith("render/"):
            assert not any(n.split(".")[0] in ("moderngl", "glcontext", "glfw") for n in found), rel
        if not rel.startswith("ui/"):
            assert not any(n in ("imgui_bundle.imgui", "imgui_bundle.implot") for n in found), rel


def test_anim_is_pure_numpy():
    allowed = {"numpy", "__future__", "dataclasses", "collections", "math", "functools"}
    for path in (PACKAGE / "anim").rglob("*.py"):
        if path.name == "crowd_kernel.py":  # the optional compiled path
            allowed_here = allowed | {"numba"}
        else:
            allowed_here = allowed
        for name in imports(path):
            assert name.split(".")[0] in allowed_here, f"{path.name} imports {name}"
