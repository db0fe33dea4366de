"""Run the reader fuzz targets one after another, each for its share of the time (`make fuzz`).

    python tools/fuzz/run.py --minutes 60                 # all five targets, 12 minutes each
    python tools/fuzz/run.py gltf x --minutes 20 --rss-limit-mb 2048

Each target runs under `nice -n 19`, one process at a time, with libFuzzer's per-input time
limit (-timeout) and memory limit (-rss_limit_mb; target.py caps the address space 1 GB above
it, so one huge allocation is a MemoryError where it happens). A finding (an exception that is not
ModelError, a hang, a memory blow-up) stops libFuzzer with the input saved under
SCRATCH/findings/<target>/; the target is then restarted on its grown corpus for the rest of
its share. The end: per target the executions, libFuzzer's last cov: / ft: figures and the
findings, printed and written to SCRATCH/summary.json.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from tools.fuzz.harness import SCRATCH  # noqa: E402
from tools.fuzz.seeds import TARGETS  # noqa: E402

STATUS = re.compile(r"^#(\d+)\s+\w+\s+cov: (\d+) ft: (\d+)")
EXECUTED = re.compile(r"stat::number_of_executed_units: (\d+)")


def run_target(name: str, seconds: float, rss_mb: int) -> dict:
    """Fuzz one target for ``seconds``, restarting after each finding; its figures."""
    findings_dir = SCRATCH / "findings" / name
    findings_dir.mkdir(parents=True, exist_ok=True)
    log = SCRATCH / f"{name}.log"
    start, runs, executions, cov, ft = time.monotonic(), 0, 0, 0, 0
    while (left := seconds - (time.monotonic() - start)) > 20:
        cmd = ["nice", "-n", "19", sys.executable, str(HERE / f"fuzz_{name}.py"), f"-max_total_time={int(left)}",
               f"-timeout={TARGETS[name].timeout_s}", f"-rss_limit_mb={rss_mb}", "-print_final_stats=1",
               f"-artifact_prefix={findings_dir}/"]
        if (HERE / f"{name}.dict").exists():  # the format's keywords: mutations that stay parseable
            cmd.append(f"-dict={HERE / f'{name}.dict'}")
        with log.open("a") as out:
            out.write(f"\n=== {' '.join(cmd)}\n")
            out.flush()
            code = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT).returncode
        runs += 1
        text = log.read_text(errors="replace").split("\n=== ")[-1]
        statuses = [m.groups() for m in map(STATUS.match, text.splitlines()) if m]
        done = EXECUTED.findall(text)
        executions += int(done[-1]) if done else int(statuses[-1][0]) if statuses else 0
        if statuses:
            cov, ft = max(cov, int(statuses[-1][1])), max(ft, int(statuses[-1][2]))
        if code == 0:
            break
    files = sorted(p.name for p in findings_dir.iterdir())
    slow = [f for f in files if f.startswith("slow-unit-")]  # over 10 s yet within -timeout: a report only
    return {"target": name, "seconds": round(time.monotonic() - start), "runs": runs, "executions": executions,
            "cov": cov, "ft": ft, "findings": [f for f in files if f not in slow], "slow": slow}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("targets", nargs="*", choices=[[], *TARGETS], default=[], help=f"default: {' '.join(TARGETS)}")
    p.add_argument("--minutes", type=float, default=60.0, help="in all, split evenly between the targets")
    p.add_argument("--rss-limit-mb", type=int, default=2048)
    args = p.parse_args(argv)
    names = args.targets or list(TARGETS)
    results = []
    for name in names:
        r = run_target(name, 60 * args.minutes / len(names), args.rss_limit_mb)
        results.append(r)
        print(f"{name}: {r['executions']} executions in {r['seconds']} s, cov {r['cov']} ft {r['ft']}, "
              f"{len(r['findings'])} findings {r['findings']}", flush=True)
    SCRATCH.mkdir(parents=True, exist_ok=True)
    (SCRATCH / "summary.json").write_text(json.dumps(results, indent=1))
    return 1 if any(r["findings"] for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
