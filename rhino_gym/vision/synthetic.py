"""Synthetic overhead pictures of blocks on a table, with the truth, for tests, benchmarks and docs.

A block is a rotated rectangle (u, v, length, width, angle) in pixel coordinates:
centre (u, v), sides `length` along its axis and `width` across, the axis at
`angle` radians from +u towards +v (the moments' convention). A pixel belongs
to a block when its centre is inside the rectangle.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


def render_blocks(shape: tuple[int, int], blocks: np.ndarray) -> np.ndarray:
    """Label image (height, width): block i (row i of `blocks`) painted i + 1, later ones on top."""
    height, width = shape
    labels = np.zeros(shape, dtype=np.int64)
    for index, (u, v, length, breadth, angle) in enumerate(np.asarray(blocks, float).reshape(-1, 5)):
        reach = np.hypot(length, breadth) / 2 + 1
        u0, u1 = max(int(np.floor(u - reach)), 0), min(int(np.ceil(u + reach)) + 1, width)
        v0, v1 = max(int(np.floor(v - reach)), 0), min(int(np.ceil(v + reach)) + 1, height)
        if u0 >= u1 or v0 >= v1:
            continue
        dv, du = np.mgrid[v0:v1, u0:u1]
        du, dv = du - u, dv - v
        along = du * np.cos(angle) + dv * np.sin(angle)
        across = -du * np.sin(angle) + dv * np.cos(angle)
        inside = (np.abs(along) <= length / 2) & (np.abs(across) <= breadth / 2)
        labels[v0:v1, u0:u1][inside] = index + 1
    return labels


def random_blocks(shape: tuple[int, int], count: int, rng: np.random.Generator,
                  size: tuple[float, float] = (6.0, 16.0), gap: float = 2.0,
                  tries: int = 10_000) -> np.ndarray:
    """Up to `count` blocks (count, 5) inside the image, none within `gap` pixels of another."""
    height, width = shape
    out: list[np.ndarray] = []
    for _ in range(tries):
        if len(out) == count:
            break
        length = rng.uniform(*size)
        breadth = rng.uniform(size[0], length)
        radius = np.hypot(length, breadth) / 2
        if 2 * radius + 2 >= min(width, height):
            continue
        u = rng.uniform(radius + 1, width - radius - 1)
        v = rng.uniform(radius + 1, height - radius - 1)
        if any(np.hypot(u - b[0], v - b[1]) < radius + np.hypot(b[2], b[3]) / 2 + gap for b in out):
            continue
        out.append(np.array([u, v, length, breadth, rng.uniform(-np.pi / 2, np.pi / 2)]))
    return np.array(out).reshape(-1, 5)


class Scene(NamedTuple):
    image: np.ndarray  # grey uint8 (height, width)
    labels: np.ndarray  # the true regions, 0 = table, block i = i + 1
    blocks: np.ndarray  # (n, 5) u, v, length, width, angle


def synthetic_scene(shape: tuple[int, int] = (120, 160), count: int = 5, seed: int = 0,
                    table: float = 215.0, block_grey: tuple[float, float] = (70.0, 120.0),
                    noise: float = 4.0, size: tuple[float, float] = (6.0, 16.0)) -> Scene:
    """A grey picture of `count` blocks on a table, with Gaussian pixel noise and a slight shading.

    The defaults look like the default workcell from above: a light table
    (grey ~215) and blocks (70..120) darker than it, so threshold with dark_objects=True.
    """
    rng = np.random.default_rng(seed)
    blocks = random_blocks(shape, count, rng, size)
    labels = render_blocks(shape, blocks)
    greys = rng.uniform(*block_grey, size=len(blocks))
    v, u = np.mgrid[0:shape[0], 0:shape[1]]
    shading = 8.0 * (u / max(shape[1] - 1, 1) - 0.5)  # light falls off a little across the table
    image = np.where(labels > 0, np.concatenate([[0.0], greys])[labels], table + shading)
    image = image + rng.normal(0.0, noise, shape)
    return Scene(np.clip(np.round(image), 0, 255).astype(np.uint8), labels, blocks)
