"""BVH motion capture (HIERARCHY + MOTION) into the runtime model: a skeleton and one clip.

Conventions (as Biovision defined them and assimp / three.js read them):
  local = T(position) R, with position the joint's OFFSET, replaced by its position channels
  where it has them; R the product of the rotation channels in the order they are listed
  (``Zrotation Xrotation Yrotation`` is Rz Rx Ry on column vectors), angles in degrees.
  An End Site becomes a joint ``EndSite_<parent>`` (assimp's name) (it gives the last bone its length).
The MOTION block is parsed in one numpy call and every frame's rotations are composed as
arrays (frames x joints); nothing loops per frame. BVH is right-handed, Y up; its unit is the
file's own: ``units`` scales it to metres (see UNITS; "auto" guesses from the skeleton's height).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..anim import quat
from ..anim.clip import Channel, build_clip
from ..anim.skeleton import Skeleton
from ..errors import ModelError
from ..model import Model
from .files import read_file
from .reader_common import unique_names

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "cmu": 0.0254 / 0.45}
HUMAN_HEIGHT_M = 1.7  # "auto" picks the unit that makes the rest skeleton closest to this (log scale)
MAX_JOINTS = 10_000
AXES = {"X": 0, "Y": 1, "Z": 2}
_TOKEN = re.compile(rb"[{}]|[^\s{}]+")


def load_bvh(path: str | Path, units: str | float | None = "auto") -> Model:
    path = Path(path)
    data = read_file(path, path)
    return _Reader(path, data).build(units)


def unit_scale(units: str | float | None, height: float) -> tuple[float, str]:
    """Metres per file unit and how it was chosen."""
    if units is None or units == "auto":
        if height <= 0:
            return 1.0, "metres (no extent to guess from)"
        name = min(UNITS, key=lambda k: abs(np.log(height * UNITS[k] / HUMAN_HEIGHT_M)))
        return UNITS[name], f"{name} (guessed: the rest skeleton is {height:.4g} units tall)"
    if isinstance(units, str) and units in UNITS:
        return UNITS[units], units
    try:
        factor = float(units)
    except (TypeError, ValueError):
        raise ValueError(f"unknown unit {units!r} (known: auto, {', '.join(UNITS)} or a factor)") from None
    if not np.isfinite(factor) or factor <= 0:
        raise ValueError(f"unit factor {units!r} must be a positive number")
    return factor, f"x{factor:g}"


class _Reader:
    def __init__(self, path: Path, data: bytes):
        self.path = path
        self.data = data

    def fail(self, problem: str):
        raise ModelError(self.path, problem)

    def build(self, units) -> Model:
        head, motion = self._split()
        self._hierarchy(head)
        frames, frame_time, values = self._motion(motion)
        offsets = np.array(self.offsets, np.float64).reshape(-1, 3)
        height = self._rest_height(offsets)
        try:
            scale, how = unit_scale(units, height)
        except ValueError as e:
            self.fail(str(e))
        if "guessed" in how:
            self.warnings.append(f"BVH units: {how}; 1 unit = {scale:g} m (--units to change)")
        skeleton = Skeleton(names=tuple(self.names), parents=np.array(self.parents, np.int32),
                            rest_translation=offsets * scale,
                            rest_rotation=np.tile(quat.IDENTITY, (len(self.names), 1)),
                            rest_scale=np.ones((len(self.names), 3)))
        clips = [self._clip(values, frame_time, scale)] if frames else []
        source = {"node_count": len(self.names), "frames": frames, "frame_time": frame_time,
                  "channels": int(sum(len(c) for c in self.channels)), "unit_m": scale, "units": how,
                  "scenes": [], "default_scene": None,
                  "summary": f"BVH, {frames} frames at {1 / frame_time:.4g} fps, "
                             f"{sum(len(c) for c in self.channels)} channels, units {how}"}
        return Model(path=self.path, format="bvh", skeleton=skeleton, skins=[], meshes=[], materials=[],
                     clips=clips, warnings=self.warnings, source=source)

    # -- HIERARCHY ----------------------------------------------------------------------

    def _split(self) -> tuple[bytes, bytes]:
        text = self.data.lstrip(b"\xef\xbb\xbf")
        if not text.lstrip().upper().startswith(b"HIERARCHY"):
            self.fail("not a BVH file (it does not start with HIERARCHY)")
        m = re.search(rb"^\s*MOTION\b", text, re.MULTILINE)
        if m is None:
            self.fail("no MOTION section")
        return text[:m.start()], text[m.end():]

    def _hierarchy(self, head: bytes):
        cur = _Cursor(self, _TOKEN.findall(head)[1:])  # past HIERARCHY
        self.names, self.parents, self.offsets, self.channels = [], [], [], []
        self.warnings: list[str] = []
        stack: list[int] = []  # open joints; -2 marks an End Site
        handlers = {b"ROOT": self._joint, b"JOINT": self._joint, b"END": self._end_site, b"OFFSET": self._offset,
                    b"CHANNELS": self._channels}
        while cur.more():
            tok = cur.take("the hierarchy")
            handler = handlers.get(tok.upper())
            if handler is not None:
                handler(cur, tok, stack)
            elif tok == b"}":
                if not stack:
                    self.fail("unbalanced '}' in HIERARCHY")
                stack.pop()
            else:
                self.fail(f"unexpected {tok.decode('latin-1')[:40]!r} in HIERARCHY")
        if stack:
            self.fail("HIERARCHY ends with an open joint (missing '}')")
        if not self.names:
            self.fail("HIERARCHY has no ROOT")
        self.names = unique_names(self.names)  # repeated joint names: the later ones renamed, in linear time

    def _joint(self, cur, tok: bytes, stack: list[int]):
        if (tok.upper() == b"JOINT") != bool(stack) or (stack and stack[-1] == -2):
            self.fail(f"{tok.decode('latin-1')} in the wrong place")
        name = cur.take("a joint name").decode("utf-8", "replace")
        self._open_joint(name, stack[-1] if stack else -1)
        if cur.take(f"joint {name!r}") != b"{":
            self.fail(f"joint {name!r}: expected '{{'")
        stack.append(len(self.names) - 1)

    def _end_site(self, cur, _tok: bytes, stack: list[int]):
        if not stack or stack[-1] == -2:
            self.fail("End Site outside a joint")
        cur.take("End Site")  # "Site"
        if cur.take("End Site") != b"{":
            self.fail("End Site: expected '{'")
        parent = stack[-1]
        self._open_joint(f"EndSite_{self.names[parent]}", parent)
        stack.append(-2)

    def _offset(self, cur, _tok: bytes, stack: list[int]):
        if not stack:
            self.fail("OFFSET outside a joint")
        self.offsets[-1 if stack[-1] == -2 else stack[-1]] = [cur.number("OFFSET") for _ in range(3)]

    def _channels(self, cur, _tok: bytes, stack: list[int]):
        if not stack or stack[-1] == -2:
            self.fail("CHANNELS outside a joint")
        count = cur.number("CHANNELS count")
        if count != int(count) or not 0 <= count <= 9:
            self.fail(f"CHANNELS count {count:g} is not 0 to 9")
        names = [cur.take("CHANNELS").decode("latin-1") for _ in range(int(count))]
        for c in names:
            if len(c) < 9 or c[0].upper() not in AXES or c[1:].lower() not in ("position", "rotation"):
                self.fail(f"joint {self.names[stack[-1]]!r}: unknown channel {c!r}")
        self.channels[stack[-1]] = names

    def _open_joint(self, name: str, parent: int):
        if len(self.names) >= MAX_JOINTS:
            self.fail(f"more than {MAX_JOINTS} joints")
        self.names.append(name)
        self.parents.append(parent)
        self.offsets.append([0.0, 0.0, 0.0])
        self.channels.append([])

    def _rest_height(self, offsets: np.ndarray) -> float:
        world = offsets.copy()
        for i, p in enumerate(self.parents):  # load time only; parents come first
            if p >= 0:
                world[i] += world[p]
        return float(np.ptp(world, axis=0).max()) if len(world) > 1 else 0.0

    # -- MOTION -------------------------------------------------------------------------

    def _motion(self, motion: bytes):
        m = re.match(rb"\s*Frames:\s*(\S+)\s*Frame\s+Time:\s*(\S+)", motion, re.IGNORECASE)
        if m is None:
            self.fail("MOTION must begin with 'Frames: N' and 'Frame Time: T'")
        try:
            frames, frame_time = int(m.group(1)), float(m.group(2))
        except ValueError:
            self.fail(f"bad MOTION header {m.group(0).strip().decode('latin-1')[:60]!r}")
        if frames < 0:
            self.fail(f"Frames: {frames} is negative")
        if not np.isfinite(frame_time) or frame_time <= 0:
            self.fail(f"Frame Time {frame_time:g} must be a positive number of seconds")
        width = sum(len(c) for c in self.channels)
        body = motion[m.end():]
        if width == 0:
            return (frames, frame_time, np.zeros((frames, 0))) if frames else (0, frame_time, None)
        # A count from the file bounds the parse: never trust it for an allocation beyond the text.
        values = _parse_numbers(body, limit=frames * width + 1)
        if values is None:
            self.fail("MOTION data holds something that is not a number")
        if len(values) > frames * width:
            self.warnings.append(f"MOTION has more values than {frames} frames of {width} channels; "
                                 "the extra ones are ignored")
        complete = min(frames, len(values) // width)
        if complete < frames:
            self.warnings.append(f"MOTION declares {frames} frames but holds {complete} complete ones")
        values = values[:complete * width].reshape(complete, width)
        if not np.all(np.isfinite(values)):
            self.fail("MOTION data holds NaN or infinite values")
        return complete, frame_time, values

    # -- the clip -----------------------------------------------------------------------

    def _clip(self, values: np.ndarray, frame_time: float, scale: float):
        frames = len(values)
        times = np.arange(frames) * frame_time
        j = len(self.names)
        # Column of each (joint, axis) position value and (joint, slot) rotation, -1 where absent.
        pos_col = np.full((j, 3), -1)
        rot_col = np.full((j, 3), -1)
        rot_axis = np.zeros((j, 3), np.int64)
        col = 0
        for k, names in enumerate(self.channels):
            slot = 0
            for c in names:
                axis = AXES[c[0].upper()]
                if c[1:].lower() == "position":
                    pos_col[k, axis] = col
                else:
                    if slot == 3:
                        self.fail(f"joint {self.names[k]!r} has more than three rotation channels")
                    rot_col[k, slot], rot_axis[k, slot] = col, axis
                    slot += 1
                col += 1
        padded = np.concatenate([values, np.zeros((frames, 1))], axis=1)  # column -1 reads 0
        offsets = np.array(self.offsets, np.float64).reshape(-1, 3)
        translation = np.where(pos_col >= 0, padded[:, pos_col], offsets) * scale  # (F, J, 3)
        rotation = np.tile(quat.IDENTITY, (frames, j, 1))
        for slot in range(3):  # Rc1 Rc2 Rc3: the first listed is the outermost
            axis = np.eye(3)[rot_axis[:, slot]]
            angle = np.radians(padded[:, rot_col[:, slot]])
            rotation = quat.multiply(rotation, quat.from_axis_angle(axis, angle))
        rotation = _continuous(rotation)
        animated_t = np.flatnonzero((pos_col >= 0).any(axis=1))
        animated_r = np.flatnonzero((rot_col >= 0).any(axis=1))
        channels = [Channel(int(k), "translation", "LINEAR", times, translation[:, k]) for k in animated_t]
        channels += [Channel(int(k), "rotation", "LINEAR", times, rotation[:, k]) for k in animated_r]
        return build_clip(self.path.stem, channels)


def _parse_numbers(body: bytes, limit: int) -> np.ndarray | None:
    """Whitespace-separated decimals as float64, at most ``limit`` of them; None if one is not a number."""
    tokens = body.split(None, limit)[:limit]
    if not tokens:
        return np.zeros(0)
    try:
        return np.array(tokens, dtype=np.float64)  # numpy parses the bytes in C
    except ValueError:
        return None


def _continuous(q: np.ndarray) -> np.ndarray:
    """Keys kept in one hemisphere frame to frame (axis 0), so interpolation takes the short way."""
    if len(q) < 2:
        return q
    flips = np.sum(q[1:] * q[:-1], axis=-1) < 0
    sign = np.concatenate([np.ones((1,) + flips.shape[1:]), np.cumprod(np.where(flips, -1.0, 1.0), axis=0)])
    return q * sign[..., None]


class _Cursor:
    """The HIERARCHY's tokens, taken one at a time; running out is an error naming what was expected."""

    def __init__(self, reader, tokens: list[bytes]):
        self.reader, self.tokens, self.pos = reader, tokens, 0

    def more(self) -> bool:
        return self.pos < len(self.tokens)

    def take(self, what: str) -> bytes:
        if self.pos >= len(self.tokens):
            self.reader.fail(f"HIERARCHY ends inside {what}")
        self.pos += 1
        return self.tokens[self.pos - 1]

    def number(self, what: str) -> float:
        tok = self.take(what)
        try:
            v = float(tok)
        except ValueError:
            self.reader.fail(f"{what}: {tok.decode('latin-1')!r} is not a number")
        if not np.isfinite(v):
            self.reader.fail(f"{what} is not finite")
        return v

