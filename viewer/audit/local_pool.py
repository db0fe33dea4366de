"""The local pool: ``jobs`` threads, each feeding its own GuardedWorker process, results as they come."""

from __future__ import annotations

import queue
import threading
from collections.abc import Iterator
from pathlib import Path

from .runner import GuardedWorker, failure_result


def run_local(paths: list[str], thumbnails: str, jobs: int, timeout: float, memory_mb: float) -> Iterator[dict]:
    """Yield each asset's result (asset.audit_asset's dict) in completion order.

    Closing the generator (or an exception in the consumer, Ctrl+C included) stops the threads
    after their current asset and kills every worker process.
    """
    todo: queue.Queue = queue.Queue()
    for p in paths:
        todo.put(p)
    done: queue.Queue = queue.Queue()
    stop = threading.Event()
    workers = [GuardedWorker(timeout, memory_mb) for _ in range(max(1, min(jobs, len(paths))))]

    def serve(worker: GuardedWorker):
        while not stop.is_set():
            try:
                path = todo.get_nowait()
            except queue.Empty:
                break
            try:
                done.put(worker.run(path, thumbnails))
            except Exception as e:  # the parent's own failure (no process, no memory): the asset's finding
                done.put(failure_result(path, "load.internal", f"{Path(path).name}: the worker could not run it "
                                  f"({type(e).__name__}: {e})", 0.0))
        worker.close()

    threads = [threading.Thread(target=serve, args=(w,), daemon=True) for w in workers]
    for t in threads:
        t.start()
    try:
        for _ in paths:
            yield done.get()
    finally:
        stop.set()
        for w in workers:  # a thread waiting on its child sees it die and returns at once
            w.kill()
        for t in threads:
            t.join(timeout=5)
