"""The same assets sent to an existing Dask distributed cluster (``--scheduler tcp://HOST:8786``).

Dask does the scheduling, the work stealing and the retries when a worker dies (its tasks go to
the others); each Dask worker thread keeps one GuardedWorker process of its own, so an asset's
time and memory limits hold on the cluster as they do locally, and a crash in a native library
costs the asset a finding rather than the Dask worker. The files must be readable at the same
paths on every worker (a shared folder), as with any Dask job over files.
"""

from __future__ import annotations

import threading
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


def run_dask(paths: list[str], thumbnails: str, scheduler: str, timeout: float, memory_mb: float,
             connect_timeout: float = 30.0) -> Iterator[dict]:
    """Yield each asset's result in completion order; every path exactly once."""
    from distributed import Client, as_completed

    try:
        client = Client(scheduler, timeout=connect_timeout)
    except (OSError, TimeoutError) as e:
        raise UsageError(f"--scheduler {scheduler}: cannot connect ({e})") from None
    try:
        keys = [f"viewer-audit-{k}-{Path(p).name}" for k, p in enumerate(paths)]
        futures = client.map(audit_on_worker, [str(Path(p).resolve()) for p in paths], key=keys, pure=False,
                             thumbnails=thumbnails, timeout=timeout, memory_mb=memory_mb)
        path_of = {f.key: p for f, p in zip(futures, paths, strict=True)}
        for future in as_completed(futures):
            if future.status == "finished":
                result = future.result()
                result["record"]["path"] = path_of[future.key]
            else:  # lost with more workers than allowed-failures, or cancelled
                result = {"record": failed(path_of[future.key], "load.crash",
                                           f"{Path(path_of[future.key]).name}: the cluster lost this task "
                                           f"({type(future.exception()).__name__})").to_dict(), "refs": {},
                          "images": {}}
            future.release()
            yield result
    finally:
        client.close()
