"""What an audit produces: a Finding per problem, an AssetRecord per file, the Report over all.

Plain data that round-trips through JSON (report.json, the cache, the pipe from a worker): the
Python API returns the same objects the report file holds.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

from .codes import CODES, SEVERITIES

SCHEMA = "viewer-audit/1"


@dataclass
class Finding:
    """One problem: a stable ``code`` (codes.CODES), its severity, a message, and where it is."""

    code: str
    severity: str
    message: str
    where: dict = field(default_factory=dict)  # any of clip, joint, mesh, material, texture

    @classmethod
    def of(cls, code: str, message: str, **where) -> Finding:
        return cls(code, CODES[code][0], message, {k: v for k, v in where.items() if v is not None})


@dataclass
class AssetRecord:
    """The audit of one file: its identity (path, content hash, format), figures, findings, thumbnails."""

    path: str
    hash: str = ""
    format: str = ""
    status: str = "ok"  # "ok" (opened and checked) or "failed" (see its load.* finding)
    figures: dict = field(default_factory=dict)
    clips: list = field(default_factory=list)  # per clip: name, duration, keys and its measures
    findings: list[Finding] = field(default_factory=list)
    thumbnails: dict = field(default_factory=dict)  # "still": relative path; "clips": {clip: path}
    seconds: float = 0.0
    cached: bool = False

    @property
    def worst(self) -> str | None:
        """The most severe severity among the findings (None when there are none)."""
        found = {f.severity for f in self.findings}
        return next((s for s in SEVERITIES if s in found), None)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["worst"] = self.worst
        return d

    @classmethod
    def from_dict(cls, d: dict) -> AssetRecord:
        fields = {k: v for k, v in d.items() if k in cls.__dataclass_fields__}
        fields["findings"] = [Finding(**f) for f in d.get("findings", [])]
        return cls(**fields)


def failed(path: str, code: str, message: str, seconds: float = 0.0) -> AssetRecord:
    """The record of an asset that could not be audited (load.error, load.timeout, ...)."""
    return AssetRecord(path=path, format=Path(path).suffix.lower().lstrip("."), status="failed",
                       findings=[Finding.of(code, message)], seconds=seconds)


@dataclass
class Report:
    """Every asset's record, in path order, with the run's options and totals."""

    assets: list[AssetRecord]
    options: dict = field(default_factory=dict)
    viewer_version: str = ""
    created: str = ""
    seconds: float = 0.0
    interrupted: bool = False

    def summary(self) -> dict:
        by_severity = {s: 0 for s in SEVERITIES}
        by_code: dict[str, int] = {}
        for a in self.assets:
            for f in a.findings:
                by_severity[f.severity] += 1
                by_code[f.code] = by_code.get(f.code, 0) + 1
        worst = {s: sum(1 for a in self.assets if a.worst == s) for s in SEVERITIES}
        return {"assets": len(self.assets), "failed": sum(a.status == "failed" for a in self.assets),
                "cached": sum(a.cached for a in self.assets), "findings": by_severity,
                "assets_by_worst": worst, "codes": dict(sorted(by_code.items()))}

    def fails(self, fail_on: str) -> bool:
        """Whether ``--fail-on error|warning|never`` is met."""
        if fail_on == "never":
            return False
        levels = SEVERITIES[: SEVERITIES.index(fail_on) + 1]
        return any(a.worst in levels for a in self.assets)

    def to_dict(self) -> dict:
        return {"schema": SCHEMA, "viewer_version": self.viewer_version, "created": self.created,
                "seconds": self.seconds, "interrupted": self.interrupted, "options": self.options,
                "summary": self.summary(), "codes": {c: {"severity": s, "meaning": m} for c, (s, m) in CODES.items()},
                "assets": [a.to_dict() for a in self.assets]}

    @classmethod
    def from_dict(cls, d: dict) -> Report:
        return cls(assets=[AssetRecord.from_dict(a) for a in d["assets"]], options=d.get("options", {}),
                   viewer_version=d.get("viewer_version", ""), created=d.get("created", ""),
                   seconds=d.get("seconds", 0.0), interrupted=d.get("interrupted", False))
