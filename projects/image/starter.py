"""IMAGE starter: fill in the four functions (see README.md). numpy and the standard library
only: the grader runs your file where rhino-gym's own vision library is not available."""
import numpy as np


def label(binary, connectivity=4):
    """Label the regions of a binary image (rows of 0s and 1s, 1 = object).

    Returns (labels, count): labels the same shape as binary, 0 on the background and
    1..count on the regions; connectivity 4 (neighbours share an edge) or 8 (or a corner).
    """
    raise NotImplementedError


def blobs(image):
    """The dark blocks in a grey overhead picture (rows of 0..255).

    Returns one dict per block: {"area": pixels, "centroid": [u, v], "angle": radians}, u the
    column and v the row, the angle of the principal (long) axis from +u towards +v.
    """
    raise NotImplementedError


def calibrate(pixels, points):
    """A camera model from pixels [[u, v], ...] and the world points [[x, y, z], ...] (cm)
    seen there. Return anything made of numbers, lists and dicts: to_table gets it back."""
    raise NotImplementedError


def to_table(model, pixels, height):
    """The table (x, y), cm, of the points on the plane z = height (cm) seen at pixels."""
    raise NotImplementedError
