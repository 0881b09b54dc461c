"""IMAGE reference solution: binary vision on the overhead camera, written as a student would.

numpy and the standard library only (a graded submission cannot import rhino-gym's vision
library): a threshold read off the histogram, region labeling by run-length encoding with
union-find, moments of every region, and a camera calibrated by the direct linear transform.
"""
from __future__ import annotations

import math

import numpy as np


# -- 8.1 thresholding --------------------------------------------------------------------------
def otsu_level(image: np.ndarray) -> int:
    """The grey t that best splits the histogram into a dark class (<= t) and a light one:
    the split with the largest between-class variance w0 w1 (mean0 - mean1)^2."""
    counts = np.bincount(image.ravel(), minlength=256)[:256].astype(float)
    grey = np.arange(256.0)
    w0 = np.cumsum(counts)
    s0 = np.cumsum(counts * grey)
    w1 = w0[-1] - w0
    s1 = s0[-1] - s0
    best, level = -1.0, 0
    for t in range(255):
        if w0[t] == 0 or w1[t] == 0:
            continue
        between = w0[t] * w1[t] * (s0[t] / w0[t] - s1[t] / w1[t]) ** 2
        if between > best:
            best, level = between, t
    return level


# -- 8.1 run-length encoding and region labeling ----------------------------------------------
def runs_of(binary: np.ndarray) -> list[tuple[int, int, int]]:
    """Every horizontal run of object pixels as (row, first column, last column + 1)."""
    runs = []
    for row in range(binary.shape[0]):
        padded = np.concatenate([[0], binary[row].astype(np.int8), [0]])
        changes = np.diff(padded)
        starts = np.flatnonzero(changes == 1)
        stops = np.flatnonzero(changes == -1)
        runs.extend((row, int(a), int(b)) for a, b in zip(starts, stops))
    return runs


def label(binary, connectivity=4):
    """Label the regions of a binary image: (labels, count), labels 0 for the background and
    1..count for the regions, numbered in the order their first pixel is met (raster order).

    Runs of adjacent rows belong together when they share a column (4-connected) or when
    they share a column or touch at a corner (8-connected); union-find merges them.
    """
    if connectivity not in (4, 8):
        raise ValueError("connectivity must be 4 or 8")
    binary = np.asarray(binary) != 0
    if binary.ndim != 2:
        raise ValueError("binary must be a 2D image")
    runs = runs_of(binary)
    parent = list(range(len(runs)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    reach = 1 if connectivity == 8 else 0
    previous = []  # indices of the runs of the row above
    current = []
    row_now = -1
    for index, (row, start, stop) in enumerate(runs):
        if row != row_now:
            previous = current if row == row_now + 1 else []
            current, row_now = [], row
        for other in previous:
            _, a, b = runs[other]
            if a < stop + reach and start < b + reach:  # overlap (widened by one for 8)
                i, j = root(index), root(other)
                if i != j:
                    parent[max(i, j)] = min(i, j)  # a region's root is its first run
        current.append(index)
    labels = np.zeros(binary.shape, dtype=int)
    number = {}
    for index, (row, start, stop) in enumerate(runs):
        region = number.setdefault(root(index), len(number) + 1)
        labels[row, start:stop] = region
    return labels, len(number)


# -- 8.2 moments -------------------------------------------------------------------------------
def blobs(image):
    """The dark blocks in a grey overhead picture: area (pixels), centroid (u, v) and principal
    angle (rad, from +u towards +v) of every region that does not touch the picture's border
    (the robot's base, at the bottom edge, does)."""
    image = np.clip(np.asarray(image, dtype=float), 0, 255).round().astype(np.uint8)
    binary = image <= otsu_level(image)  # blocks are darker than the table
    labels, count = label(binary, 8)
    touching = set(labels[0]) | set(labels[-1]) | set(labels[:, 0]) | set(labels[:, -1])
    v, u = np.nonzero(labels)  # row index is v, column index is u
    region = labels[v, u]
    area = np.bincount(region, minlength=count + 1).astype(float)
    found = []
    for k in range(1, count + 1):
        if k in touching:
            continue
        mine = region == k
        uk, vk = u[mine].astype(float), v[mine].astype(float)
        uc, vc = uk.mean(), vk.mean()
        mu20 = np.sum((uk - uc) ** 2)
        mu02 = np.sum((vk - vc) ** 2)
        mu11 = np.sum((uk - uc) * (vk - vc))
        found.append({"area": float(area[k]), "centroid": [float(uc), float(vc)],
                      "angle": 0.5 * math.atan2(2 * mu11, mu20 - mu02)})
    return found


# -- 8.6 calibration: the direct linear transform ----------------------------------------------
def _normaliser(points: np.ndarray) -> np.ndarray:
    """Hartley's similarity: centroid to 0, mean distance sqrt(dimension)."""
    n = points.shape[1]
    centre = points.mean(axis=0)
    scale = math.sqrt(n) / np.mean(np.linalg.norm(points - centre, axis=1))
    t = np.eye(n + 1)
    t[:n, :n] *= scale
    t[:n, n] = -scale * centre
    return t


def calibrate(pixels, points):
    """The 3 x 4 projection matrix P, [u w, v w, w] = P [x, y, z, 1], from pixels (u, v) and the
    world points (x, y, z) seen there (at least 6, not all on one plane): each pair gives two
    equations linear in P's entries, solved by the SVD."""
    uv = np.asarray(pixels, dtype=float).reshape(-1, 2)
    xyz = np.asarray(points, dtype=float).reshape(-1, 3)
    tp, tw = _normaliser(uv), _normaliser(xyz)
    a = np.hstack([uv, np.ones((len(uv), 1))]) @ tp.T
    x = np.hstack([xyz, np.ones((len(xyz), 1))]) @ tw.T
    rows = []
    for (u, v, _), point in zip(a, x):
        rows.append(np.concatenate([point, np.zeros(4), -u * point]))
        rows.append(np.concatenate([np.zeros(4), point, -v * point]))
    _, _, vt = np.linalg.svd(np.array(rows))
    p = np.linalg.inv(tp) @ vt[-1].reshape(3, 4) @ tw
    return {"P": (p / np.linalg.norm(p)).tolist()}


def to_table(model, pixels, height):
    """The table (x, y), cm, of the points at height z = `height` seen at pixels (u, v): the
    two equations (P1 - u P3) X = 0 and (P2 - v P3) X = 0 with X = (x, y, height, 1)."""
    p = np.asarray(model["P"], dtype=float)
    out = []
    for u, v in np.asarray(pixels, dtype=float).reshape(-1, 2):
        r1, r2 = p[0] - u * p[2], p[1] - v * p[2]
        a = np.array([r1[:2], r2[:2]])
        b = -np.array([r1[2] * height + r1[3], r2[2] * height + r2[3]])
        out.append(np.linalg.solve(a, b).tolist())
    return out
