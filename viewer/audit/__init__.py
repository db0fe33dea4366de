"""Auditing a whole library: every file under some folders checked, measured and drawn, in worker
processes on this machine or a Dask cluster, into report.json and report.html.

    import viewer
    report = viewer.audit(["characters/", "mocap/*.bvh"], out="out/audit", thumbnails="still")
    for asset in report.assets:
        print(asset.path, asset.worst, [f.code for f in asset.findings])

The data flow: ``discover`` (PATH arguments -> files) -> ``cache`` (unchanged files skip the
work) -> ``local_pool`` or ``dask_pool`` -> ``runner.GuardedWorker`` (a reused child process
with a time and memory limit) -> ``asset.audit_asset`` (load, the ``check_*`` modules, figures,
thumbnails) -> ``records`` -> ``report_html``. Finding codes are defined once in ``codes``.
"""

from __future__ import annotations

from .records import AssetRecord, Finding, Report
from .run import audit

__all__ = ["AssetRecord", "Finding", "Report", "audit"]
