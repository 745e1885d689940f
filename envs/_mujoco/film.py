"""Writing rendered frames to disk: a filmstrip image or a video, chosen by the file's extension."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["VIDEO_SUFFIXES", "filmstrip", "is_video", "write_frames"]

VIDEO_SUFFIXES = (".mp4", ".gif")


def is_video(path: Path) -> bool:
    return path.suffix.lower() in VIDEO_SUFFIXES


def filmstrip(frames: list[np.ndarray], columns: int = 4) -> np.ndarray:
    """Tile equally sized RGB frames row by row (missing tiles stay white)."""
    h, w, _ = frames[0].shape
    rows = -(-len(frames) // columns)
    sheet = np.full((rows * h, columns * w, 3), 255, dtype=np.uint8)
    for i, frame in enumerate(frames):
        r, c = divmod(i, columns)
        sheet[r * h : (r + 1) * h, c * w : (c + 1) * w] = frame
    return sheet


def write_frames(path: Path, frames: list[np.ndarray], fps: int = 30) -> None:
    """``.mp4``/``.gif``: a video at ``fps`` (needs imageio, and imageio-ffmpeg for mp4); else a filmstrip image."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if is_video(path):
        import imageio.v2 as imageio

        kwargs = {"fps": fps} if path.suffix.lower() == ".mp4" else {"duration": 1000 / fps, "loop": 0}
        # imageio's stub types the frames as an (invariant) list[ArrayLike]; a list of arrays is what it takes
        imageio.mimwrite(path, frames, **kwargs)  # type: ignore[arg-type]
        return
    try:
        import imageio.v2 as imageio

        imageio.imwrite(path, filmstrip(frames))
    except ImportError:  # matplotlib is a dependency of the project
        import matplotlib.pyplot as plt

        plt.imsave(path, filmstrip(frames))
