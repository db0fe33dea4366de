"""Open the viewer on a model (the bundled character by default).

The interactive window is not built yet: until it is, this renders the model
headless (EGL) to out/<model>.png and prints the path.
"""

from __future__ import annotations

from pathlib import Path


def add_arguments(p):
    from .shot import add_view_arguments

    add_view_arguments(p)
    p.set_defaults(model=None)
    # the model is optional here: the bundled character by default
    for action in p._actions:
        if action.dest == "model":
            action.nargs = "?"
            action.help = "a .glb / .gltf file (default: the bundled character)"
    p.add_argument("--out", default=None, help="PNG path (default: out/<model>.png)")


def run(args) -> int:
    from .. import resources
    from . import shot

    if args.model is None:
        args.model = str(resources.bundled_character())
    if args.out is None:
        out = Path("out").resolve()
        out.mkdir(exist_ok=True)
        args.out = str(out / (Path(args.model).stem + ".png"))
    print("the interactive window is not built yet; rendering headless instead:")
    return shot.run(args)
