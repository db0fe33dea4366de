"""DirectX .x files into one token stream, whatever their encoding.

Header: ``xof 0302txt 0032`` (magic, version, format txt / bin / tzip / bzip,
float size 0032 / 0064). tzip / bzip are MSZIP: after the header a DWORD with
the decompressed size (header included), then chunks of (WORD decompressed
size, WORD compressed size, "CK" + raw deflate data), each chunk inflated with
the previous one as its dictionary.

The stream is a list of items: ``("{",)``, ``("}",)``, ``("name", str)``,
``("string", str)`` and ``("nums", ndarray)``. Separators (``;`` and ``,``)
carry no information for the standard templates, which are all
count-prefixed, so they are dropped. Numbers are converted in bulk with numpy:
there is no Python work per number.
"""

from __future__ import annotations

import re
import struct
import zlib

import numpy as np

from ..errors import ModelError
from .budget import inflate_limit, mib

HEADER = 16
# One pass, linear on any input: every alternative that opens (a string, a GUID, a comment) runs to
# its close or to the end, so no position is scanned twice; comments are tokens, so '#' or '//'
# inside a string stays part of the string.
TEXT_TOKEN = re.compile(r'"[^"]*"?|<[^>]*>?|//[^\n]*|#[^\n]*|[{}]|(?:[^\s;,{}"<>#/]|/(?!/))+')
MAX_DECOMPRESSED = 1 << 30


def tokenize(path, data: bytes) -> tuple[list, dict]:
    """(items, header info) for a whole .x file."""
    if len(data) < HEADER:
        raise ModelError(path, f"not a DirectX .x file: {len(data)} bytes, shorter than the header")
    magic, version, fmt, float_size = data[:4], data[4:8], data[8:12], data[12:16]
    if magic != b"xof ":
        raise ModelError(path, "not a DirectX .x file (missing the 'xof ' header)")
    if version not in (b"0302", b"0303", b"0301", b"0201"):
        raise ModelError(path, f"unsupported .x version {version.decode('latin-1')!r}")
    if float_size not in (b"0032", b"0064"):
        raise ModelError(path, f"bad .x float size {float_size.decode('latin-1')!r} (expected 0032 or 0064)")
    info = {"version": version.decode(), "format": fmt.decode("latin-1").strip(),
            "float_bits": int(float_size.decode())}
    body = data[HEADER:]
    if fmt in (b"tzip", b"bzip"):
        body = _mszip(path, data)
    if fmt in (b"txt ", b"tzip"):
        return _text_items(path, body), info
    if fmt in (b"bin ", b"bzip"):
        return _binary_items(path, body, 8 if float_size == b"0064" else 4), info
    raise ModelError(path, f"unknown .x format {fmt.decode('latin-1')!r}")


def _mszip(path, data: bytes) -> bytes:
    if len(data) < HEADER + 4:
        raise ModelError(path, "truncated compressed .x file")
    total = struct.unpack_from("<I", data, HEADER)[0] - HEADER
    if not 0 <= total <= MAX_DECOMPRESSED:
        raise ModelError(path, f"compressed .x file claims {total} bytes uncompressed")
    limit = min(MAX_DECOMPRESSED, inflate_limit(len(data)))
    if total > limit:
        raise ModelError(path, f"compressed .x file claims {mib(total)} uncompressed from {mib(len(data))}, "
                               f"more than the {mib(limit)} allowed (a decompression bomb?)")
    out, prev, pos = bytearray(), b"", HEADER + 4
    while len(out) < total:
        if pos + 4 > len(data):
            raise ModelError(path, f"truncated compressed .x file: {len(out)} of {total} bytes")
        usize, csize = struct.unpack_from("<HH", data, pos)
        pos += 4
        chunk = data[pos:pos + csize]
        pos += csize
        if len(chunk) < csize or chunk[:2] != b"CK":
            raise ModelError(path, "corrupt MSZIP chunk in compressed .x file")
        try:
            d = zlib.decompressobj(-15, zdict=prev) if prev else zlib.decompressobj(-15)
            block = d.decompress(chunk[2:], usize)  # bounded: no flush(), which inflates the rest
        except zlib.error as e:
            raise ModelError(path, f"corrupt MSZIP chunk in compressed .x file ({e})") from None
        if len(block) != usize:
            raise ModelError(path, f"MSZIP chunk inflates to {len(block)} bytes, header says {usize}")
        out += block
        prev = block
    return bytes(out[:total])


# -- text ------------------------------------------------------------------------------

def _text_items(path, body: bytes) -> list:
    text = body.decode("latin-1")
    tokens = TEXT_TOKEN.findall(text)
    if "//" in text or "#" in text:
        tokens = [t for t in tokens if t[0] != "#" and not t.startswith("//")]
    if not tokens:
        return []
    first = np.frombuffer("".join(t[0] for t in tokens).encode("latin-1"), np.uint8)
    numeric = ((first >= 48) & (first <= 57)) | (first == 45) | (first == 43) | (first == 46)
    num_idx = np.flatnonzero(numeric)
    try:
        numbers = np.array([tokens[i] for i in num_idx], dtype=np.float64)
    except ValueError:
        bad = next(tokens[i] for i in num_idx if not _is_number(tokens[i]))
        raise ModelError(path, f"bad number {bad[:40]!r}") from None
    finite = np.isfinite(numbers)
    if not finite.all():
        bad = tokens[num_idx[int(np.argmin(finite))]]
        raise ModelError(path, f"number {bad[:40]!r} is not finite (NaN or out of range)")
    items = []
    k = 0  # next unconsumed position in num_idx
    for s in np.flatnonzero(~numeric).tolist() + [len(tokens)]:
        end = int(np.searchsorted(num_idx, s, "left"))
        if end > k:
            items.append(("nums", numbers[k:end]))
            k = end
        if s == len(tokens):
            break
        tok = tokens[s]
        c = tok[0]
        if c == "{" or c == "}":
            items.append((c,))
        elif c == '"':
            if len(tok) < 2 or tok[-1] != '"':
                raise ModelError(path, f"truncated .x file: a string is never closed ({tok[:40]!r})")
            items.append(("string", tok[1:-1]))
        elif c == "<":
            if tok[-1] != ">":
                raise ModelError(path, f"truncated .x file: a GUID is never closed ({tok[:40]!r})")
            continue
        else:
            items.append(("name", tok))
    return items


def _is_number(tok: str) -> bool:
    try:
        float(tok)
        return True
    except ValueError:
        return False


# -- binary ----------------------------------------------------------------------------

NAME, STRING, INTEGER, GUID, INT_LIST, FLOAT_LIST = 1, 2, 3, 5, 6, 7
OBRACE, CBRACE = 10, 11
KEYWORDS = {31: "template", 40: "WORD", 41: "DWORD", 42: "FLOAT", 43: "DOUBLE", 44: "CHAR", 45: "UCHAR",
            46: "SWORD", 47: "SDWORD", 48: "VOID", 49: "LPSTR", 50: "UNICODE", 51: "CSTRING", 52: "array"}
PUNCTUATION = {12, 13, 14, 15, 16, 17, 18, 19, 20}  # ( ) [ ] < > . , ;


def _binary_items(path, body: bytes, float_bytes: int) -> list:
    items, pos, n = [], 0, len(body)
    fdtype = np.dtype("<f8" if float_bytes == 8 else "<f4")

    def need(count):
        if pos + count > n:
            raise ModelError(path, f"truncated binary .x file at byte {HEADER + pos}")

    while pos < n:
        need(2)
        tok = struct.unpack_from("<H", body, pos)[0]
        pos += 2
        if tok in (NAME, STRING):
            need(4)
            length = struct.unpack_from("<I", body, pos)[0]
            pos += 4
            need(length)
            s = body[pos:pos + length].decode("latin-1")
            pos += length
            if tok == STRING:
                need(2)
                pos += 2  # the terminating separator token
                items.append(("string", s))
            else:
                items.append(("name", s))
        elif tok == INTEGER:
            need(4)
            items.append(("nums", np.array([struct.unpack_from("<I", body, pos)[0]], np.float64)))
            pos += 4
        elif tok == GUID:
            need(16)
            pos += 16
        elif tok in (INT_LIST, FLOAT_LIST):
            need(4)
            count = struct.unpack_from("<I", body, pos)[0]
            pos += 4
            size = count * (4 if tok == INT_LIST else float_bytes)
            need(size)
            dtype = np.dtype("<u4") if tok == INT_LIST else fdtype
            nums = np.frombuffer(body, dtype, count, pos).astype(np.float64)
            if not np.all(np.isfinite(nums)):
                raise ModelError(path, f"binary .x: a float list at byte {HEADER + pos} holds NaN or infinity")
            items.append(("nums", nums))
            pos += size
        elif tok == OBRACE:
            items.append(("{",))
        elif tok == CBRACE:
            items.append(("}",))
        elif tok in KEYWORDS:
            items.append(("name", KEYWORDS[tok]))
        elif tok in PUNCTUATION:
            continue
        else:
            raise ModelError(path, f"bad token {tok} in binary .x file at byte {HEADER + pos - 2}")
    return items
