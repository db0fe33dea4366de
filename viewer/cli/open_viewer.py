"""Open the viewer on a model (the bundled character by default)."""

from __future__ import annotations


def add_arguments(p):
    p.add_argument("model", nargs="?", default=None, help="a model file (default: the bundled character)")


def run(args) -> int:
    from .. import resources

    path = args.model or str(resources.bundled_character())
    from .common import load_model
    from .info import summarize

    model = load_model(path)
    info = summarize(model)
    print(f"{path}: {info['nodes']} nodes, {info['vertices']} vertices, {len(info['clips'])} clips")
    print("the interactive window is not built yet; use `viewer info` / `viewer pose`")
    return 0
