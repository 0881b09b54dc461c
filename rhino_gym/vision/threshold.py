"""Thresholding (section 8.1): grey image -> binary image, with the level read off the histogram.

Convention: a level t splits the grey scale into a lower class (grey <= t) and an
upper class (grey > t). Bright objects on a dark table are the upper class; dark
objects on a bright table (the default workcell: blocks darker than the table
top) are the lower class. The same level gives exactly complementary images.
"""
from __future__ import annotations

import math

import numpy as np

# Integer images with a wider grey range than this are binned like float images.
_MAX_INTEGER_BINS = 1 << 16


def threshold(image: np.ndarray, level: float, dark_objects: bool = False) -> np.ndarray:
    """The binary image of objects: grey > level (bright objects) or grey <= level (dark).

    One comparison per pixel, so any level from `histogram_threshold` (the last
    grey of the lower class) separates the two classes it was chosen from.
    """
    image = np.asarray(image)
    return image <= level if dark_objects else image > level


def histogram(image: np.ndarray, bins: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Counts per grey level and the level of each bin, from the image's minimum to its maximum.

    Integer images get one bin per grey value (so a level is an exact grey); float
    images get `bins` equal bins over [min, max] and each bin is named by its upper
    edge, so `threshold(image, level)` puts a whole bin on one side.
    """
    image = np.asarray(image)
    if image.size == 0:
        raise ValueError("histogram of an empty image")
    if image.dtype == bool:
        image = image.astype(np.uint8)
    low, high = image.min(), image.max()
    if np.issubdtype(image.dtype, np.integer) and int(high) - int(low) < _MAX_INTEGER_BINS:
        if np.issubdtype(image.dtype, np.unsignedinteger):
            counts = np.bincount(image.ravel())[int(low):]  # no shift needed: saves a pass
        else:
            counts = np.bincount(image.ravel().astype(np.int64) - int(low))
        return counts, np.arange(int(low), int(high) + 1)
    values = image.astype(np.float64).ravel()
    if not np.all(np.isfinite(values)):
        raise ValueError("histogram of an image with NaN or infinite pixels")
    low, high = float(low), float(high)
    if high == low:
        return np.array([values.size]), np.array([high])
    edges = np.linspace(low, high, bins + 1)
    index = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, bins - 1)
    return np.bincount(index, minlength=bins), edges[1:]


def otsu_level(counts: np.ndarray, levels: np.ndarray) -> float:
    """Otsu's level from a histogram: the split that maximises the between-class variance.

    For each candidate t (lower class = bins <= t) the between-class variance is
    w0 w1 (mean0 - mean1)^2; the first maximum wins.
    """
    counts = np.asarray(counts, dtype=np.float64)
    levels = np.asarray(levels, dtype=np.float64)
    if counts.size < 2:
        return levels[0].item()
    w0 = np.cumsum(counts)[:-1]
    s0 = np.cumsum(counts * levels)[:-1]
    w1 = counts.sum() - w0
    s1 = (counts * levels).sum() - s0
    with np.errstate(divide="ignore", invalid="ignore"):
        between = w0 * w1 * (s0 / w0 - s1 / w1) ** 2
    between[(w0 == 0) | (w1 == 0)] = -1.0
    return levels[int(np.argmax(between))].item()


def valley_level(counts: np.ndarray, levels: np.ndarray, smooth: int = 5) -> float:
    """The book's valley between two peaks: smooth the histogram, find two peaks, take the minimum.

    The first peak is the highest bin; the second maximises height * distance^2 from
    the first, so a tall neighbour of the first peak does not count as the second
    mode. The level is the lowest bin between them (the middle of a flat bottom).
    """
    counts = np.asarray(counts, dtype=np.float64)
    levels = np.asarray(levels)
    if counts.size < 3:
        return otsu_level(counts, levels)
    width = max(1, int(smooth))
    kernel = np.ones(width) / width
    smoothed = np.convolve(np.pad(counts, width // 2, mode="edge"), kernel, mode="valid")[:counts.size]
    index = np.arange(counts.size)
    first = int(np.argmax(smoothed))
    second = int(np.argmax(smoothed * (index - first) ** 2))
    low, high = sorted((first, second))
    if high - low < 2:
        return otsu_level(counts, levels)
    between = smoothed[low:high + 1]
    bottom = np.flatnonzero(between == between.min())
    # the middle of a flat bottom (an empty gap between the modes, say)
    valley = low + int(bottom[len(bottom) // 2])
    return levels[valley].item()


def histogram_threshold(image: np.ndarray, method: str = "otsu", smooth: int = 5) -> float:
    """The grey level that splits the image's histogram in two: "otsu" or the book's "valley".

    Returns the last grey of the lower class (see the module docstring); an image
    of one grey returns that grey, so thresholding it finds no bright object.
    """
    counts, levels = histogram(image)
    if method == "otsu":
        level = otsu_level(counts, levels)
    elif method == "valley":
        level = valley_level(counts, levels, smooth)
    else:
        raise ValueError(f"unknown threshold method {method!r}: use 'otsu' or 'valley'")
    if np.issubdtype(np.asarray(image).dtype, np.integer):
        return math.floor(level)  # an integer grey <= level iff it is <= floor(level)
    return float(level)
