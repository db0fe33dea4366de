"""Reader warnings and load errors turned into finding codes, by what their one line says.

The readers speak in sentences (the CLI prints them); the audit needs stable codes. The rules
match the readers' own wording (viewer/io), first match wins; tests/audit/test_classify.py holds
one real line of each.
"""

from __future__ import annotations

import json
import re

from .records import Finding

# warnings that another check reports with its own code (influence counts, repaired binds)
_COUNTED = re.compile(r"influences; kept|not summing to 1|had no weight|singular inverse bind matrix")

WARNING_RULES = [
    ("warn.texture", r"\b(image|texture)\b.*(not loaded|could not be decoded|not found)"),
    ("warn.units", r"^BVH units:"),
    ("warn.truncated", r"MOTION (has more values|declares)"),
    ("warn.inherit", r"inherit their parent's scale"),
    ("warn.reference", r"which does not exist|names no frame|no such frame|is not defined"),
    ("warn.empty-clip", r"animates nothing"),
    ("warn.names", r"targetNames|morph weights for \d+ targets"),
    ("warn.unsupported", r"uses mode|unknown path|point or line faces|skipped unknown|not OPAQUE|"
                         r"TEXCOORD_|TANGENT has shape|without a skin|has a skin but|recomputed|ignored"),
]

ERROR_RULES = [
    ("clip.keys-order", r"times are not strictly increasing|key times? .*out of order"),
    ("clip.nan", r"(clip|animation).*(NaN|not finite)|keys contains NaN"),
    ("material.extension", r"requires glTF extension"),
    ("load.nothing", r"nothing to show"),
]


def warning_findings(warnings: list[str]) -> list[Finding]:
    out = []
    for text in warnings:
        if _COUNTED.search(text):
            continue
        code = next((c for c, rule in WARNING_RULES if re.search(rule, text)), "warn.other")
        out.append(Finding.of(code, text))
    return out


def error_code(message: str, path: str | None = None) -> str:
    """The code of a load error's one line (load.error when no rule says more). glTF names a bad
    accessor by index; the document then says whether an animation reads it."""
    m = re.search(r"accessor (\d+) contains NaN", message)
    if m and path and int(m.group(1)) in _animation_accessors(path):
        return "clip.nan"
    return next((c for c, rule in ERROR_RULES if re.search(rule, message)), "load.error")


def _animation_accessors(path: str) -> set[int]:
    """The accessors a glTF document's animation samplers read (empty for anything unreadable)."""
    try:
        with open(path, "rb") as f:
            head = f.read(20)
            if head[:4] == b"glTF":
                size = int.from_bytes(head[12:16], "little")
                doc = json.loads(f.read(min(size, 64 << 20)))
            else:
                doc = json.loads(head + f.read(64 << 20))
        return {int(v) for a in doc.get("animations", []) for s in a.get("samplers", [])
                for v in (s.get("input"), s.get("output")) if isinstance(v, (int, float))}
    except (OSError, ValueError, TypeError, AttributeError):
        return set()
