"""No function in viewer/ or tools/ is longer than 60 lines (the developers' guide), but the numba
kernel's, which is one fused loop nest on purpose."""

import ast

from tests.conftest import ROOT

LIMIT = 60
EXEMPT = {"viewer/anim/crowd_kernel.py"}  # compiled: splitting it would cost the speed it exists for
# TEMPORARY: the bench's CPU run is being rewritten by its owner in the same round (issue 14, item 6).
TEMPORARY_FUNCTIONS = {("viewer/cli/bench.py", "run_cpu")}


def long_functions():
    for folder in ("viewer", "tools"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            if rel in EXEMPT:
                continue
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = node.end_lineno - node.lineno + 1
                    if length > LIMIT and (rel, node.name) not in TEMPORARY_FUNCTIONS:
                        yield f"{rel}:{node.lineno} {node.name} ({length} lines)"


def test_no_function_is_longer_than_60_lines():
    found = list(long_functions())
    assert not found, "split these:\n" + "\n".join(found)


def test_the_allow_lists_name_real_files():
    for rel in EXEMPT | {f for f, _ in TEMPORARY_FUNCTIONS}:
        assert (ROOT / rel).exists(), f"{rel} is gone: drop it from the allow-list"
