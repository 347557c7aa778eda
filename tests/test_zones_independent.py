"""Zone coverage checked independently of the core: dense sampling of each move in numpy."""

from __future__ import annotations

import numpy as np

import aemrs


def sampled_cover(ep: aemrs.Episode, room: aemrs.Room, step_mm: float = 0.25) -> np.ndarray:
    """Zones overlapped (by more than the contact tolerance) by the disc at points sampled
    every ``step_mm`` along each move."""
    n, side = room.zones, room.size / room.zones
    r = aemrs.ROBOT_RADIUS - aemrs.CONTACT_TOLERANCE
    points = [ep.poses[0, :2]]
    for a, b in zip(ep.poses[:-1, :2], ep.poses[1:, :2], strict=True):
        length = float(np.hypot(*(b - a)))
        if length > 0:
            t = np.linspace(0.0, 1.0, int(length / step_mm) + 2)
            points.append(a + t[:, None] * (b - a))
    p = np.vstack(points)
    idx = np.arange(n) * side
    covered = np.zeros((n, n), dtype=bool)
    for iy in range(n):
        dy = np.maximum(0, np.maximum(idx[iy] - p[:, 1], p[:, 1] - (idx[iy] + side)))
        near = np.abs(dy) < r
        if not near.any():
            continue
        q, dyq = p[near], dy[near]
        dx = np.maximum(0, np.maximum(idx[None, :] - q[:, :1], q[:, :1] - (idx[None, :] + side)))
        covered[iy] |= ((dx**2 + dyq[:, None] ** 2) < r * r).any(axis=0)
    return covered


def test_visited_zones_match_dense_sampling():
    for n in (1, 5):
        room = aemrs.Room.bundled(n)
        rng = np.random.default_rng(n)
        actions = rng.choice(4, size=600, p=[0.7, 0.12, 0.12, 0.06])
        ep = aemrs.rollout_actions(actions, room, fitness="footprint")  # the swept disc
        exact = ep.zone_map == 1
        sampled = sampled_cover(ep, room) & (room.zone_map("footprint") == 0)
        assert not (sampled & ~exact).any(), "a sampled zone the core missed"
        # the exact sweep may add zones grazed between samples, never many
        assert (exact & ~sampled).sum() <= max(2, exact.sum() // 100)
        assert ep.visited == exact.sum() > 100
