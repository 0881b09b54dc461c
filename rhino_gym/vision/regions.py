"""Run-length encoding and region labeling (section 8.1), batched over the whole image.

Runs: an (N, 3) int array of (row, start, stop), one row per maximal horizontal
run of object pixels, `stop` exclusive (the run covers columns start..stop-1),
in raster order (by row, then by column). The per-row form keeps, for each
image row, the alternating lengths background, object, background, ... that
sum to the width (a row starts with a background run, possibly of length 0).

Labels: 0 is background; regions are numbered 1..count in raster order of their
first pixel (the first region met scanning rows top to bottom, each row left to
right, is 1). Neighbourhoods: 4-connected (edge neighbours: runs in adjacent rows
join when they share a column) or 8-connected (also corner neighbours: runs
join when they share a column or touch diagonally).
"""
from __future__ import annotations

import numpy as np


def _as_binary(binary: np.ndarray) -> np.ndarray:
    binary = np.asarray(binary)
    if binary.ndim != 2:
        raise ValueError(f"expected a 2D image, got shape {binary.shape}")
    return binary.astype(bool, copy=False)


def _columns(runs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """rows, starts, stops as contiguous arrays (a strided view is slow to search)."""
    runs = np.asarray(runs, dtype=np.int64).reshape(-1, 3)
    rows, starts, stops = np.ascontiguousarray(runs.T)
    return rows, starts, stops


def _check_connectivity(connectivity: int) -> int:
    if connectivity not in (4, 8):
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")
    return connectivity


def run_length_encode(binary: np.ndarray) -> np.ndarray:
    """The image's object runs as (row, start, stop) rows, stop exclusive, in raster order.

    A pixel that differs from its left neighbour (background outside the image)
    starts a run when it is object and ends one when it is background.
    """
    binary = _as_binary(binary)
    height, width = binary.shape
    # each row gets a background pixel at its end, so no run crosses into the next row; in
    # the flattened image every change of value is then a start or a stop, alternately
    padded = np.zeros((height, width + 1), dtype=bool)
    padded[:, :width] = binary
    flat = padded.ravel()
    changes = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    if flat.size and flat[0]:
        changes = np.concatenate([[0], changes])
    starts, stops = changes[0::2], changes[1::2]
    rows, cols = np.divmod(starts, width + 1)
    return np.stack([rows, cols, stops - rows * (width + 1)], axis=1).astype(np.int64, copy=False)


def run_length_decode(runs: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The binary image of `shape` whose object pixels are exactly the runs."""
    return paint_runs(runs, np.ones(len(runs), dtype=np.int64), shape) > 0


def paint_runs(runs: np.ndarray, values: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """An int image, 0 outside the runs and values[i] along run i (runs must not overlap).

    Only the object pixels are touched: each run's flat pixel indices are its
    first pixel plus 0, 1, ..., length - 1, all built at once with np.repeat.
    """
    height, width = shape
    rows, starts, stops = _columns(runs)
    if len(rows) and (rows.min() < 0 or rows.max() >= height or starts.min() < 0
                      or stops.max() > width or np.any(stops <= starts)):
        raise ValueError(f"runs outside a {height} x {width} image or empty")
    lengths = stops - starts
    first = rows * width + starts
    # pixel k of the concatenated runs sits at first[run] + (k - where that run begins)
    index = np.repeat(first - (np.cumsum(lengths) - lengths), lengths) + np.arange(lengths.sum())
    out = np.zeros(height * width, dtype=np.int64)
    out[index] = np.repeat(np.asarray(values, dtype=np.int64), lengths)
    return out.reshape(height, width)


def run_lengths_by_row(binary: np.ndarray) -> list[list[int]]:
    """The per-row form: for each row, alternating background/object run lengths.

    Every row's list starts with a background length (0 when the row starts on an
    object), alternates, and sums to the width; a row with no object is [width].
    """
    binary = _as_binary(binary)
    height, width = binary.shape
    runs = run_length_encode(binary)
    out: list[list[int]] = [[] for _ in range(height)]
    for row, start, stop in runs.tolist():
        lengths = out[row]
        done = sum(lengths)
        lengths += [start - done, stop - start]
    for lengths in out:
        lengths.append(width - sum(lengths))
    return out


def from_run_lengths_by_row(rows: list[list[int]], width: int) -> np.ndarray:
    """The binary image back from the per-row form (each row must sum to `width`)."""
    image = np.zeros((len(rows), width), dtype=bool)
    for r, lengths in enumerate(rows):
        if sum(lengths) != width or min(lengths, default=0) < 0:
            raise ValueError(f"row {r}: run lengths {lengths} do not sum to the width {width}")
        edges = np.cumsum([0, *lengths])
        for start, stop in zip(edges[1::2], edges[2::2]):
            image[r, start:stop] = True
    return image


def run_neighbours(runs: np.ndarray, width: int, connectivity: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Every pair (i, j) of touching runs in adjacent rows (run i one row above run j), each once.

    Runs are sorted and a row's runs are disjoint, so of a touching pair one run
    is always the *first* run of the other row that the other touches (if i were
    not the first for j, nor j the first for i, then runs i - 1 and j - 1 would
    both touch as well, and the four could not all be disjoint in their rows).
    So two binary searches on (row, column) keys, one looking up and one
    looking down, find every pair. 8-connectivity widens each run by one pixel.
    """
    _check_connectivity(connectivity)
    rows, starts, stops = _columns(runs)
    n = len(rows)
    if n == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    stride = width + 2  # keys of different rows never mix, even widened by one
    start_key = rows * stride + starts
    stop_key = rows * stride + stops
    slack = 1 if connectivity == 8 else 0

    def first_touching(offset: int) -> tuple[np.ndarray, np.ndarray]:
        """For each run, the first run of the row `offset` away that touches it, and whether any does."""
        base = (rows + offset) * stride
        first = np.searchsorted(stop_key, base + starts - slack, side="right")
        clipped = np.minimum(first, n - 1)
        return clipped, (first < n) & (start_key[clipped] < base + stops + slack)

    up, has_up = first_touching(-1)
    down, has_down = first_touching(+1)
    below = np.flatnonzero(has_up)
    above = np.flatnonzero(has_down)
    # a looked-down pair (i, first j below i) was also found looking up when i is j's first
    above = above[up[down[above]] != above]
    return np.concatenate([up[below], above]), np.concatenate([below, down[above]])


def _union_find(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each of n items, the smallest item joined to it by the edges (a[k], b[k]).

    Union-find done a round at a time over all edges: every edge whose two roots
    differ hooks the larger root onto the smaller, then every item's parent is
    replaced by its grandparent (pointer jumping) until every item points at
    its root. Roots only ever move to smaller items, so the
    root of each set is its smallest member.
    """
    parent = np.arange(n)
    while len(a):
        root_a, root_b = parent[a], parent[b]
        open_ = root_a != root_b
        a, b, root_a, root_b = a[open_], b[open_], root_a[open_], root_b[open_]
        if not len(a):
            break
        np.minimum.at(parent, np.maximum(root_a, root_b), np.minimum(root_a, root_b))
        while True:
            grand = parent[parent]
            if np.array_equal(grand, parent):
                break
            parent = grand
    return parent


def label_runs(runs: np.ndarray, width: int, connectivity: int = 4) -> tuple[np.ndarray, int]:
    """The region label (1..count) of each run, regions in raster order of their first pixel."""
    runs = np.asarray(runs, dtype=np.int64).reshape(-1, 3)
    i, j = run_neighbours(runs, width, connectivity)
    root = _union_find(len(runs), i, j)
    # a region's root is its first run in raster order, so numbering roots in run order
    # numbers regions in raster order of their first pixel
    is_root = root == np.arange(len(runs))
    number = np.cumsum(is_root)
    return number[root], int(is_root.sum())


def label_regions(binary: np.ndarray, connectivity: int = 4) -> tuple[np.ndarray, int]:
    """The labeled image (0 background, regions 1..count) and the count, by run-length encoding.

    Runs of object pixels are found row by row; runs of adjacent rows that touch
    (see the module docstring) are merged with union-find; each run is painted
    with its region's number. Regions are numbered in raster order of their first pixel.
    """
    binary = _as_binary(binary)
    _check_connectivity(connectivity)
    runs = run_length_encode(binary)
    run_labels, count = label_runs(runs, binary.shape[1], connectivity)
    return paint_runs(runs, run_labels, binary.shape), count
