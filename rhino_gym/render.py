"""Drawing helpers: the status line over a frame, and saving GIFs of a run."""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont


def draw_status(frame: np.ndarray, text: str) -> np.ndarray:
    """A copy of the frame with a dark band on top holding the status text."""
    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    font = ImageFont.load_default()
    band = 14
    draw.rectangle([0, 0, image.width, band], fill=(20, 20, 30))
    draw.text((3, 1), text[: max(1, image.width // 6)], fill=(120, 255, 120), font=font)
    return np.asarray(image).copy()


def save_gif(frames: Sequence[np.ndarray], path: str | Path, fps: int = 10) -> Path:
    """Write frames to an animated GIF (looping), creating the folder."""
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # imageio's GIF writer (pillow) takes the frame duration in milliseconds
    imageio.mimsave(path, list(frames), duration=1000.0 / fps, loop=0)
    return path
