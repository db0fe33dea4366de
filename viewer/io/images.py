"""Texture images through Pillow, as RGBA uint8 arrays (first row at the top)."""

from __future__ import annotations

import io

import numpy as np

MAX_TEXELS = 8192 * 8192  # refuse decompression bombs


def decode_image(data: bytes, budget=None, what: str = "image") -> np.ndarray:
    """RGBA pixels of an encoded image; ValueError when it cannot be decoded or would not fit.

    The size is read from the header first, so an image too large for the load's budget
    (``viewer.io.budget``) is refused before a pixel is decoded.
    """
    from PIL import Image

    try:
        with Image.open(io.BytesIO(data)) as img:
            if img.width * img.height > MAX_TEXELS:
                raise ValueError(f"{img.width}x{img.height} is too large")
            nbytes = img.width * img.height * 4
            if budget is not None:
                if not budget.fits(nbytes):
                    raise ValueError(f"{img.width}x{img.height} would exceed this file's memory budget")
                budget.charge(nbytes, what)
            return np.asarray(img.convert("RGBA"), dtype=np.uint8).copy()
    except ValueError:
        raise
    except Exception as e:  # Pillow's decoders raise many types on hostile data (struct.error, ...)
        raise ValueError(str(e) or type(e).__name__) from None
