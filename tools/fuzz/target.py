"""The atheris entry every fuzz_*.py calls: instrument the viewer, seed, fuzz one reader.

    python tools/fuzz/fuzz_gltf.py [libFuzzer flags]      # usually through tools/fuzz/run.py

A finding already seen by this target (same exception type at the same line of viewer code,
kept in SCRATCH/<target>/known.txt) is passed over, so that a restarted run looks for new ones
instead of stopping at the first again; run.py restarts after each new one.
"""

from __future__ import annotations

import os
import resource
import sys
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import atheris  # noqa: E402

from tools.fuzz.harness import SCRATCH, check_input  # noqa: E402
from tools.fuzz.seeds import TARGETS, copy_sidecars, write_seeds  # noqa: E402


def _instrument() -> None:
    """Import every module a load and a pose run under atheris's coverage instrumentation."""
    with atheris.instrument_imports(include=["viewer"]):
        import viewer.anim.bounds  # noqa: F401
        import viewer.cli.pose  # noqa: F401
        import viewer.io.bvh  # noqa: F401
        import viewer.io.fbx  # noqa: F401
        import viewer.io.gltf  # noqa: F401
        import viewer.io.model_checks  # noqa: F401
        import viewer.io.up_axis  # noqa: F401
        import viewer.io.xfile  # noqa: F401


def signature(exc: BaseException) -> str:
    """Exception type and the innermost frame in viewer/ (or the innermost of all)."""
    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if "/viewer/" in f.filename] or frames or [None]
    where = f"{Path(ours[-1].filename).name}:{ours[-1].lineno}" if ours[-1] else "?"
    return f"{type(exc).__name__} at {where}"


def limit_address_space(argv: list[str]) -> None:
    """An allocation limit to go with libFuzzer's -rss_limit_mb (which samples the RSS once a second
    and misses an allocation freed in between): the address space capped 1 GB above it, so that
    one huge allocation is a MemoryError, a finding, where it happens."""
    rss = [int(a.split("=", 1)[1]) for a in argv if a.startswith("-rss_limit_mb=")]
    if rss and rss[-1] > 0:
        cap = (rss[-1] + 1024) << 20
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))


def main(name: str) -> None:
    target = TARGETS[name]
    home = SCRATCH / name
    work, corpus, seeds = home / "work", home / "corpus", home / "seeds"
    for d in (work, corpus):
        d.mkdir(parents=True, exist_ok=True)
    write_seeds(target, seeds)
    copy_sidecars(target, work)
    known_file = home / "known.txt"
    known = set(known_file.read_text().splitlines()) if known_file.exists() else set()
    path = work / f"model{target.suffix}"
    _instrument()

    def one_input(data: bytes) -> None:
        try:
            check_input(data, path)
        except Exception as e:
            sig = signature(e)
            if sig in known:
                return
            with known_file.open("a") as f:
                f.write(sig + "\n")
            raise

    os.chdir(work)
    argv = [sys.argv[0], *sys.argv[1:]]
    limit_address_space(argv)
    if not any(not a.startswith("-") for a in argv[1:]):
        argv += [str(corpus), str(seeds)]  # new inputs go to the first folder
    atheris.Setup(argv, one_input)
    atheris.Fuzz()
