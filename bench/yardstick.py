"""A plain numpy simulator of a Khepera-like robot: the yardstick of the bench scripts' ratios.

It is NOT the aemrs model and shares none of its devices (no culling, no caches, no exact
contact rules): it is what a straightforward vectorised numpy step of the same kind of
workload costs, so that "N x numpy" in the Speed table says how far the Rust core is from
the obvious Python alternative. Every step of every robot does all of its work, whatever the
robot does, so its speed does not depend on the genomes.

The workload, ``n`` robots in lock-step in one room (units mm, radians):

* the room: a 2750 mm square given as its 4 wall segments (handled as general segments), and
  10 circular obstacles of radius 50-150 mm placed at random;
* each robot: a disc of radius 27.5 mm with its own random 8-5-2 network (tanh, biases:
  57 weights), 8 IR sensors at the Khepera poses (``docs/domain.md`` §1), each casting
  3 rays (its direction and ±15°) of at most 100 mm;
* one step: cast the 24 rays of every robot against every wall and every circle (brute
  force); a sensor's activation is ``1 - nearest hit / 100``; the network maps the 8
  activations to an action by its two outputs' signs (forward 55 mm, turn 30° left, turn
  30° right, turn 180°); a forward move casts the centre against the walls offset by the
  radius (each wall's two offset copies and two end circles) and the circles grown by it,
  and stops at the first contact; the 55 mm zone (50 x 50) holding the centre is marked.

``bench(n, steps, repeat, dtype)`` returns one robot-steps/s figure per repeat (a fresh
room and population each, seeded by the repeat's index). Run:
``python bench/yardstick.py --n 200 --steps 1000 --repeat 5``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

SIDE = 2750.0
BODY = 27.5
IR_RANGE = 100.0
STRIDE = 55.0
ZONE = 55.0
ZONES_PER_SIDE = 50
OBSTACLES = 10
HIDDEN = 5
# sensor point (x forward, y left) and direction (degrees), Khepera layout, docs/domain.md §1
SENSOR_POSES = (
    (9.5, 23.0, 90.0),
    (18.0, 17.5, 45.0),
    (24.5, 5.5, 10.0),
    (24.5, -5.5, -10.0),
    (18.0, -17.5, -45.0),
    (9.5, -23.0, -90.0),
    (-23.0, -9.5, 180.0),
    (-23.0, 9.5, 180.0),
)
RAY_SPREAD = (-15.0, 0.0, 15.0)
# heading change of each action: forward, turn left, turn right, turn back
TURN = np.radians([0.0, 30.0, -30.0, 180.0])

Array = npt.NDArray[np.floating]


@dataclass(frozen=True)
class Shapes:
    """Segments ``start + s * span`` (s in [0, 1]) and circles, as arrays."""

    start: Array  # (S, 2)
    span: Array  # (S, 2)
    centre: Array  # (C, 2)
    radius: Array  # (C,)


def room(rng: np.random.Generator, dtype: npt.DTypeLike) -> Shapes:
    """The square's four walls and ``OBSTACLES`` random circles well inside it."""
    corners = np.array([[0.0, 0.0], [SIDE, 0.0], [SIDE, SIDE], [0.0, SIDE]])
    centre = rng.uniform(300.0, SIDE - 300.0, (OBSTACLES, 2))
    radius = rng.uniform(50.0, 150.0, OBSTACLES)
    return Shapes(
        start=corners.astype(dtype),
        span=(np.roll(corners, -1, axis=0) - corners).astype(dtype),
        centre=centre.astype(dtype),
        radius=radius.astype(dtype),
    )


def grown(shapes: Shapes, by: float) -> Shapes:
    """The shapes a disc of radius ``by`` touches when its centre touches these: each wall's
    two copies shifted by ``by`` along its normals, a circle of radius ``by`` at each wall
    end, and every circle's radius plus ``by``."""
    length = np.hypot(shapes.span[:, 0], shapes.span[:, 1])[:, None]
    normal = np.stack([-shapes.span[:, 1], shapes.span[:, 0]], axis=1) / length
    ends = np.concatenate([shapes.start, shapes.start + shapes.span])
    return Shapes(
        start=np.concatenate([shapes.start + by * normal, shapes.start - by * normal]),
        span=np.concatenate([shapes.span, shapes.span]),
        centre=np.concatenate([shapes.centre, ends]),
        radius=np.concatenate([shapes.radius + by, np.full(len(ends), by, shapes.radius.dtype)]),
    )


def nearest(
    px: Array,
    py: Array,
    ux: Array,
    uy: Array,
    shapes: Shapes,
    limit: float,
    *,
    moving: bool = False,
) -> Array:
    """Distance along each ray ``p + t u`` (unit ``u``, any leading shape) to the first
    segment or circle, ``limit`` when none is nearer. A ray starting inside a circle hits it
    at 0, unless ``moving`` and it points out of it (a disc may leave what it touches); with
    ``moving`` a segment a hair behind the origin still counts (1e-6 mm)."""
    px, py, ux, uy = (a[..., None] for a in (px, py, ux, uy))
    # segments: solve p + t u = a + s e with 2-D cross products
    ax, ay = shapes.start[:, 0], shapes.start[:, 1]
    ex, ey = shapes.span[:, 0], shapes.span[:, 1]
    wx, wy = ax - px, ay - py
    cross = ux * ey - uy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / cross
        s = (wx * uy - wy * ux) / cross
    back = 1e-6 if moving else 0.0
    hit = (t >= -back) & (s >= 0.0) & (s <= 1.0)
    to_wall = np.where(hit, np.maximum(t, 0.0), limit).min(axis=-1)
    # circles: |p + t u - c|^2 = r^2, the smaller root
    qx, qy = px - shapes.centre[:, 0], py - shapes.centre[:, 1]
    along = qx * ux + qy * uy
    inside = qx * qx + qy * qy - shapes.radius * shapes.radius
    disc = along * along - inside
    with np.errstate(invalid="ignore"):
        t = np.where(inside < 0.0, 0.0, -along - np.sqrt(disc))
    hit = (disc >= 0.0) & (t >= 0.0)
    if moving:
        hit &= (inside >= 0.0) | (along <= 0.0)
    to_circle = np.where(hit, t, limit).min(axis=-1)
    return np.minimum(np.minimum(to_wall, to_circle), limit)


class Flock:
    """``n`` robots with random genomes and random clear start poses in one random room."""

    def __init__(self, n: int, seed: int, dtype: npt.DTypeLike = np.float64) -> None:
        rng = np.random.default_rng(seed)
        self.walls = room(rng, dtype)
        self.reach = grown(self.walls, BODY)
        poses = np.array(SENSOR_POSES)
        self.sx = np.repeat(poses[:, 0], len(RAY_SPREAD)).astype(dtype)  # (24,)
        self.sy = np.repeat(poses[:, 1], len(RAY_SPREAD)).astype(dtype)
        self.aim = np.radians(poses[:, 2][:, None] + np.array(RAY_SPREAD)).ravel().astype(dtype)
        self.w_in = rng.normal(size=(n, HIDDEN, len(SENSOR_POSES))).astype(dtype)
        self.b_in = rng.normal(size=(n, HIDDEN)).astype(dtype)
        self.w_out = rng.normal(size=(n, 2, HIDDEN)).astype(dtype)
        self.b_out = rng.normal(size=(n, 2)).astype(dtype)
        xy = rng.uniform(100.0, SIDE - 100.0, (n, 2))
        for _ in range(1000):
            gap = np.hypot(*(xy[:, None, :] - self.walls.centre).transpose(2, 0, 1))
            blocked = (gap <= self.walls.radius + BODY + 1.0).any(axis=1)
            if not blocked.any():
                break
            xy[blocked] = rng.uniform(100.0, SIDE - 100.0, (int(blocked.sum()), 2))
        self.x, self.y = xy[:, 0].astype(dtype), xy[:, 1].astype(dtype)
        self.heading = rng.uniform(-np.pi, np.pi, n).astype(dtype)
        self.seen = np.zeros((n, ZONES_PER_SIDE * ZONES_PER_SIDE), dtype=bool)
        self.zones = np.zeros(n, dtype=np.int64)
        self.rows = np.arange(n)

    def sense(self, c: Array, s: Array) -> Array:
        """The ``(n, 8)`` activations ``1 - nearest hit / range`` of every sensor."""
        px = self.x[:, None] + c[:, None] * self.sx - s[:, None] * self.sy
        py = self.y[:, None] + s[:, None] * self.sx + c[:, None] * self.sy
        angle = self.heading[:, None] + self.aim
        hit = nearest(px, py, np.cos(angle), np.sin(angle), self.walls, IR_RANGE)
        return 1.0 - hit.reshape(len(self.x), len(SENSOR_POSES), -1).min(axis=2) / IR_RANGE

    def decide(self, activation: Array) -> npt.NDArray[np.intp]:
        """Each robot's action from its network: 0 forward, 1 left, 2 right, 3 back."""
        hidden = np.tanh(np.einsum("nhi,ni->nh", self.w_in, activation) + self.b_in)
        out = np.tanh(np.einsum("noh,nh->no", self.w_out, hidden) + self.b_out)
        return (out[:, 0] < 0).astype(np.intp) + 2 * (out[:, 1] < 0).astype(np.intp)

    def step(self) -> None:
        """Sense, decide, act and mark the centre's zone, for every robot at once."""
        c, s = np.cos(self.heading), np.sin(self.heading)
        action = self.decide(self.sense(c, s))
        travel = nearest(self.x, self.y, c, s, self.reach, STRIDE, moving=True)
        travel = np.where(action == 0, travel, 0.0)
        self.x = self.x + travel * c
        self.y = self.y + travel * s
        self.heading = np.remainder(self.heading + TURN[action] + np.pi, 2 * np.pi) - np.pi
        col = np.clip((self.x // ZONE).astype(np.intp), 0, ZONES_PER_SIDE - 1)
        row = np.clip((self.y // ZONE).astype(np.intp), 0, ZONES_PER_SIDE - 1)
        zone = row * ZONES_PER_SIDE + col
        self.zones += ~self.seen[self.rows, zone]
        self.seen[self.rows, zone] = True


def bench(n: int, steps: int, repeat: int, dtype: npt.DTypeLike = np.float64) -> list[float]:
    """Robot-steps/s of ``repeat`` runs of ``steps`` steps of a fresh ``Flock(n, seed=r)``."""
    rates = []
    for r in range(repeat):
        flock = Flock(n, seed=r, dtype=dtype)
        t = time.perf_counter()
        for _ in range(steps):
            flock.step()
        rates.append(n * steps / (time.perf_counter() - t))
    return rates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=200, help="robots")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--f32", action="store_true", help="float32 instead of float64")
    args = parser.parse_args()
    dtype = np.float32 if args.f32 else np.float64
    rates = bench(args.n, args.steps, args.repeat, dtype)
    print(
        f"numpy yardstick n={args.n} steps={args.steps} {np.dtype(dtype).name}: median "
        f"{statistics.median(rates):.0f} robot-steps/s (min {min(rates):.0f}, "
        f"max {max(rates):.0f}, {args.repeat} runs)"
    )


if __name__ == "__main__":
    main()
