"""What both soaks print and keep as they go: resident memory after the warm-up, then every ``every`` steps."""

from __future__ import annotations

import gc
import time


class Milestones:
    """``step(k)`` after step k (0-based) of a soak; ``warm`` is the resident MB after ``warmup`` steps."""

    def __init__(self, rss_mb, warmup: int, every: int, unit: str):
        self.rss_mb, self.warmup, self.every, self.unit = rss_mb, warmup, every, unit
        self.warm = float("nan")
        self.start = time.perf_counter()

    def step(self, k: int) -> None:
        done = k + 1
        if done == self.warmup:
            gc.collect()  # what is garbage now is not growth
            self.warm = self.rss_mb()
            print(f"after warm-up ({self.warmup} {self.unit}): {self.warm:.0f} MB", flush=True)
        elif self.every and done % self.every == 0:
            print(f"{done} {self.unit}: {self.rss_mb():.0f} MB ({time.perf_counter() - self.start:.0f} s)",
                  flush=True)

    def final(self) -> float:
        gc.collect()
        return self.rss_mb()
