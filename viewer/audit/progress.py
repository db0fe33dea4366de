"""Progress of a run: tqdm's bar (count, rate, ETA) on a terminal, one plain line per asset otherwise."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, enabled: bool = True, stream=None):
        self.stream = stream or sys.stderr
        self.total, self.count, self.t0 = total, 0, time.perf_counter()
        self.enabled = enabled
        self.bar = None
        if enabled and self.stream.isatty():
            import os

            from tqdm import tqdm

            # a terminal that reports no size (a fresh pty: 0 x 0) would make tqdm draw nothing
            try:
                cols, rows = os.get_terminal_size(self.stream.fileno())
            except (OSError, ValueError, AttributeError):
                cols, rows = 0, 0
            self.bar = tqdm(total=total, unit="asset", file=self.stream, dynamic_ncols=cols > 0,
                            ncols=cols if cols > 0 else 100, nrows=rows if rows > 0 else 24)

    def update(self, record) -> None:
        self.count += 1
        if not self.enabled:
            return
        worst = record.worst or "clean"
        if self.bar is not None:
            self.bar.set_postfix_str(f"{worst}: {record.path[-40:]}", refresh=False)
            self.bar.update(1)
            return
        rate = self.count / max(time.perf_counter() - self.t0, 1e-9)
        eta = (self.total - self.count) / rate if rate else 0.0
        tag = " (cached)" if record.cached else ""
        print(f"[{self.count}/{self.total}] {record.path}: {worst}{tag} ({rate:.2f} assets/s, ETA {eta:.0f} s)",
              file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
