"""Replay inputs through a target's check, uninstrumented, with the traceback of any finding and
the seconds each took (a timeout- or slow-unit- file is a finding only if it is slow here too:
atheris's instrumentation makes Python about ten times slower, more under `nice` on a busy machine).

    python tools/fuzz/repro.py x /tmp/viewer-fuzz/findings/x/crash-*
"""

from __future__ import annotations

import sys
import tempfile
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tools.fuzz.harness import check_input  # noqa: E402
from tools.fuzz.seeds import TARGETS, copy_sidecars  # noqa: E402


def main(argv: list[str]) -> int:
    name, files = argv[0], argv[1:]
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        copy_sidecars(TARGETS[name], Path(tmp))  # the buffers and textures the target's inputs see
        path = Path(tmp) / f"model{TARGETS[name].suffix}"
        for f in files:
            start = time.perf_counter()
            try:
                check_input(Path(f).read_bytes(), path)
                print(f"ok ({time.perf_counter() - start:.2f} s): {f}")
            except Exception:
                bad += 1
                print(f"FINDING: {f}\n{traceback.format_exc()}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
