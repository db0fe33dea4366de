"""The .x token stream as a tree of data objects.

An object is ``Type [Name] { members... children... }``; its members are kept
as one flat float64 array (``nums``) plus its strings, in file order, and its
children as nested objects or references (``{ Name }``). Templates parse the
same way and are dropped by the caller.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError

MAX_NESTING = 4096  # frames nest as deep as the skeleton; nothing legitimate comes near this
MAX_OBJECTS = 1 << 18  # each data object costs ~1 KB of Python objects


@dataclass
class XRef:
    name: str


@dataclass
class XObject:
    type: str
    name: str | None = None
    parts: list = field(default_factory=list)  # nums arrays, in order
    strings: list = field(default_factory=list)
    children: list = field(default_factory=list)  # XObject | XRef
    _nums: np.ndarray | None = None

    @property
    def nums(self) -> np.ndarray:
        if self._nums is None:
            self._nums = np.concatenate(self.parts) if self.parts else np.zeros(0)
        return self._nums

    def objects(self, type_: str) -> list:
        return [c for c in self.children if isinstance(c, XObject) and c.type == type_]

    def label(self) -> str:
        return f"{self.type} {self.name!r}" if self.name else self.type


def parse_objects(path, items: list) -> list[XObject]:
    roots: list[XObject] = []
    stack: list[XObject] = []
    i, n, count = 0, len(items), 0
    while i < n:
        item = items[i]
        kind = item[0]
        if kind == "name":
            nxt = items[i + 1] if i + 1 < n else None
            if nxt is not None and nxt[0] == "{":
                obj = XObject(item[1])
                i += 2
            elif nxt is not None and nxt[0] in ("name", "string") and i + 2 < n and items[i + 2][0] == "{":
                obj = XObject(item[1], nxt[1])
                i += 3
            else:  # a bare word (template member declarations): no data
                i += 1
                continue
            (stack[-1].children if stack else roots).append(obj)
            stack.append(obj)
            count += 1
            if len(stack) > MAX_NESTING or count > MAX_OBJECTS:
                raise ModelError(path, f"{obj.label()}: more than {MAX_NESTING} nested or {MAX_OBJECTS} data "
                                       "objects in all")
            continue
        if not stack:
            raise ModelError(path, f"unexpected {_show(item)} outside any data object")
        top = stack[-1]
        if kind == "nums":
            top.parts.append(item[1])
        elif kind == "string":
            top.strings.append(item[1])
        elif kind == "}":
            stack.pop()
        elif kind == "{":  # a reference { Name }
            if i + 2 < n and items[i + 1][0] in ("name", "string") and items[i + 2][0] == "}":
                top.children.append(XRef(items[i + 1][1]))
                i += 3
                continue
            raise ModelError(path, f"malformed reference inside {top.label()}")
        i += 1
    if stack:
        raise ModelError(path, f"truncated .x file: {stack[-1].label()} is never closed")
    return roots


def _show(item) -> str:
    if item[0] == "nums":
        return f"numbers {item[1][:4].tolist()}"
    return repr(item[-1])
