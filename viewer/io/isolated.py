"""Native decoders run in a forked child, so a crash on hostile data cannot take the viewer down.

Draco, meshoptimizer and Basis Universal are C/C++ behind young Python bindings; a malformed stream
can segfault them or spin. ``run_isolated`` forks, runs the decode in the child (which inherits the
imported modules, so there is no interpreter start-up), and reads the pickled result back through a
pipe. A crash, a time-out or an exception in the child becomes one ModelError naming the file and
the decoder; the parent's memory is untouched by whatever the child allocated.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import time
from pathlib import Path

from ..errors import ModelError

TIMEOUT_S = 30.0


def run_isolated(fn, payload, *, model: Path, what: str, timeout: float = TIMEOUT_S):
    """``fn(payload)`` computed in a forked child; its (picklable) result, or ModelError."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: decode, send, leave without running the parent's exit handlers
        os.close(read_end)
        code = 0
        try:
            _silence()  # whatever a crashing decoder prints must not add lines to the parent's one
            try:
                message = ("ok", fn(payload))
            except Exception as e:  # the decoder's own error message, passed to the parent
                message = ("error", f"{type(e).__name__}: {e}")
            data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
            with os.fdopen(write_end, "wb") as out:
                out.write(data)
        except BaseException:
            code = 1
        os._exit(code)
    os.close(write_end)
    try:
        data = _read_all(read_end, pid, timeout, model, what)
    except BaseException:  # a time-out (the child is already reaped) or an interrupt: leave no child behind
        _reap(pid)
        raise
    finally:
        os.close(read_end)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        raise ModelError(model, f"the {what} crashed on this file ({signal.Signals(sig).name})")
    if not data:
        raise ModelError(model, f"the {what} failed on this file (no result)")
    kind, value = pickle.loads(data)
    if kind == "error":
        raise ModelError(model, f"the {what} cannot decode this file ({value})")
    return value


def _read_all(fd: int, pid: int, timeout: float, model: Path, what: str) -> bytes:
    chunks, deadline = [], time.monotonic() + timeout
    while True:
        left = deadline - time.monotonic()
        ready, _, _ = select.select([fd], [], [], max(left, 0))
        if not ready:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise ModelError(model, f"the {what} took more than {timeout:g} s on this file; stopped")
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


def _silence() -> None:
    import faulthandler

    faulthandler.disable()
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    os.close(devnull)


def _reap(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    except (ProcessLookupError, ChildProcessError):
        pass

