"""The one error type the readers raise: it names the file and the problem in one line."""

from __future__ import annotations

from pathlib import Path


class UsageError(Exception):
    """A bad option value (command line or API); printed as one line."""


class ModelError(Exception):
    """A model file that cannot be loaded; ``str()`` is the one-line message the CLI prints."""

    def __init__(self, path: str | Path, problem: str):
        self.path = Path(path)
        self.problem = problem
        super().__init__(f"{self.path.name}: {problem}")
