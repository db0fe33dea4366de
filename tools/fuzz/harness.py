"""The one fuzz check every target shares: the reader's promise on one input.

An input is written to a scratch folder as ``model.<suffix>`` and loaded the way ``viewer.io.load``
does, but without load's catch-all: a ModelError (the one-line refusal) is the promised answer;
any other exception, a Python warning during the load, or a loaded model that poses to
non-finite matrices is a finding, raised so that atheris reports it with its traceback. The hang
and memory limits are libFuzzer's (-timeout, -rss_limit_mb; see run.py).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

SCRATCH = Path(os.environ.get("VIEWER_FUZZ_DIR", "/tmp/viewer-fuzz"))


class Finding(AssertionError):
    """A broken promise that is not an exception of its own (a non-finite pose)."""


def load_strict(path: Path):
    """viewer.io.load without its catch-all: what escapes here is a reader bug."""
    from viewer.io import SUFFIXES, _read
    from viewer.io.model_checks import check_model
    from viewer.io.up_axis import apply_up

    model = _read(SUFFIXES[path.suffix.lower()], path, "auto")
    check_model(model)
    return apply_up(model, "auto")


def check_input(data: bytes, path: Path) -> None:
    """The promise on ``data`` as the file ``path``: a model that poses finite, or a ModelError."""
    from viewer.api import check_showable
    from viewer.errors import ModelError

    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the CLI would print it: a broken promise too
        try:
            model = load_strict(path)
            check_showable(model)  # what every command but `info` refuses (a document with no nodes)
        except ModelError as e:
            if "\n" in str(e):
                raise Finding(f"a refusal of more than one line: {e!r}") from None
            return
    check_pose(model)


def check_pose(model) -> None:
    """A loaded model poses to finite matrices and vertices, as tests/io/test_fuzz_readers does."""
    from viewer.anim.bounds import animated_bounds
    from viewer.cli.pose import pose_arrays

    clip = model.clips[0] if model.clips else None
    with np.errstate(all="ignore"):
        for t in (0.0, 0.4, 10.0):
            arrays = pose_arrays(model, clip, t)
            for key in ("world", "palette", "node_world", "positions"):
                if not np.all(np.isfinite(arrays[key])):
                    raise Finding(f"non-finite {key} at t={t}")
        lo, hi = animated_bounds(model, clip, samples=3)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise Finding("non-finite bounds")
