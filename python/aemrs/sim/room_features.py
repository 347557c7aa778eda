"""What a room's layout measures: its features, its mean free path, its sealed zones.

Pure geometry over a loaded ``Room`` (its walls, the four outer ones first, and circles),
for any room, bundled or generated:

* :func:`room_features`: the features the ensemble's analysis regresses on (defined there);
* :func:`mean_free_path`: the mean length of a straight run between two boundaries, the
  difficulty measure of a design (:mod:`aemrs.sim.designs`);
* :func:`sealed_zones`: the zones where the robot fits but which it cannot reach from the
  start, the reachability rule of a generated room.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from aemrs import _core

__all__ = [
    "FEATURES",
    "TOUCH_MM",
    "free_zones",
    "mean_free_path",
    "point_segment",
    "room_features",
    "sealed_zones",
    "segment_gap",
]

FEATURES = ("walls", "wall_length_mm", "pillars", "free_area_m2", "narrowest_passage_mm")
"""The keys of :func:`room_features`, in order."""
TOUCH_MM = 1e-6
"""Two shapes closer than this touch (a wall built against another): no passage between."""
FIT_MARGIN_MM = 1.0
"""A zone is free when the robot's disc fits at its centre with this much to spare."""


def point_segment(p: npt.NDArray[np.float64], seg: npt.NDArray[np.float64]) -> np.ndarray:
    """Distances of the points ``p`` (N, 2) to the segment ``seg`` (x0, y0, x1, y1)."""
    a, b = seg[:2], seg[2:]
    d = b - a
    t = np.clip(((p - a) @ d) / float(d @ d), 0.0, 1.0)
    return np.asarray(np.hypot(*(p - (a + t[:, None] * d)).T))


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _crossing(s: np.ndarray, t: np.ndarray) -> bool:
    """Whether the segments ``s`` and ``t`` cross properly (touching ends are found apart)."""
    p, q, r, u = s[:2], s[2:], t[:2], t[2:]
    d1, d2 = _cross(r, u, p), _cross(r, u, q)
    d3, d4 = _cross(p, q, r), _cross(p, q, u)
    return d1 * d2 < 0 and d3 * d4 < 0


def segment_gap(s: np.ndarray, t: np.ndarray) -> float:
    """The least distance between the points of two segments (x0, y0, x1, y1), mm."""
    if _crossing(s, t):
        return 0.0
    ends_s, ends_t = s.reshape(2, 2), t.reshape(2, 2)
    return float(min(point_segment(ends_s, t).min(), point_segment(ends_t, s).min()))


def _gaps(room: _core.Room) -> list[float]:
    """The gap between every two distinct shapes (outer and inner walls, circles), mm."""
    walls = np.asarray(room.walls, dtype=np.float64).reshape(-1, 4)
    circles = np.asarray(room.obstacles, dtype=np.float64).reshape(-1, 3)
    gaps = [segment_gap(walls[i], walls[j])
            for i in range(len(walls)) for j in range(i + 1, len(walls))]  # fmt: skip
    for w in walls if len(circles) else ():
        gaps += list(np.maximum(point_segment(circles[:, :2], w) - circles[:, 2], 0.0))
    if len(circles) > 1:
        centres, radii = circles[:, :2], circles[:, 2]
        dist = np.hypot(*(centres[:, None, :] - centres[None, :, :]).transpose(2, 0, 1))
        i, j = np.triu_indices(len(circles), 1)
        gaps += list(np.maximum(dist[i, j] - radii[i] - radii[j], 0.0))
    return [float(g) for g in gaps]


def room_features(room: _core.Room) -> dict[str, float]:
    """The room's layout features, keys :data:`FEATURES`.

    * ``walls``: the number of inner wall segments (a wall with an opening inside it is
      two); the outer walls are not counted.
    * ``wall_length_mm``: the inner walls' total length, mm.
    * ``pillars``: the number of circular obstacles.
    * ``free_area_m2``: the room's area minus the circles' areas, m² (walls are segments, of
      no area; overlaps of circles, which a generated room never has, are not subtracted
      twice).
    * ``narrowest_passage_mm``: the smallest Euclidean gap between two distinct shapes, of
      the inner walls, the circles and the four outer walls, among the pairs that do not
      touch (gap at least :data:`TOUCH_MM`; a wall built against another, two outer walls
      at a corner, leave no passage), mm: the gap between two segments is the least
      distance of their points (0 when they cross), between a segment and a circle the
      distance of the centre to the segment less the radius, between two circles the
      distance of the centres less both radii. Gaps under the robot's diameter count
      too (a passage it could try and not pass). An empty 2750 mm room's is 2750.
    """
    walls = np.asarray(room.walls, dtype=np.float64).reshape(-1, 4)[4:]
    circles = np.asarray(room.obstacles, dtype=np.float64).reshape(-1, 3)
    length = float(np.hypot(walls[:, 2] - walls[:, 0], walls[:, 3] - walls[:, 1]).sum())
    area = float(room.size) ** 2 - float(np.pi * (circles[:, 2] ** 2).sum())
    passages = [g for g in _gaps(room) if g >= TOUCH_MM]
    return {
        "walls": float(len(walls)),
        "wall_length_mm": length,
        "pillars": float(len(circles)),
        "free_area_m2": area / 1e6,
        "narrowest_passage_mm": min(passages) if passages else 0.0,
    }


def mean_free_path(room: _core.Room) -> float:
    """The mean length of a straight run across the room's free space, mm: pi A / P.

    ``A`` is the free area (``free_area_m2``, in mm²) and ``P`` the length of every boundary,
    the outer walls' ``4 size``, each circle's ``2 pi r``, each inner wall's both sides
    (``2 L``). By Cauchy-Crofton this is the mean length of the chords that random straight
    lines (uniform and isotropic) cut from the free space, exact for shapes that do not
    overlap: how far a robot goes straight before it meets something. The empty 2750 mm
    room's is ``pi 2750 / 4``, about 2160 mm; the shorter, the more obstacles a robot meets.
    """
    f = room_features(room)
    circles = np.asarray(room.obstacles, dtype=np.float64).reshape(-1, 3)
    boundary = 4 * float(room.size) + 2 * math.pi * float(circles[:, 2].sum())
    boundary += 2 * f["wall_length_mm"]
    return math.pi * f["free_area_m2"] * 1e6 / boundary


def free_zones(room: _core.Room) -> npt.NDArray[np.bool_]:
    """(zones, zones), row = y index: the robot's disc fits at the zone's centre.

    Fits: every wall (outer ones included) and circle is at least ``ROBOT_RADIUS +
    FIT_MARGIN_MM`` from the centre.
    """
    n, side = room.zones, float(room.size) / room.zones
    ys, xs = np.mgrid[0:n, 0:n]
    points = np.column_stack([(xs.ravel() + 0.5) * side, (ys.ravel() + 0.5) * side])
    clearance = np.full(len(points), np.inf)
    for w in np.asarray(room.walls, dtype=np.float64).reshape(-1, 4):
        clearance = np.minimum(clearance, point_segment(points, w))
    for x, y, r in np.asarray(room.obstacles, dtype=np.float64).reshape(-1, 3):
        clearance = np.minimum(clearance, np.hypot(points[:, 0] - x, points[:, 1] - y) - r)
    return (clearance >= _core.ROBOT_RADIUS + FIT_MARGIN_MM).reshape(n, n)


def sealed_zones(room: _core.Room) -> int:
    """The zones the robot fits in (:func:`free_zones`) but cannot reach from the start.

    Reached: the core's exact free set of centre positions, the start's component (what
    Z_max counts under the ``centre`` reading, ``room.zone_map("centre")`` >= 0). A zone
    counted here lies in a region that walls or pillars seal off, or one open only through
    a gap narrower than the robot. 0 for a room whose free space is connected.
    """
    reached = np.asarray(room.zone_map("centre")) >= 0
    return int(np.count_nonzero(free_zones(room) & ~reached))
