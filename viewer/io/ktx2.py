"""KTX2 textures (KHR_texture_basisu): Basis Universal transcoded to PNG by the PyPI ``alktx2``
bindings of basisu, in a forked child (``isolated``) so a malformed stream cannot crash the viewer.

The size is read from the KTX2 header first and charged to the load's budget before transcoding.
"""

from __future__ import annotations

import struct

MAGIC = b"\xabKTX 20\xbb\r\n\x1a\n"


def is_ktx2(data: bytes) -> bool:
    return data[:12] == MAGIC


def size(data: bytes) -> tuple[int, int]:
    """(width, height) from the header; ValueError when it is too short to hold one."""
    if len(data) < 28:
        raise ValueError("truncated KTX2 header")
    width, height = struct.unpack_from("<II", data, 20)
    return width, max(height, 1)


def transcode(data: bytes, model, what: str) -> bytes:
    """The image as PNG (with alpha) or quality-100 JPEG (without: 6x faster to write and read back
    than PNG, and far below ETC1S's own loss) bytes; ModelError when the transcoder fails or crashes."""
    import alktx2  # noqa: F401  imported here, so the child inherits it instead of importing it

    from .isolated import run_isolated

    return run_isolated(_to_image, bytes(data), model=model, what=f"KTX2 transcoder ({what})")


def _to_image(data: bytes) -> bytes:
    import alktx2

    alpha = alktx2.inspect_ktx2(data).get("has_alpha", True)
    image, _ = alktx2.decode_ktx2_to_bytes(data, format="png" if alpha else "jpg", quality=100)
    return image
