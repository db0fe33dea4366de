"""Audit a library of models: checks, figures and thumbnails of every file, in report.json and report.html."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path


def add_arguments(p):
    p.add_argument("paths", nargs="+", metavar="PATH", help="model files, folders (searched recursively) or globs")
    p.add_argument("--out", default="out/audit", metavar="DIR", help="where report.json, report.html, thumbs/ and "
                   "cache/ go (default out/audit)")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help=f"local worker processes (default: the "
                   f"cores, {os.cpu_count()} here)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask distributed scheduler (tcp://HOST:8786) to send the assets to instead")
    p.add_argument("--resume", action=argparse.BooleanOptionalAction, default=True,
                   help="reuse the cached results of unchanged files (default: on)")
    p.add_argument("--fail-on", choices=["error", "warning", "never"], default="error",
                   help="exit 1 when an asset has a finding this severe (default error)")
    p.add_argument("--thumbnails", choices=["none", "still", "clips"], default="still",
                   help="a still per asset (default), also an animated strip per clip, or none")
    p.add_argument("--json", action="store_true", help="print the report's JSON on stdout")
    p.add_argument("--timeout", type=float, default=120.0, metavar="S", help="seconds per asset (default 120)")
    p.add_argument("--memory", type=float, default=4096.0, metavar="MB", help="resident memory per asset "
                   "(default 4096)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def run(args) -> int:
    from ..audit import audit
    from ..audit.run import _finite

    try:
        report = audit(args.paths, out=args.out, jobs=args.jobs, scheduler=args.scheduler, resume=args.resume,
                       thumbnails=args.thumbnails, timeout=args.timeout, memory=args.memory,
                       progress=not (args.quiet or args.json))
    except KeyboardInterrupt:
        kept = _kept(args.out)
        print(f"interrupted: {kept} assets finished; they are in {args.out}/report.html (marked partial) and "
              f"in the cache, so the next run starts from there", file=sys.stderr)
        return 130
    if args.json:
        print(json.dumps(_finite(report.to_dict()), indent=1))
    else:
        _print_summary(report, args.out)
    return 1 if report.fails(args.fail_on) else 0


def _kept(out: str) -> int:
    try:
        return len(json.loads((Path(out) / "report.json").read_text())["assets"])
    except (OSError, ValueError, KeyError):
        return 0


def _print_summary(report, out: str) -> None:
    s = report.summary()
    worst = s["assets_by_worst"]
    clean = s["assets"] - sum(worst.values())
    print(f"{s['assets']} assets in {report.seconds:.1f} s ({s['cached']} from the cache): {worst['error']} with "
          f"errors, {worst['warning']} with warnings, {worst['info']} with notes, {clean} clean; "
          f"{s['failed']} did not open")
    assets_with = {}
    for a in report.assets:
        for code in {f.code for f in a.findings}:
            assets_with[code] = assets_with.get(code, 0) + 1
    for code, n in s["codes"].items():
        print(f"  {code}: {n} finding{'s' * (n > 1)} in {assets_with[code]} asset{'s' * (assets_with[code] > 1)}")
    print(f"wrote {out}/report.json and {out}/report.html", file=sys.stderr)
