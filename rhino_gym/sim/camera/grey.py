"""The frame grabber's grey: the renderers' colour pictures as the lab's camera digitised them.

Both renderers (TinyRenderer and the fast one) end with these two steps, so their pictures
are grey by the same weights and have the workcell file's number of grey levels.
"""
from __future__ import annotations

import numpy as np

GREY_WEIGHTS = (0.299, 0.587, 0.114)  # the frame grabber's grey from red, green, blue


def to_grey(rgb: np.ndarray) -> np.ndarray:
    """Grey uint8 (...) from colour bytes (..., 3 or 4; alpha ignored), rounded."""
    return np.round(np.asarray(rgb, np.float64)[..., :3] @ np.array(GREY_WEIGHTS)).astype(np.uint8)


def quantise(gray: np.ndarray, levels: int) -> np.ndarray:
    """A 0..255 grey image reduced to `levels` evenly spaced grey levels (still 0..255), as a
    digitiser with fewer bits would give; 256 levels leave it as it is."""
    if levels >= 256:
        return gray
    step = np.floor(np.asarray(gray, float) * levels / 256.0)
    return np.round(step * 255.0 / (levels - 1)).astype(np.uint8)


__all__ = ["GREY_WEIGHTS", "to_grey", "quantise"]
