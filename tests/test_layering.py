"""The layers of ARCHITECTURE.md, enforced on the real import graph.

Every import in viewer/ (absolute or relative, at module level or inside a
function) is resolved to the unit it reaches (viewer.anim, viewer.cli, ...) and
checked against one table of allowed edges; third-party quarantines (moderngl
only in render, imgui only in ui, anim numpy-only) are checked on the same graph.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from tests.conftest import ROOT

PACKAGE = ROOT / "viewer"

# unit -> the units it may import (besides itself). Arrows point down only: anim is the
# bottom, the window (app) and the command line (cli) the top; nothing imports cli but
# __main__, and nothing below app imports app.
ALLOWED = {
    "errors": set(),
    "resources": set(),
    "anim": set(),
    "model": {"anim"},
    "io": {"anim", "errors", "model"},
    "playback": {"anim", "errors", "model"},
    "render": {"anim", "resources", "model"},
    "view_state": set(),
    "ui": {"anim", "playback", "view_state"},
    "session": {"anim", "errors", "io", "playback", "render", "ui", "view_state", "model"},
    "app": {"anim", "errors", "io", "playback", "render", "session", "ui", "view_state", "model"},
    "crowd_app": {"anim", "app", "errors", "io", "playback", "render", "session", "ui", "view_state", "model"},
    "options": {"errors", "playback"},
    "api": {"anim", "errors", "io", "model", "options", "playback", "render", "resources"},
    "audit": {"anim", "api", "errors", "io", "model", "options", "playback", "render", "resources"},
    "cli": {"anim", "api", "app", "audit", "crowd_app", "errors", "io", "model", "options", "playback", "render",
            "resources", "session"},
    "notebook": {"api", "errors", "io", "playback"},
    "__init__": {"api", "audit", "errors", "model", "notebook"},
    "__main__": {"cli"},
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def unit_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def imported_modules(path: Path, source: str | None = None) -> set[str]:
    """Absolute names of everything ``path`` imports, relative imports resolved."""
    mod = module_name(path)
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text() if source is None else source)):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            # "from . import x" may import a submodule x: count both forms
            found |= {target} | {f"{target}.{a.name}" for a in node.names}
    return found


def edges() -> dict[str, set[str]]:
    """file -> the viewer units it imports."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        out[rel] = {unit_of(m) for m in imported_modules(path) if m.startswith("viewer.")}
    return out


def test_every_unit_is_in_the_table():
    units = {unit_of(module_name(p)) for p in PACKAGE.rglob("*.py")}
    assert units <= set(ALLOWED), f"add {sorted(units - set(ALLOWED))} to ALLOWED (and ARCHITECTURE.md)"


def test_imports_follow_the_edge_table():
    bad = []
    for rel, targets in edges().items():
        unit = unit_of(module_name(PACKAGE / rel))
        for target in targets - {unit}:
            if target not in ALLOWED[unit]:
                bad.append(f"{rel}: {unit} -> {target}")
    assert not bad, "imports against the layering:\n" + "\n".join(bad)


@pytest.mark.parametrize("source", ["from ..playback.state import AnimState", "from .. import playback",
                                    "import viewer.playback", "def f():\n    from ..playback import engine"])
def test_the_table_would_catch_an_import_upwards(source):
    # the check itself: any spelling of anim -> playback is an edge the table refuses
    probe = PACKAGE / "anim" / "probe.py"  # never written: only its name places the source
    found = {unit_of(m) for m in imported_modules(probe, source) if m.startswith("viewer.")}
    assert "playback" in found and "playback" not in ALLOWED["anim"]


def test_gl_and_imgui_stay_in_their_packages():
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        found = imported_modules(path)
        if not rel.startswith("render/"):
            assert not any(n.split(".")[0] in ("moderngl", "glcontext", "glfw") for n in found), rel
        if not rel.startswith("ui/"):
            assert not any(n in ("imgui_bundle.imgui", "imgui_bundle.implot") for n in found), rel


@pytest.mark.parametrize("path", sorted((PACKAGE / "anim").rglob("*.py")), ids=lambda p: p.name)
def test_anim_is_pure_numpy(path):
    allowed = {"numpy", "__future__", "dataclasses", "collections", "math", "functools", "typing",
               "viewer.anim"}
    if path.name == "crowd_kernel.py":  # the optional compiled path
        allowed = allowed | {"numba"}
    for name in imported_modules(path):
        top = "viewer.anim" if name.startswith("viewer.anim") else name.split(".")[0]
        assert top in allowed, f"{path.name} imports {name}"
