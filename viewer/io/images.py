"""Texture images through Pillow, as RGBA uint8 arrays (first row at the top)."""

from __future__ import annotations

import io

import numpy as np

MAX_TEXELS = 8192 * 8192  # refuse decompression bombs


def decode_image(data: bytes, budget=None, what: str = "image") -> np.ndarray:
    """RGBA pixels of an encoded image (PNG, JPEG, DDS, ... through Pillow; KTX2 / Basis through
    ``ktx2``); ValueError when it cannot be decoded or would not fit.

    The size is read from the header first, so an image too large for the load's budget
    (``viewer.io.budget``) is refused before a pixel is decoded.
    """
    from PIL import Image

    from . import ktx2

    if ktx2.is_ktx2(data):
        width, height = ktx2.size(data)
        if width * height > MAX_TEXELS or (budget is not None and not budget.fits(width * height * 8)):
            raise ValueError(f"KTX2 {width}x{height} would exceed this file's memory budget")
        model = budget.model if budget is not None else "image"
        try:
            data = ktx2.transcode(data, model, what)
        except Exception as e:  # ModelError from the child: a texture problem is a warning
            raise ValueError(getattr(e, "problem", str(e))) from None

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
