"""Command-line entry: `viewer [MODEL]` or `viewer COMMAND ...`.

Each command lives in its own module and is imported only when used. Every
expected failure (a bad file, a bad option) ends as one `error: ...` line on
stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import ModelError

COMMANDS = {
    "info": "viewer.cli.info",
    "pose": "viewer.cli.pose",
    "shot": "viewer.cli.shot",
    "bench": "viewer.cli.bench",
    "render-anim": "viewer.cli.render_anim",
    "crowd": "viewer.cli.crowd",
}


class UsageError(Exception):
    """A bad option value; printed as one line."""


def _parser(prog: str) -> argparse.ArgumentParser:
    return argparse.ArgumentParser(prog=prog)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in COMMANDS:
        name, rest = argv[0], argv[1:]
    else:
        name, rest = "open", argv
    if name == "open":
        from . import open_viewer as module
    else:
        import importlib

        module = importlib.import_module(COMMANDS[name])
    parser = argparse.ArgumentParser(
        prog=f"viewer {name}" if name != "open" else "viewer",
        description=module.__doc__.strip().splitlines()[0] if module.__doc__ else None,
    )
    module.add_arguments(parser)
    args = parser.parse_args(rest)
    try:
        return int(module.run(args) or 0)
    except ModelError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except UsageError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
