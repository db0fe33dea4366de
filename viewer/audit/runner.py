"""A reusable worker process that audits one asset at a time under a time and a memory limit.

One interpreter start serves many assets (the audit's own cost is well under a second an asset;
an interpreter and GL start is about that again). An asset that runs past its time, grows past
its memory or kills the process costs that asset a finding: the process is killed and the next
asset starts a fresh one. The process is also recycled when it has grown past what it needed
after its first asset, so a long run cannot creep.
"""

from __future__ import annotations

import os
import pickle
import selectors
import subprocess
import sys
import threading
import time
from pathlib import Path

from .child import HEADER, READY, write_message
from .records import AssetRecord, failed

POLL = 0.02  # seconds between memory readings while an asset runs
MAX_ASSETS = 500  # a process retires after this many assets whatever its size
GROWTH = 1.5  # ...or when its resident memory is this many times its size after its first asset
GROWTH_FLOOR_MB = 400  # ...and above this (small processes are left alone)
START_TIMEOUT = 120.0  # seconds for a child's interpreter and imports, on a loaded machine


def resident_mb(pid: int) -> float:
    """Resident memory of a process in MiB (Linux /proc; 0 where that is not readable)."""
    try:
        pages = int(Path(f"/proc/{pid}/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return 0.0
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


class GuardedWorker:
    """A child process (``viewer.audit.child``) that ``run`` feeds one asset at a time.

    ``run`` is called from one thread; ``kill`` may come from another (the run ending): the
    waiting ``run`` then sees its child die and returns, and no new child is started.
    """

    def __init__(self, timeout: float = 120.0, memory_mb: float = 4096.0):
        self.timeout, self.memory_mb = float(timeout), float(memory_mb)
        self.proc: subprocess.Popen | None = None
        self.done = 0  # assets since the process started
        self.baseline_mb = 0.0
        self.started = 0  # processes started over this worker's life (tests read it)
        self.stopped = False  # set by kill(): the run is ending
        self._lock = threading.Lock()

    def _start(self) -> tuple[subprocess.Popen | None, str]:
        """A fresh child once it says it is ready (its imports done: an asset's time is its own), or
        None and why not ("timeout" | "memory" | "crash"; the child is ended, never left behind)."""
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        proc = subprocess.Popen([sys.executable, "-m", "viewer.audit.child"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=None if os.environ.get("VIEWER_DEBUG")
                                else subprocess.DEVNULL, env=env, start_new_session=True)
        with self._lock:
            if self.stopped:
                _end(proc)
                return None, "crash"
            self.proc = proc
        self.done, self.baseline_mb = 0, 0.0
        self.started += 1
        kind, answer = _receive(proc, time.perf_counter(), START_TIMEOUT, self.memory_mb)
        if (kind, answer) == ("answer", READY):
            return proc, kind
        self._discard(proc)
        return None, "crash" if kind == "answer" else kind

    def run(self, path: str, thumbnails: str) -> dict:
        """The asset's result (asset.audit_asset's dict); a failure record when the child did not answer."""
        proc, kind, answer = self.proc, "crash", None
        if proc is None or proc.poll() is not None:
            proc, kind = self._start()
        t0 = time.perf_counter()
        if proc is not None:
            try:
                write_message(proc.stdin, (path, thumbnails))
                kind, answer = _receive(proc, t0, self.timeout, self.memory_mb)
            except (OSError, ValueError):  # a pipe closed under us: the child died or was killed
                kind, answer = "crash", None
        seconds = time.perf_counter() - t0
        if kind == "answer" and "ok" in answer:
            self._after_asset(proc)
            return answer["ok"]
        if kind == "answer":  # the child caught it: a MemoryError, or a bug in a check
            self._after_asset(proc)
            code, text = ("load.memory", "ran out of memory") if "memory" in answer else \
                ("load.internal", f"the audit failed ({answer['internal']})")
            return failure_result(path, code, f"{Path(path).name}: {text}", seconds)
        self._discard(proc)
        code, text = {"timeout": ("load.timeout", f"still running after {self.timeout:g} s; stopped"),
                      "memory": ("load.memory", f"went over {self.memory_mb:g} MB; stopped"),
                      "crash": ("load.crash", "the worker process died on it")}[kind]
        return failure_result(path, code, f"{Path(path).name}: {text}", seconds)

    def _after_asset(self, proc) -> None:
        self.done += 1
        size = resident_mb(proc.pid)
        if self.done == 1:
            self.baseline_mb = size
        elif self.done >= MAX_ASSETS or (size > GROWTH_FLOOR_MB and size > GROWTH * self.baseline_mb):
            self.close()  # grown: the next asset gets a fresh process

    def _discard(self, proc) -> None:
        """Kill ``proc`` if it is still this worker's child (kill() may have taken it already)."""
        with self._lock:
            if proc is None or self.proc is not proc:
                return
            self.proc = None
        _end(proc)

    def kill(self) -> None:
        """End the child now and start no other."""
        with self._lock:
            self.stopped = True
            proc, self.proc = self.proc, None
        if proc is not None:
            _end(proc)

    def close(self) -> None:
        """End the child: EOF on its stdin, then a kill if it does not leave within a second."""
        with self._lock:
            proc, self.proc = self.proc, None
        if proc is None:
            return
        try:
            proc.stdin.close()
            proc.wait(timeout=1.0)
        except (OSError, subprocess.TimeoutExpired):
            proc.kill()
            proc.wait()
        _close_pipes(proc)


def _receive(proc, t0: float, timeout: float, memory_mb: float):
    """("answer", message) or ("timeout" | "memory" | "crash", None): the child's next message,
    its time and resident memory watched meanwhile."""
    stream = proc.stdout
    try:
        with selectors.DefaultSelector() as sel:
            sel.register(stream, selectors.EVENT_READ)
            while True:
                if sel.select(POLL):
                    head = stream.read(HEADER.size)
                    if len(head) < HEADER.size:
                        return "crash", None
                    (size,) = HEADER.unpack(head)
                    data = stream.read(size)
                    return ("answer", pickle.loads(data)) if len(data) == size else ("crash", None)
                if proc.poll() is not None:
                    return "crash", None
                if time.perf_counter() - t0 > timeout:
                    return "timeout", None
                if resident_mb(proc.pid) > memory_mb:
                    return "memory", None
    except (OSError, ValueError, pickle.UnpicklingError, EOFError):  # closed by kill() on another thread
        return "crash", None


def _end(proc) -> None:
    proc.kill()
    proc.wait()
    _close_pipes(proc)


def _close_pipes(proc) -> None:
    for stream in (proc.stdin, proc.stdout):
        try:
            stream.close()
        except OSError:
            pass


def failure_result(path: str, code: str, message: str, seconds: float) -> dict:
    record: AssetRecord = failed(path, code, message, seconds)
    return {"record": record.to_dict(), "refs": {}, "images": {}}
