"""``ViewerWidget.save_html``: one self-contained page, the bundled front end and the widget's state
inlined (bytes as base64), played by the browser driver with a stand-in for anywidget's model."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from . import frontend

SKIP = {"_esm", "_css", "_anywidget_id", "palette", "morph", "layout", "tabbable", "tooltip",
        "_dom_classes", "keys"}

BOOT = """
const read = (id) => JSON.parse(document.getElementById(id).textContent);
const state = read("viewer-state");
for (const [k, v] of Object.entries(state)) {
  if (v && typeof v === "object" && "__bytes__" in v) {
    const raw = atob(v.__bytes__), out = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
    state[k] = new DataView(out.buffer);
  }
}
const listeners = new Map();
const model = {
  get: (k) => state[k],
  set(k, v) { state[k] = v; for (const f of listeners.get("change:" + k) || []) f(); },
  on(e, f) { if (!listeners.has(e)) listeners.set(e, []); listeners.get(e).push(f); },
  off(e, f) { listeners.set(e, (listeners.get(e) || []).filter((g) => g !== f)); },
  save_changes() {},
  send(content) { (window.viewerSent ||= []).push(content); },
};
window.viewerModel = model;
window.viewerListeners = listeners;
try {
  const url = URL.createObjectURL(new Blob([read("viewer-esm")], { type: "text/javascript" }));
  const widget = (await import(url)).default;
  window.viewerCleanup = await widget.render({ model, el: document.getElementById("viewer") });
  document.body.dataset.ready = "1";
} catch (e) {
  document.body.dataset.error = String(e);
  throw e;
}
"""


def page_state(widget) -> dict:
    """The synced traits the page needs, bytes as {"__bytes__": base64}; always the browser driver."""
    state = {}
    for name in widget.keys:
        if name in SKIP or name.startswith("_"):
            continue
        value = getattr(widget, name)
        if isinstance(value, (bytes, bytearray, memoryview)):
            value = {"__bytes__": base64.b64encode(bytes(value)).decode("ascii")}
        state[name] = value
    state["driver"] = "browser"
    return state


def _json_script(element_id: str, value) -> str:
    text = json.dumps(value).replace("</", "<\\/")  # "\/" is "/" to JSON; nothing closes the element
    return f'<script type="application/json" id="{element_id}">{text}</script>'


def html_page(widget, title: str = "viewer") -> str:
    return "\n".join([
        "<!doctype html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{html.escape(title)}</title>",
        "<style>body{margin:8px;background:#fff}</style></head><body>", '<div id="viewer"></div>',
        _json_script("viewer-state", page_state(widget)), _json_script("viewer-esm", frontend.bundle_text()),
        f'<script type="module">{BOOT}</script>', "</body></html>", ""])


def write_page(widget, path) -> Path:
    path = Path(path)
    path.write_text(html_page(widget, title=f"viewer: {Path(widget.character.model.path).name}"), encoding="utf-8")
    return path
