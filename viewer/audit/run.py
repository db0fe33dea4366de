"""One audit run: find the files, take what the cache already knows, send the rest to the local pool
or a Dask cluster, and write report.json and report.html as the results come in."""

from __future__ import annotations

import json
import math
import os
import time
from datetime import datetime, timezone
from pathlib import Path

from ..errors import UsageError
from .cache import ResultCache, viewer_version
from .discover import model_files
from .progress import Progress
from .records import Report

THUMBNAILS = ("none", "still", "clips")


def audit(paths, out: str | Path = "out/audit", jobs: int | None = None, scheduler: str | None = None,
          resume: bool = True, thumbnails: str = "still", timeout: float = 120.0, memory: float = 4096.0,
          progress: bool = False, write: bool = True) -> Report:
    """Audit every model file under ``paths`` (files, folders, globs); the Report.

    ``jobs`` local worker processes (default: the cores), or the Dask cluster at ``scheduler``;
    ``timeout`` seconds and ``memory`` MB per asset; ``resume`` reuses cached results of unchanged
    files. Writes ``out``/report.json and report.html unless ``write`` is False. Ctrl+C keeps what
    finished (in the cache and a partial report) and re-raises KeyboardInterrupt.
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    if thumbnails not in THUMBNAILS:
        raise UsageError(f"thumbnails {thumbnails!r}: expected one of {', '.join(THUMBNAILS)}")
    if timeout <= 0 or memory <= 0:
        raise UsageError("timeout and memory must be positive")
    jobs = usable_cores() if jobs is None else int(jobs)
    if jobs < 1:
        raise UsageError(f"jobs {jobs}: must be at least 1")
    files = model_files([str(p) for p in paths])
    out = Path(out)
    cache = ResultCache(out, {"thumbnails": thumbnails})
    options = {"paths": [str(p) for p in paths], "thumbnails": thumbnails, "timeout": timeout, "memory": memory,
               "jobs": None if scheduler else jobs, "scheduler": scheduler}
    report = Report(assets=[], options=options, viewer_version=viewer_version(),
                    created=datetime.now(timezone.utc).isoformat(timespec="seconds"))
    t0 = time.perf_counter()
    connected = _connect(scheduler)  # before anything is written: a bad address keeps the last report
    bar = Progress(len(files), enabled=progress)
    try:
        todo = _from_cache(files, cache, report, bar) if resume and not cache.empty() else list(files)
        results = _pool(todo, thumbnails, jobs, connected, timeout, memory)
        try:
            for result in results:
                record = cache.store(result)
                report.assets.append(record)
                bar.update(record)
        finally:
            results.close()
    except KeyboardInterrupt:
        report.interrupted = True
        raise
    finally:
        bar.close()
        cache.hashes.save()
        report.assets.sort(key=lambda a: a.path)
        report.seconds = time.perf_counter() - t0
        if write:
            write_report(report, out)
    return report


def _from_cache(files, cache, report, bar) -> list[str]:
    todo = []
    for path in files:
        record = cache.lookup(path)
        if record is None:
            todo.append(path)
        else:
            report.assets.append(record)
            bar.update(record)
    return todo


def usable_cores() -> int:
    """The cores this process may run on (its affinity, a container's limit), not the machine's."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _connect(scheduler):
    if not scheduler:
        return None
    from .dask_pool import connect

    return connect(scheduler)


def _pool(todo, thumbnails, jobs, client, timeout, memory):
    if not todo:
        if client is not None:
            client.close()
        return _empty()
    if client is not None:
        from .dask_pool import run_dask

        return run_dask(todo, thumbnails, client, timeout, memory)
    from .local_pool import run_local

    return run_local(todo, thumbnails, jobs, timeout, memory)


def _empty():
    yield from ()


def write_report(report: Report, out: Path) -> None:
    from .report_html import html_page

    out.mkdir(parents=True, exist_ok=True)
    data = _finite(report.to_dict())
    (out / "report.json").write_text(json.dumps(data, indent=1))
    (out / "report.html").write_text(html_page(data))


def _finite(value):
    """NaN and infinities as null: JSON has no spelling for them, and a browser's parser refuses them."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value
