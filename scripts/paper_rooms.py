"""Design and calibrate the bundled ``paper`` room set (docs/rooms.md).

The rooms follow the paper's text only: 2750 mm squares, walls as straight segments,
obstacles as circles, rooms that differ in the amount and type of obstacles, room 1 the
simplest, the start in the lower-left corner. Each room is made from a few numbers
(``DESIGNS``): circles placed by a seeded draw (``numpy.random.default_rng(seed)``, kept
clear of each other, of the walls and of the start corner) and wall segments given by hand.

    python scripts/paper_rooms.py write            # rooms/paper/room{1..6}.toml
    python scripts/paper_rooms.py calibrate --seeds 10 [--first-seed S]
    python scripts/paper_rooms.py search --rooms 3,4,5 --layouts 20

``calibrate`` runs the paper's case-2 procedure (the GA, room 1 x 180 generations, one run
per seed, under the reading and noise model given; the individuals are cached in
``runs/paper-rooms``) and tests each run's individual in the six rooms, 10 trials each,
beside the paper's case-2 column: the calibration table of docs/rooms.md. ``search`` scores
other layout seeds of a room's design against that column (it writes no room).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "rooms" / "paper"
SIZE = 2750.0
CLEAR = 80.0
"""Least gap between two circles, a circle and a wall, mm (more than a robot diameter)."""
START_CLEAR = 400.0
"""No circle within this distance of the lower-left corner (the start)."""
PAPER_CASE2 = (71.0, 65.0, 66.0, 71.0, 68.0, 29.0)
PAPER_CASE1 = (77.0, 82.5, 81.4, 75.0, 74.0, 69.0)


@dataclass(frozen=True)
class Design:
    """One room: a title, hand-placed walls, and circles drawn from a seed."""

    title: str
    about: str
    circles: int = 0
    radius: tuple[float, float] = (100.0, 100.0)
    """Circle radii are drawn uniformly in this range, mm."""
    seed: int = 0
    walls: tuple[tuple[float, float, float, float], ...] = ()
    fixed: tuple[tuple[float, float, float], ...] = field(default=())
    """Circles placed by hand (x, y, r), before the drawn ones."""


def _segment_distance(p: np.ndarray, w: tuple[float, float, float, float]) -> float:
    a, b = np.array(w[:2]), np.array(w[2:])
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def circles(d: Design) -> list[tuple[float, float, float]]:
    """The room's circles: the fixed ones, then ``d.circles`` drawn ones (rejection sampling)."""
    rng = np.random.default_rng(d.seed)
    out = list(d.fixed)
    tries = 0
    while len(out) < len(d.fixed) + d.circles:
        tries += 1
        if tries > 100_000:
            raise SystemExit(f"{d.title}: cannot place {d.circles} circles")
        r = float(rng.uniform(*d.radius))
        x, y = rng.uniform(r + CLEAR, SIZE - r - CLEAR, 2)
        p = np.array([x, y])
        if np.hypot(x, y) < START_CLEAR + r:
            continue
        if any(np.hypot(x - cx, y - cy) < r + cr + CLEAR for cx, cy, cr in out):
            continue
        if any(_segment_distance(p, w) < r + CLEAR for w in d.walls):
            continue
        out.append((round(float(x), 1), round(float(y), 1), round(r, 1)))
    return out


def toml(n: int, d: Design) -> str:
    """The room file's text."""
    lines = [f"# Room {n} of the paper set: {d.title}."]
    lines += [f"# {line}" for line in d.about.splitlines()]
    lines += [
        "# Made by scripts/paper_rooms.py (see docs/rooms.md); edit the design there.",
        "schema = 1",
        f'name = "Room {n}: {d.title}"',
        "",
    ]
    for w in d.walls:
        lines += [
            "[[walls]]",
            f"from = [{w[0]:.1f}, {w[1]:.1f}]",
            f"to = [{w[2]:.1f}, {w[3]:.1f}]",
            "",
        ]
    for x, y, r in circles(d):
        lines += ["[[obstacles]]", f"center = [{x:.1f}, {y:.1f}]", f"radius = {r:.1f}", ""]
    return "\n".join(lines).rstrip() + "\n"


DESIGNS: dict[int, Design] = {
    1: Design(
        title="open room with four pillars",
        about="The simplest: four round pillars in an open room, no inner wall.",
        circles=4,
        radius=(110.0, 160.0),
        seed=1,
    ),
    2: Design(
        title="six pillars",
        about="More obstacles of the same kind: six round pillars.",
        circles=6,
        radius=(90.0, 150.0),
        seed=2,
    ),
    3: Design(
        title="a short wall and four pillars",
        about="A second type of obstacle: one short free-standing wall, four pillars.",
        circles=4,
        radius=(90.0, 150.0),
        seed=19,
        walls=((1100.0, 1800.0, 1650.0, 1800.0),),
    ),
    4: Design(
        title="one large pillar",
        about="The fewest obstacles, and the largest: one wide round pillar.",
        circles=1,
        radius=(250.0, 350.0),
        seed=18,
    ),
    5: Design(
        title="four small pillars",
        about="Small obstacles: four thin pillars.",
        circles=4,
        radius=(40.0, 60.0),
        seed=23,
    ),
    6: Design(
        title="a long wall and pillars",
        about="The hardest: a long wall closes off the lower third of the room, where the\n"
        "robot starts, but for an opening of 160 mm at its right end; twenty-two pillars.",
        circles=22,
        radius=(60.0, 110.0),
        seed=6,
        walls=((0.0, 900.0, 2590.0, 900.0),),
    ),
}


def write() -> None:
    """Write every design into rooms/paper/."""
    OUT.mkdir(parents=True, exist_ok=True)
    for n, d in DESIGNS.items():
        (OUT / f"room{n}.toml").write_text(toml(n, d))
        print(f"wrote {OUT / f'room{n}.toml'}")


def case2_robots(seeds: range, fitness: str, noise_model: str, cache: Path) -> np.ndarray:
    """The paper's case-2 individual (room 1 x 180, the GA) of each seed, cached in ``cache``."""
    import aemrs
    from aemrs.evolve.options import build_config

    room1 = str(OUT / "room1.toml")
    genomes = []
    for s in seeds:
        path = cache / f"{fitness}-{noise_model}-s{s}.npy"
        key = cache / f"{fitness}-{noise_model}-s{s}.room1.toml"
        if path.exists() and key.exists() and key.read_text() == (OUT / "room1.toml").read_text():
            genomes.append(np.load(path))
            continue
        cfg = build_config(
            schedule=f"{room1}:180", seed=s, fitness=fitness, noise_model=noise_model,
            test_rooms=room1,
        )  # fmt: skip
        genome = aemrs.train(cfg).best_genome
        cache.mkdir(parents=True, exist_ok=True)
        np.save(path, genome)
        key.write_text((OUT / "room1.toml").read_text())
        genomes.append(genome)
    return np.array(genomes)


def scores(genomes: np.ndarray, room: str, seeds: range, fitness: str, noise_model: str) -> list:
    """Each robot's exploration % in ``room`` (10 test trials, its seed's test streams)."""
    from aemrs.scoring.trials import test_genome

    return [
        test_genome(g, [room], trials=10, seed=s, fitness=fitness, noise_model=noise_model)[
            0
        ].mean_pct
        for g, s in zip(genomes, seeds, strict=True)
    ]


def calibrate(seeds: range, fitness: str, noise_model: str, cache: Path) -> None:
    """Case 2 (room 1 x 180) for each seed, tested in the six files of rooms/paper/."""
    genomes = case2_robots(seeds, fitness, noise_model, cache)
    files = [str(OUT / f"room{n}.toml") for n in range(1, 7)]
    table = np.array([scores(genomes, f, seeds, fitness, noise_model) for f in files]).T
    for s, row in zip(seeds, table, strict=True):
        print(f"seed {s}: " + " ".join(f"{v:5.1f}" for v in row), file=sys.stderr)
    n = len(seeds)
    mean = table.mean(axis=0)
    from scipy import stats

    half = stats.t.ppf(0.975, n - 1) * table.std(axis=0, ddof=1) / np.sqrt(n)
    print(f"case 2, seeds {seeds.start}-{seeds.stop - 1}, {fitness}, {noise_model}")
    print("| room | case 2 (ours) | paper case 2 | ours - paper |")
    print("|---|---|---|---|")
    for r in range(6):
        print(f"| {r + 1} | {mean[r]:.1f} ± {half[r]:.1f} | {PAPER_CASE2[r]:.0f} | "
              f"{mean[r] - PAPER_CASE2[r]:+.1f} |")  # fmt: skip
    print(f"| average | {mean.mean():.1f} | {np.mean(PAPER_CASE2):.1f} | |")


def search(rooms: list[int], layouts: int, seeds: range, fitness: str, noise_model: str,
           cache: Path) -> None:  # fmt: skip
    """For each room, the case-2 mean of each layout seed of its design (nothing written)."""
    import dataclasses
    import tempfile

    genomes = case2_robots(seeds, fitness, noise_model, cache)
    with tempfile.TemporaryDirectory() as tmp:
        for n in rooms:
            out = []
            for layout in range(layouts):
                d = dataclasses.replace(DESIGNS[n], seed=layout)
                path = Path(tmp) / f"room{n}-{layout}.toml"
                path.write_text(toml(n, d))
                m = float(np.mean(scores(genomes, str(path), seeds, fitness, noise_model)))
                out.append((abs(m - PAPER_CASE2[n - 1]), layout, m))
            for _, layout, m in sorted(out)[:5]:
                print(f"room {n}: layout seed {layout}: {m:.1f} (paper {PAPER_CASE2[n - 1]})")


def main() -> None:
    """Command line."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("write")
    for name in ("calibrate", "search"):
        c = sub.add_parser(name)
        c.add_argument("--seeds", type=int, default=10)
        c.add_argument("--first-seed", type=int, default=0)
        c.add_argument("--fitness", default="centre")
        c.add_argument("--noise-model", default="additive-all")
        c.add_argument("--cache", type=Path, default=ROOT / "runs" / "paper-rooms")
        if name == "search":
            c.add_argument("--rooms", default="3,4,5")
            c.add_argument("--layouts", type=int, default=20)
    a = p.parse_args()
    if a.cmd == "write":
        write()
        return
    seeds = range(a.first_seed, a.first_seed + a.seeds)
    if a.cmd == "calibrate":
        calibrate(seeds, a.fitness, a.noise_model, a.cache)
    else:
        rooms = [int(r) for r in a.rooms.split(",")]
        search(rooms, a.layouts, seeds, a.fitness, a.noise_model, a.cache)


if __name__ == "__main__":
    main()
