"""Texture images through Pillow, as RGBA uint8 arrays (first row at the top)."""

from __future__ import annotations

import io

import numpy as np

MAX_TEXELS = 8192 * 8192  # refuse decompression bombs


def decode_image(data: bytes) -> np.ndarray:
    from PIL import Image

    try:
        with Image.open(io.BytesIO(data)) as img:
            if img.width * img.height > MAX_TEXELS:
                raise ValueError(f"{img.width}x{img.height} is too large")
            return np.asarray(img.convert("RGBA"), dtype=np.uint8).copy()
    except (OSError, SyntaxError, Image.DecompressionBombError) as e:
        raise ValueError(str(e) or type(e).__name__) from None
