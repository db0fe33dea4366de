"""Command-line entry: `viewer [MODEL]` or `viewer COMMAND ...`.

Each command lives in its own module and is imported only when used. Every
expected failure (a bad file, a bad option) ends as one `error: ...` line on
stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

from ..errors import ModelError, UsageError

COMMANDS = {
    "info": "viewer.cli.info",
    "pose": "viewer.cli.pose",
    "shot": "viewer.cli.shot",
    "bench": "viewer.cli.bench",
    "render-anim": "viewer.cli.render_anim",
    "crowd": "viewer.cli.crowd",
    "retarget-report": "viewer.cli.retarget_report",
    "export": "viewer.cli.export",
    "map": "viewer.cli.map",
    "audit": "viewer.cli.audit",
}


class _Parser(argparse.ArgumentParser):
    """argparse with its error as one line (the option and the problem), not the whole usage first."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} ({self.prog} --help lists the options)\n")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["open"] and not Path("open").exists():  # `viewer open MODEL` says what `viewer MODEL` does
        argv = argv[1:]
    if argv and argv[0] in COMMANDS:
        name, rest = argv[0], argv[1:]
    else:
        name, rest = "open", argv
    if name == "open":
        from . import open_viewer as module
    else:
        import importlib

        module = importlib.import_module(COMMANDS[name])
    parser = _Parser(
        prog=f"viewer {name}" if name != "open" else "viewer",
        description=module.__doc__.strip().splitlines()[0] if module.__doc__ else None,
    )
    module.add_arguments(parser)
    args = parser.parse_args(rest)
    # Python warnings (numpy's RuntimeWarnings, say) become `warning:` lines, printed once the command
    # has succeeded: a failing command prints its one error line and nothing else. The window prints
    # them as they come.
    with warnings.catch_warnings(record=name != "open") as caught:
        if name == "open":
            warnings.showwarning = _show_warning
        try:
            status = int(module.run(args) or 0)
        except (ModelError, UsageError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            return 130
        except Exception as e:  # a bug, not bad input; still one line, naming the file being worked on
            if os.environ.get("VIEWER_DEBUG"):
                raise
            subject = getattr(args, "model", None)
            where = f"{Path(subject).name}: " if subject else ""
            print(f"error: {where}internal error ({type(e).__name__}: {e}); VIEWER_DEBUG=1 shows the traceback",
                  file=sys.stderr)
            return 2
    for message in dict.fromkeys(str(w.message) for w in caught or []):
        print(f"warning: {message}", file=sys.stderr)
    return status


def _show_warning(message, *_details):
    print(f"warning: {message}", file=sys.stderr)
