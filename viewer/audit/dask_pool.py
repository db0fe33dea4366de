"""The same assets sent to an existing Dask distributed cluster (``--scheduler tcp://HOST:8786``).

Dask does the scheduling, the work stealing and the retries when a worker dies (its tasks go to
the others); each Dask worker thread keeps one GuardedWorker process of its own, so an asset's
time and memory limits hold on the cluster as they do locally, and a crash in a native library
costs the asset a finding rather than the Dask worker. The files must be readable at the same
paths on every worker (a shared folder), as with any Dask job over files.
"""

from __future__ import annotations

import threading
import uuid
from collections.abc import Iterator
from pathlib import Path

from ..errors import UsageError
from .records import failed

_local = threading.local()


def audit_on_worker(path: str, thumbnails: str, timeout: float, memory_mb: float) -> dict:
    """The task a Dask worker runs: this thread's GuardedWorker audits ``path``."""
    from .runner import GuardedWorker

    worker = getattr(_local, "worker", None)
    if worker is None or (worker.timeout, worker.memory_mb) != (timeout, memory_mb):
        if worker is not None:
            worker.close()
        worker = _local.worker = GuardedWorker(timeout, memory_mb)
    return worker.run(path, thumbnails)


def connect(scheduler: str, timeout: float = 30.0):
    """A distributed.Client on the scheduler; UsageError, one line, when there is none."""
    from distributed import Client

    try:
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as e:
        raise UsageError(f"--scheduler {scheduler}: cannot connect ({e})") from None


def run_dask(paths: list[str], thumbnails: str, client, timeout: float, memory_mb: float) -> Iterator[dict]:
    """Yield each asset's result in completion order; every path exactly once. Closes ``client``
    (a Client, or a scheduler address to connect to) at the end."""
    from distributed import as_completed

    if isinstance(client, str):
        client = connect(client)
    run = uuid.uuid4().hex[:12]  # keys unique per run: two audits on one cluster must not share results
    try:
        keys = [f"viewer-audit-{run}-{k}-{Path(p).name}" for k, p in enumerate(paths)]
        futures = client.map(audit_on_worker, [str(Path(p).resolve()) for p in paths], key=keys, pure=False,
                             thumbnails=thumbnails, timeout=timeout, memory_mb=memory_mb)
        path_of = {f.key: p for f, p in zip(futures, paths, strict=True)}
        for future in as_completed(futures):
            if future.status == "finished":
                result = future.result()
                result["record"]["path"] = path_of[future.key]
            else:  # lost with more workers than allowed-failures, or cancelled
                why = "cancelled" if future.status == "cancelled" else type(future.exception()).__name__
                result = {"record": failed(path_of[future.key], "load.crash",
                                           f"{Path(path_of[future.key]).name}: the cluster lost this task "
                                           f"({why})").to_dict(), "refs": {}, "images": {}}
            future.release()
            yield result
    finally:
        client.close()
