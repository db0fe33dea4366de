"""Shared test helpers: the third-party models folder, the test lanes' markers, and running the CLI
in this process (``run_cli``) or as a process of its own (``run_cli_process``)."""

from __future__ import annotations

import contextlib
import io
import locale
import os
import signal
import subprocess
import sys
import tempfile
import threading
import warnings
from pathlib import Path

import pytest

pytest_plugins = ["tests.xwindow"]  # the `display` fixture (a private Xvfb) for the window tests

ROOT = Path(__file__).resolve().parent.parent
SHARED_MODELS = (ROOT / ".." / "shared" / "models").resolve()

# A test that asks for one of these fixtures gets the lane's marker without a line of its own, so a
# new window or browser test cannot land in `make test-fast` by forgetting it.
MARKER_BY_FIXTURE = {"display": "window", "browser": "oracle"}


def pytest_addoption(parser):
    parser.addoption("--update-goldens", action="store_true",
                     help="rewrite tests/render/goldens/*.png from the current renderer")


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the groups
def pytest_collection_modifyitems(config, items):
    grouped = getattr(config.option, "loadgroup", False)  # set in each xdist worker for --dist loadgroup
    for item in items:
        for fixture, marker in MARKER_BY_FIXTURE.items():
            if fixture in getattr(item, "fixturenames", ()):
                item.add_marker(marker)
        if grouped and not item.get_closest_marker("xdist_group"):
            # `make test` (--dist loadgroup): a module's tests on one worker in their order, its module
            # fixtures made once; every window test on one worker, so two windows (an Xvfb, llvmpipe and a
            # viewer each) never compete for the cores and their frame waits
            group = "window" if item.get_closest_marker("window") else item.nodeid.split("::")[0]
            item.add_marker(pytest.mark.xdist_group(group))


def shared_model(rel: str) -> Path:
    """A file under ../shared/models, or skip the test with the reason."""
    path = SHARED_MODELS / rel
    if not path.exists():
        pytest.skip(f"third-party model {rel} not present (../shared/models is absent)")
    return path


def shared_gltf_files() -> list[Path]:
    base = SHARED_MODELS / "gltf"
    if not base.exists():
        return []
    return sorted(p for p in base.rglob("*") if p.suffix in (".gltf", ".glb"))


def run_cli_process(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    """`python -m viewer ARGS` as a process of its own, without DISPLAY: for the tests where the
    process is what is tested (its exit status and that nothing but the error line reaches stderr,
    whatever the interpreter prints on its way out)."""
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    return subprocess.run([sys.executable, "-m", "viewer", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout, env=env)


def run_cli(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    """`viewer ARGS` run in this process, as ``run_cli_process`` runs it, without its start-up
    (an interpreter, numpy, the EGL context, numba's kernels: about a second a call).

    ``viewer.cli.main`` with the interpreter's default warning filters, no DISPLAY, ``cwd``; what
    reaches file descriptors 1 and 2 is captured (the command's prints, a C library's, a forked
    decoder's or a worker process's alike), the environment and the working folder are put back
    afterwards, argparse's exit is the status, and past ``timeout`` seconds it raises
    ``subprocess.TimeoutExpired`` as the process version does."""
    from viewer.cli import main

    argv = [str(a) for a in args]
    status = 0
    with _process_like(cwd), _captured() as (out, err), _deadline(["viewer", *argv], timeout):
        try:
            status = main(argv)
        except SystemExit as e:  # argparse: --help, a bad option
            status = _exit_status(e.code)
    return subprocess.CompletedProcess(["viewer", *argv], status, out.text(), err.text())


# CPython's filters when no -W / PYTHONWARNINGS is given (pytest's own show DeprecationWarning).
_DEFAULT_FILTERS = [("default", DeprecationWarning, "__main__"), ("ignore", DeprecationWarning, None),
                    ("ignore", PendingDeprecationWarning, None), ("ignore", ImportWarning, None),
                    ("ignore", ResourceWarning, None)]


@contextlib.contextmanager
def _process_like(cwd):
    """The environment a `python -m viewer` child would start in; the process's own put back after."""
    environ, here = dict(os.environ), os.getcwd()
    os.environ.pop("DISPLAY", None)
    with warnings.catch_warnings():
        warnings.resetwarnings()
        for action, category, module in reversed(_DEFAULT_FILTERS):
            warnings.filterwarnings(action, category=category, module=module or "")
        try:
            if cwd is not None:
                os.chdir(cwd)
            yield
        finally:
            os.chdir(here)
            os.environ.clear()
            os.environ.update(environ)


class _Captured:
    """One of the command's output streams: a temporary file under its file descriptor."""

    def __init__(self, fd: int):
        self.fd, self.file = fd, tempfile.TemporaryFile()

    def text(self) -> str:
        self.file.seek(0)
        with io.TextIOWrapper(self.file, encoding=locale.getpreferredencoding(False)) as text:
            return text.read()  # decoded as subprocess.run(text=True) decodes (universal newlines)


@contextlib.contextmanager
def _captured():
    streams = _Captured(1), _Captured(2)
    python = sys.stdout, sys.stderr
    for s in python:
        s.flush()
    saved = [os.dup(s.fd) for s in streams]
    try:
        for s in streams:
            os.dup2(s.file.fileno(), s.fd)
        # text streams over the descriptors themselves, so Python's prints and the C level's keep their order
        sys.stdout = _text_stream(1, "strict")
        sys.stderr = _text_stream(2, "backslashreplace")
        yield streams
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        sys.stdout, sys.stderr = python
        for s, fd in zip(streams, saved, strict=True):
            os.dup2(fd, s.fd)
            os.close(fd)


def _text_stream(fd: int, errors: str) -> io.TextIOWrapper:
    # never closed: a logging handler made while the command ran keeps writing to whatever fd is then
    return io.TextIOWrapper(io.FileIO(fd, "w", closefd=False), encoding=locale.getpreferredencoding(False),
                            errors=errors, write_through=True)


class _Timeout(BaseException):
    """Past the deadline; a BaseException, so the CLI's catch-all does not report it as an internal error."""


@contextlib.contextmanager
def _deadline(cmd, seconds):
    if seconds is None or threading.current_thread() is not threading.main_thread():
        yield
        return

    def expire(_signum, _frame):
        raise _Timeout

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    except _Timeout:
        raise subprocess.TimeoutExpired(cmd, seconds) from None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _exit_status(code) -> int:
    """The exit status the interpreter gives SystemExit(code)."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1
