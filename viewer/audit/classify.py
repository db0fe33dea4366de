"""Reader warnings and load errors turned into finding codes, by what their one line says.

The readers speak in sentences (the CLI prints them); the audit needs stable codes. The rules
match the readers' own wording (viewer/io), first match wins; tests/audit/test_classify.py holds
one real line of each.
"""

from __future__ import annotations

import re

from .records import Finding

# warnings that another check reports with its own code (influence counts, repaired binds)
_COUNTED = re.compile(r"influences; kept|not summing to 1|had no weight|singular inverse bind matrix")

WARNING_RULES = [
    ("warn.texture", r"\b(image|texture)\b.*(not loaded|could not be decoded|not found)"),
    ("warn.units", r"^BVH units:"),
    ("warn.truncated", r"MOTION (has more values|declares)"),
    ("warn.inherit", r"inherit their parent's scale"),
    ("warn.empty-clip", r"animates nothing|names no frame|no such frame"),
    ("warn.names", r"targetNames|morph weights for \d+ targets"),
    ("warn.unsupported", r"uses mode|unknown path|point or line faces|skipped unknown|not OPAQUE|"
                         r"TEXCOORD_|TANGENT has shape|without a skin|has a skin but|recomputed|ignored"),
]

ERROR_RULES = [
    ("clip.keys-order", r"not strictly increasing|out of order"),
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


def error_code(message: str) -> str:
    """The code of a load error's one line (load.error when no rule says more)."""
    return next((c for c, rule in ERROR_RULES if re.search(rule, message)), "load.error")
