"""Build the notebook widget's front end: viewer/notebook/js/widget.js bundled with three.js (from npm,
in .venv/node_three) by esbuild into viewer/notebook/static/widget.js, beside three's LICENSE.

    python tools/build_notebook_js.py [--node-dir .venv/node_three] [--force]

static/ is git-ignored and shipped as package data: nothing is fetched from a CDN at run time. The
Makefile's venv / test targets call this (after `npm install three@0.170 esbuild@0.24` into the node
dir); the notebook tests call it too when the bundle is missing or older than its sources.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "viewer" / "notebook" / "js" / "widget.js"
STATIC = ROOT / "viewer" / "notebook" / "static"
BUNDLE = STATIC / "widget.js"
LICENSE = STATIC / "THREE_LICENSE"
NODE_DIR = ROOT / ".venv" / "node_three"
PACKAGES = ("three@0.170", "esbuild@0.24")


def up_to_date() -> bool:
    return BUNDLE.is_file() and LICENSE.is_file() and BUNDLE.stat().st_mtime >= SOURCE.stat().st_mtime


def install(node_dir: Path) -> None:
    """npm install three and esbuild into node_dir, unless both are there."""
    modules = node_dir / "node_modules"
    if (modules / "three" / "package.json").is_file() and (modules / ".bin" / "esbuild").exists():
        return
    npm = shutil.which("npm")
    if npm is None:
        raise SystemExit("build_notebook_js: npm is not installed (make system-deps installs nodejs and npm)")
    subprocess.run([npm, "install", "--silent", "--no-audit", "--no-fund", "--prefix", str(node_dir), *PACKAGES],
                   check=True, stdout=subprocess.DEVNULL)


def build(node_dir: Path = NODE_DIR, force: bool = False) -> Path:
    """The bundle's path, built first when missing or older than widget.js."""
    if up_to_date() and not force:
        return BUNDLE
    install(node_dir)
    modules = node_dir / "node_modules"
    STATIC.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, NODE_PATH=str(modules))  # resolves "three" from outside the source tree
    subprocess.run([str(modules / ".bin" / "esbuild"), str(SOURCE), "--bundle", "--format=esm", "--minify",
                    "--target=es2020", "--legal-comments=eof", "--log-level=warning", f"--outfile={BUNDLE}"],
                   check=True, env=env)
    shutil.copyfile(modules / "three" / "LICENSE", LICENSE)
    return BUNDLE


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--node-dir", type=Path, default=NODE_DIR)
    p.add_argument("--force", action="store_true", help="rebuild even when the bundle is up to date")
    args = p.parse_args(argv)
    path = build(args.node_dir, args.force)
    print(f"{path.relative_to(ROOT)}: {path.stat().st_size // 1024} KiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
