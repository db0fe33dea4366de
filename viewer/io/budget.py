"""How much one load may decode, relative to the bytes it read.

A 3 KB glTF can ask for 256 MB of zeros per accessor and a 1 MB MSZIP .x can inflate to a GiB; a
mesh drawn by 300 nodes or a texture shared by 12 materials multiplies whatever it decodes. Every
reader charges what it allocates from file data to one Budget, so a load's memory stays a small
multiple of what it read: ``RATIO`` times the bytes read plus ``FLOOR`` (what a small file that
legitimately expands, e.g. sparse morph targets, may use).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError

FLOOR = 64 << 20
RATIO = 8
# An MSZIP .x may inflate to this much more than its compressed size (text .x compresses 4-8x;
# each inflated byte costs ~30 in tokens).
INFLATE_FLOOR = 16 << 20
INFLATE_RATIO = 8


def mib(n: int) -> str:
    return f"{n / (1 << 20):.1f} MiB"


class Budget:
    def __init__(self, model: Path):
        self.model = Path(model)
        self.read = 0
        self.used = 0

    @property
    def limit(self) -> int:
        return FLOOR + RATIO * self.read

    def add_input(self, nbytes: int) -> None:
        self.read += int(nbytes)

    def fits(self, nbytes: int) -> bool:
        return self.used + int(nbytes) <= self.limit

    def charge(self, nbytes: int, what: str) -> None:
        """Account ``nbytes`` decoded for ``what``; ModelError once the load's budget is spent."""
        if not self.fits(nbytes):
            raise ModelError(self.model, f"{what} would decode {mib(int(nbytes))}, beyond this file's budget "
                                         f"({mib(self.limit)}: {RATIO}x the {mib(self.read)} read + {mib(FLOOR)}; "
                                         f"{mib(self.used)} used)")
        self.used += int(nbytes)


def inflate_limit(compressed_bytes: int) -> int:
    return INFLATE_FLOOR + INFLATE_RATIO * int(compressed_bytes)
