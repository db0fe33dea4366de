"""Where a benchmark figure was measured: the CPU model, its vector extensions and the target
numba compiles the crowd kernel for, for `viewer bench --json`."""

from __future__ import annotations

import platform
from pathlib import Path

# the flag families that say how wide the vector unit is (x86 /proc/cpuinfo names; ARM's asimd / sve)
VECTOR_PREFIXES = ("sse", "ssse3", "avx", "fma", "f16c", "amx", "asimd", "neon", "sve")


ALIASES = {"pni": "sse3"}  # /proc/cpuinfo calls SSE3 "pni" (Prescott New Instructions)


def vector_flags(flags) -> list[str]:
    """The vector extensions among CPU flags, sorted, by their usual names."""
    return sorted({f for f in (ALIASES.get(f, f) for f in flags) if f.startswith(VECTOR_PREFIXES)})


def cpuinfo(text: str) -> dict:
    """The model name and vector flags from /proc/cpuinfo's text (its first processor)."""
    model, flags = None, []
    for line in text.splitlines():
        key, _, value = line.partition(":")
        key = key.strip().lower()
        if key in ("model name", "cpu model", "hardware") and model is None:
            model = value.strip()
        elif key in ("flags", "features") and not flags:
            flags = value.split()
    return {"model": model or platform.processor() or platform.machine(), "vector_extensions": vector_flags(flags)}


def machine() -> dict:
    """The CPU (model, vector extensions, cores this process may use) and numba's target."""
    import os

    try:
        cpu = cpuinfo(Path("/proc/cpuinfo").read_text())
    except OSError:  # not Linux
        cpu = {"model": platform.processor() or platform.machine(), "vector_extensions": []}
    cpu["cores"] = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {**cpu, "numba_target": numba_target()}


def numba_target() -> dict | None:
    """The CPU name and vector features numba compiles for: NUMBA_CPU_NAME / NUMBA_CPU_FEATURES
    where set, else the LLVM host's (None without numba)."""
    try:
        import numba
        from llvmlite import binding as llvm
    except ImportError:
        return None
    name = numba.config.CPU_NAME or llvm.get_host_cpu_name()
    features = numba.config.CPU_FEATURES
    if features is None:
        features = llvm.get_host_cpu_features().flatten()
    enabled = [f[1:] for f in features.split(",") if f.startswith("+")]
    return {"cpu_name": name, "vector_features": vector_flags(f.replace(".", "_") for f in enabled),
            "from": "NUMBA_CPU_NAME" if numba.config.CPU_NAME else "host"}
