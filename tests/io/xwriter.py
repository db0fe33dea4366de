"""Small .x files for tests: text, and the same content as binary and MSZIP-compressed.

The binary encoder walks the text tokens: names, strings, integers and float
lists become the binary tokens D3DX writes; the MSZIP encoder splits the
payload into chunks deflated with the previous chunk as dictionary.
"""

from __future__ import annotations

import re
import struct
import zlib

TOKEN = re.compile(r'"[^"]*"|<[^>]*>|[{}]|;|,|[^\s;,{}"<>]+')


def text_file(body: str, version: str = "0303") -> bytes:
    return f"xof {version}txt 0032\n{body}".encode()


def binary_body(body: str, float_bytes: int = 4) -> bytes:
    out = bytearray()
    nums: list[str] = []

    def flush():
        if not nums:
            return
        if all(re.fullmatch(r"\d+", n) for n in nums):
            out.extend(struct.pack("<HI", 6, len(nums)) + struct.pack(f"<{len(nums)}I", *map(int, nums)))
        else:
            fmt = "d" if float_bytes == 8 else "f"
            out.extend(struct.pack("<HI", 7, len(nums)) + struct.pack(f"<{len(nums)}{fmt}", *map(float, nums)))
        nums.clear()

    for tok in TOKEN.findall(body):
        if tok in (";", ","):
            continue
        if re.fullmatch(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", tok):
            nums.append(tok)
            continue
        flush()
        if tok == "{":
            out.extend(struct.pack("<H", 10))
        elif tok == "}":
            out.extend(struct.pack("<H", 11))
        elif tok.startswith('"'):
            s = tok[1:-1].encode()
            out.extend(struct.pack("<HI", 2, len(s)) + s + struct.pack("<H", 20))
        elif tok.startswith("<"):
            out.extend(struct.pack("<H", 5) + bytes(16))
        else:
            s = tok.encode()
            out.extend(struct.pack("<HI", 1, len(s)) + s)
    flush()
    return bytes(out)


def binary_file(body: str, float_bytes: int = 4) -> bytes:
    return f"xof 0303bin 00{32 if float_bytes == 4 else 64}".encode() + binary_body(body, float_bytes)


def mszip(header: bytes, payload: bytes, chunk: int = 4096) -> bytes:
    out = bytearray(header)
    out += struct.pack("<I", len(payload) + 16)
    prev = b""
    for i in range(0, len(payload), chunk):
        block = payload[i:i + chunk]
        c = zlib.compressobj(9, zlib.DEFLATED, -15, zdict=prev) if prev else zlib.compressobj(9, zlib.DEFLATED, -15)
        data = b"CK" + c.compress(block) + c.flush()
        out += struct.pack("<HH", len(block), len(data)) + data
        prev = block
    return bytes(out)


def compressed_text(body: str) -> bytes:
    return mszip(b"xof 0303tzip0032", body.encode(), chunk=700)


def compressed_binary(body: str) -> bytes:
    return mszip(b"xof 0303bzip0032", binary_body(body), chunk=700)


# A two-bone arm: frames root -> bone (1 m up +y in the file's left-handed space), a quad
# facing -z (clockwise seen from there, as Direct3D draws front faces) skinned 100% to root
# at the bottom and 100% to bone at the top, and animation sets with every key type.
ARM_HEAD = """
template SkinWeights { <6f0d123b-bad2-4167-a0d0-80224f25fabb> STRING transformNodeName; DWORD nWeights; }
AnimTicksPerSecond { 30; }
Frame root {
  FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }
  Frame bone {
    FrameTransformMatrix { 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1;; }
  }
"""


def arm_mesh(name: str = "arm") -> str:
    return "  Mesh " + name + " {" + """
    4;
    0;0;0;, 1;0;0;, 1;2;0;, 0;2;0;;
    1;
    4;0,3,2,1;;
    MeshNormals { 1; 0;0;-1;; 1; 4;0,0,0,0;; }
    MeshTextureCoords { 4; 0;1;, 1;1;, 1;0;, 0;0;; }
    MeshMaterialList { 1; 1; 0;; Material { 1;0.5;0.25;1;; 10; 0;0;0;; 0;0;0;; } }
    XSkinMeshHeader { 1; 1; 2; }
    SkinWeights { "root"; 2; 0,1; 1.0,1.0; 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1;; }
    SkinWeights { "bone"; 2; 2,3; 1.0,1.0; 1,0,0,0, 0,1,0,0, 0,0,1,0, 0,-1,0,1;; }
  }
"""


ARM_TAIL = """}
AnimationSet raise {
  Animation {
    { bone }
    AnimationKey { 0; 2; 0;4;1,0,0,0;;, 30;4;0.7071068,0,0,0.7071068;;; }
    AnimationKey { 1; 2; 0;3;1,1,1;;, 30;3;2,1,1;;; }
    AnimationKey { 2; 2; 0;3;0,1,0;;, 30;3;0,1,0.5;;; }
  }
}
AnimationSet {
  Animation {
    { bone }
    AnimationKey { 4; 2; 0;16;1,0,0,0, 0,1,0,0, 0,0,1,0, 0,1,0,1;;, 60;16;0,1,0,0, -1,0,0,0, 0,0,1,0, 0,1,0,1;;; }
  }
}
"""

ARM = ARM_HEAD + arm_mesh() + ARM_TAIL
