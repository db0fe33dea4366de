"""The worker's child process: audits one asset per request, for as long as its parent keeps it.

Started by runner.GuardedWorker as ``python -m viewer.audit.child``. Requests and answers are
length-prefixed pickles on stdin / the original stdout; fd 1 is pointed at stderr first so that
a native library printing to stdout cannot corrupt the protocol.
"""

from __future__ import annotations

import os
import pickle
import signal
import struct
import sys

HEADER = struct.Struct("<Q")
READY = "ready"  # the first message: imports done, an asset's time starts now


def read_message(stream):
    head = stream.read(HEADER.size)
    if len(head) < HEADER.size:
        return None  # the parent closed the pipe: time to go
    (size,) = HEADER.unpack(head)
    return pickle.loads(stream.read(size))


def write_message(stream, message) -> None:
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(HEADER.pack(len(data)) + data)
    stream.flush()


def _die_with_parent() -> None:
    """Linux: SIGKILL this child when the parent dies mid-asset (an idle child sees EOF anyway)."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def main() -> int:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl+C is the parent's to handle
    _die_with_parent()
    out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    requests = os.fdopen(0, "rb")
    from .asset import audit_asset

    write_message(out, READY)
    while (request := read_message(requests)) is not None:
        path, thumbnails = request
        try:
            answer = {"ok": audit_asset(path, thumbnails)}
        except MemoryError:
            answer = {"memory": "out of memory"}
        except Exception as e:  # a bug in a check: this asset's finding, not the worker's end
            answer = {"internal": f"{type(e).__name__}: {e}"}
        write_message(out, answer)
    return 0


if __name__ == "__main__":
    sys.exit(main())
