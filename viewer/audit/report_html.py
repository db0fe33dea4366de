"""report.html: one self-contained page over the report's data (inline script and style, no network;
thumbnails by relative path, so the folder can be opened as it is or copied whole)."""

from __future__ import annotations

import json
from importlib.resources import files

PLACEHOLDER = "__REPORT_DATA__"


def html_page(data: dict) -> str:
    template = files("viewer.audit").joinpath("report_template.html").read_text(encoding="utf-8")
    # no "<", ">" or "&" inside the <script>: "</script" would end it and "<!--<script" would put the
    # parser in a state where nothing ends it (names from third-party files reach the messages)
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False)
    payload = payload.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    return template.replace(PLACEHOLDER, payload)
