"""A frame of an episode as a plain numpy raster (no plotting library): what ``render`` shows.

:func:`render_frame` draws a room, its zone map and a path of poses into an RGB array;
``aemrs.envs.explore``'s ``ExploreEnv.render`` returns it (``render_mode="rgb_array"``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs._core import ROBOT_RADIUS, Room

__all__ = ["render_frame"]

_WHITE = (255, 255, 255)
_VISITED = (140, 185, 235)
_UNREACHABLE = (205, 205, 205)
_WALL = (20, 20, 20)
_OBSTACLE = (90, 90, 90)
_PATH = (215, 50, 40)
_ROBOT = (240, 150, 0)


def _stroke(img: npt.NDArray[np.uint8], pts: npt.NDArray[np.float64], colour: Any, w: int) -> None:
    """Paints the polyline through pixel points ``pts`` (K, 2: column, row) ``w`` px wide."""
    h, wd = img.shape[:2]
    if len(pts) == 1:
        dense = pts
    else:
        seg = np.diff(pts, axis=0)
        n = np.maximum(np.ceil(np.abs(seg).max(axis=1) * 2), 1).astype(int)
        t = np.concatenate([np.arange(k) / k for k in n])
        base = np.repeat(pts[:-1], n, axis=0)
        dense = np.concatenate([base + np.repeat(seg, n, axis=0) * t[:, None], pts[-1:]])
    half = w // 2
    for dx in range(-half, w - half):
        for dy in range(-half, w - half):
            c = np.clip(np.round(dense[:, 0]).astype(int) + dx, 0, wd - 1)
            r = np.clip(np.round(dense[:, 1]).astype(int) + dy, 0, h - 1)
            img[r, c] = colour


def render_frame(
    room: Room, zone_map: npt.ArrayLike, path: npt.ArrayLike, size: int = 400
) -> npt.NDArray[np.uint8]:
    """A (size, size, 3) RGB frame of ``room`` with a zone map and a path of poses.

    Visited zones are blue, unreachable ones grey; walls black, obstacles dark grey; the
    path ``path`` (K, 3) red and the robot at its last pose orange, its heading marked.
    """
    zmap = np.asarray(zone_map)
    poses = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    scale = size / room.size
    img = np.full((size, size, 3), _WHITE, dtype=np.uint8)
    # pixel centres in mm; row 0 is the top of the room (y = size)
    mm = (np.arange(size) + 0.5) / scale
    x, y = np.meshgrid(mm, mm[::-1])
    n = zmap.shape[0]
    ix = np.clip((x / (room.size / n)).astype(int), 0, n - 1)
    iy = np.clip((y / (room.size / n)).astype(int), 0, n - 1)
    z = zmap[iy, ix]
    img[z == 1] = _VISITED
    img[z == -1] = _UNREACHABLE
    for ox, oy, r in room.obstacles:
        img[(x - ox) ** 2 + (y - oy) ** 2 <= r * r] = _OBSTACLE

    def px(p: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return np.stack([p[:, 0] * scale, (room.size - p[:, 1]) * scale], axis=1)

    for w in room.walls:
        _stroke(img, px(w.reshape(2, 2)), _WALL, 3)
    if len(poses):
        _stroke(img, px(poses[:, :2]), _PATH, 2)
        cx, cy, heading = poses[-1]
        img[(x - cx) ** 2 + (y - cy) ** 2 <= ROBOT_RADIUS**2] = _ROBOT
        tip = np.array([[cx, cy], [cx + ROBOT_RADIUS * np.cos(heading),
                                   cy + ROBOT_RADIUS * np.sin(heading)]])  # fmt: skip
        _stroke(img, px(tip), _WALL, 2)
    return img
