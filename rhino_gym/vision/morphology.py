"""Iterative processing (section 8.3): shrink (erosion) and swell (dilation) of binary images.

One iteration looks at each pixel and its neighbours: the 4-neighbourhood (the
pixel and its edge neighbours, a plus sign) or the 8-neighbourhood (all nine
pixels of the 3 x 3 square). Shrink keeps an object pixel only when its whole
neighbourhood is object; swell makes a pixel object when any pixel of its
neighbourhood is. n iterations are n single steps (so n steps of the square
are one step of a (2n+1)-square).

Border: pixels outside the image are background, always. So shrink eats into
objects that touch the border (they may continue outside, nobody knows), and
swell never grows anything in from outside.
"""
from __future__ import annotations

import numpy as np

from rhino_gym.vision.regions import _as_binary, _check_connectivity


def _step(image: np.ndarray, connectivity: int, grow: bool) -> np.ndarray:
    """One shrink (grow=False: AND over the neighbourhood) or swell (OR) step, background outside."""
    combine = np.logical_or if grow else np.logical_and
    height, width = image.shape
    padded = np.zeros((height + 2, width + 2), dtype=bool)
    padded[1:-1, 1:-1] = image
    if connectivity == 8:
        # the square is separable: three pixels along each row, then three down each column
        across = combine(combine(padded[:, :-2], padded[:, 1:-1]), padded[:, 2:])
        return combine(combine(across[:-2], across[1:-1]), across[2:])
    out = combine(padded[1:-1, 1:-1], padded[:-2, 1:-1])
    combine(out, padded[2:, 1:-1], out=out)
    combine(out, padded[1:-1, :-2], out=out)
    return combine(out, padded[1:-1, 2:], out=out)


def _iterate(binary: np.ndarray, iterations: int, connectivity: int, grow: bool) -> np.ndarray:
    image = _as_binary(binary).copy()
    _check_connectivity(connectivity)
    if iterations < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations}")
    for _ in range(iterations):
        image = _step(image, connectivity, grow)
    return image


def shrink(binary: np.ndarray, iterations: int = 1, connectivity: int = 8) -> np.ndarray:
    """Erosion: peel `iterations` layers of pixels off every object (noise specks vanish first)."""
    return _iterate(binary, iterations, connectivity, grow=False)


def swell(binary: np.ndarray, iterations: int = 1, connectivity: int = 8) -> np.ndarray:
    """Dilation: add `iterations` layers of pixels round every object (small holes fill first)."""
    return _iterate(binary, iterations, connectivity, grow=True)


def open_(binary: np.ndarray, iterations: int = 1, connectivity: int = 8) -> np.ndarray:
    """Opening, shrink then swell: removes specks and thin bridges, keeps the size of what remains."""
    return swell(shrink(binary, iterations, connectivity), iterations, connectivity)


def close_(binary: np.ndarray, iterations: int = 1, connectivity: int = 8) -> np.ndarray:
    """Closing, swell then shrink: fills small holes and gaps, never removes an object pixel.

    The swell is done on a canvas `iterations` pixels larger all round, so an
    object touching the border is not then shrunk away from it by the
    background-outside rule; the result is cropped back to the image.
    """
    image = _as_binary(binary)
    n = int(iterations)
    if n < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations}")
    canvas = np.pad(image, n)
    closed = shrink(swell(canvas, n, connectivity), n, connectivity)
    return closed[n:n + image.shape[0], n:n + image.shape[1]]
