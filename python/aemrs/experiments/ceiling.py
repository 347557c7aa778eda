"""``aemrs ceiling``: what the 8-5-2 controller class reaches in each room (a lower bound).

For each given room a **specialist** is optimised with CMA-ES (:mod:`aemrs.cmaes`: population
24, sigma0 0.5, a candidate's fitness is one episode in its training room, the run stops when
the episode budget is spent) on that room alone, and optionally one **generalist** over all
the given rooms, for seeds ``0..N-1``. Each handed-on genome is then tested in every given
room (``aemrs.test_genome``: 10 trials per room, the run seed's test stream, which depends on
the room alone, so the specialist's own-room cell is exactly its run's ``table.csv``). The
**transfer matrix** has one row per training set (each room, then the generalist) and one
column per test room; a cell is the mean ± 95 % Student-t CI half-width over seeds of the
exploration %. Beside it: the paper's Table 1 values (case 1 / case 2), the best scripted
baseline (``aemrs.BASELINES``, the best per room by its mean over the seeds, each seed's
value the mean of ``test_trials`` trials, ``aemrs.test_baseline``) and an open-loop
boustrophedon (:func:`boustrophedon`, one deterministic episode).

What it is: a LOWER BOUND on the class's true ceiling in each room, what one optimiser
found with one budget; :func:`growth` shows how a specialist's own-room score grows with the
budget.

Runs are kept and reused: run ``(room, seed)`` lives in
``OUT/<set>-<n>-<key>/<settings>/s<seed>`` (``<key>``: the first 8 hex digits of the room's
content key, ``room_id``, i.e. of the SHA-256 of its canonical TOML as ``sha256sum`` prints
it, so an edited room is a new folder; a room file
gives ``<file stem>-<key>``; the generalist ``generalist-<key of the rooms>``; ``<settings>``
the budget, reading, noise, steps and test trials, e.g. ``e72000-centre-additive-all-1000steps
-10trials``), a CMA-ES run folder (``config.json`` with strategy ``cma-es``, the model
version and the rooms' content keys, which ``cmaes.run`` checks before reusing a finished
run or resuming an unfinished one). ``OUT/ceiling.md`` and
``OUT/ceiling.csv`` (``OUT/growth-<room>.md`` / ``.csv``) are written atomically.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core, runs
from aemrs.experiments.report import render
from aemrs.experiments.stats import fmt_ci, mean_ci
from aemrs.scoring.paper import paper_pct
from aemrs.scoring.table import Column, TableRow, render_table1
from aemrs.scoring.trials import test_baseline, test_genome
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL
from aemrs.sim.rooms import bundled_ref, load_room, room_id, room_label
from aemrs.training import cmaes

__all__ = [
    "CEILING_CSV",
    "CEILING_FIELDS",
    "CEILING_MD",
    "DEFAULT_BUDGETS",
    "FORWARD_MM",
    "GENERALIST",
    "Ceiling",
    "Growth",
    "MatrixRow",
    "boustrophedon",
    "ceiling",
    "growth",
    "run_dir",
]

CEILING_MD = "ceiling.md"
CEILING_CSV = "ceiling.csv"
CEILING_FIELDS = (
    "kind", "trained_on", "test_room", "test_spec", "mean_pct", "ci95_pct", "n", "values", "note",
)  # fmt: skip
"""``ceiling.csv``'s columns: ``kind`` is specialist, generalist, paper-case1, paper-case2,
best-baseline or boustrophedon; ``values`` the per-seed scores (``;``-separated)."""
GENERALIST = "generalist"
DEFAULT_BUDGETS: tuple[int, ...] = (18_000, 72_000, 288_000)
"""The budgets of ``aemrs ceiling --growth`` unless told otherwise."""
FORWARD_MM = 55.0
"""How far one forward action moves the robot (mm; ``aemrs.Episode.actions``)."""
_FORWARD, _LEFT, _RIGHT = 0, 1, 2
_QUARTER = 3
"""Turns of 30 degrees in a quarter turn."""
_LANE_STEPS = 2
"""Forward steps from one lane to the next (110 mm: two zone rows)."""


# --------------------------------------------------------------------------- boustrophedon


def boustrophedon(room: _core.Room, steps: int = 1000) -> npt.NDArray[np.int8]:
    """An open-loop lawn-mower action list of ``steps`` actions for ``room``.

    From the room's start pose (lower-left corner, facing along a wall): forward for a lane
    of ``L`` steps, a quarter turn (3 x 30 degrees) towards the room, two steps forward (the
    next lane, 110 mm over: lanes along zone boundaries, so under the ``footprint`` reading
    the 55 mm body sweeps two zone rows per lane without overlap, and under ``centre`` every
    forward step enters a new zone), a quarter turn the same way, ``L`` steps back, then the
    same with turns the other way, and so on until ``steps`` actions. ``L`` is the whole
    number of 55 mm steps from the start to the facing wall of the empty square (the robot's
    radius short of it): 48 in a 2750 mm room started at (55, 55), so a lane and its turn take
    56 actions and 1000 actions mow 17 lanes and most of an 18th (72 % of the empty room
    under ``footprint``, 89.8 % under ``centre``). The list is blind (``rollout_actions``
    replays it with no sensing): walls and obstacles inside the room stop forward moves and
    shift every later lane, which is what the reference shows.
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ConfigError(f"boustrophedon steps: expected an integer >= 1, got {steps!r}")
    x, y, heading = room.start
    size, r = room.size, _core.ROBOT_RADIUS
    c, s = math.cos(heading), math.sin(heading)

    def free(px: float, py: float, dx: float, dy: float) -> float:
        """Distance the centre can travel from (px, py) along (dx, dy) in the empty square."""
        out = math.inf
        for p, d in ((px, dx), (py, dy)):
            if d > 1e-9:
                out = min(out, (size - r - p) / d)
            elif d < -1e-9:
                out = min(out, (p - r) / -d)
        return out

    lane = max(1, int(free(x, y, c, s) // FORWARD_MM + 1e-9))
    turn = _LEFT if free(x, y, -s, c) >= free(x, y, s, -c) else _RIGHT
    actions: list[int] = []
    while len(actions) < steps:
        actions += [_FORWARD] * lane + [turn] * _QUARTER + [_FORWARD] * _LANE_STEPS
        actions += [turn] * _QUARTER
        turn = _RIGHT if turn == _LEFT else _LEFT
    return np.array(actions[:steps], dtype=np.int8)


# --------------------------------------------------------------------------- run folders


def _room_dir(spec: str) -> str:
    key = room_id(load_room(spec))[:8]  # as config.json records it, and sha256sum prints it
    ref = bundled_ref(spec)
    name = f"{ref[0]}-{ref[1]}" if ref is not None else Path(spec).stem
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name) or "room"
    return f"{safe}-{key}"


def _generalist_dir(specs: Sequence[str]) -> str:
    keys = ",".join(f"{k:016x}" for s in specs for k in seeding.room_key(load_room(s)))
    return f"{GENERALIST}-{hashlib.sha256(keys.encode()).hexdigest()[:8]}"


def _settings_dir(config: cmaes.CmaConfig) -> str:
    noise = config.noise_model if config.noise else f"{config.noise_model}-off"
    streams = f"-x{config.trials}" if config.trials > 1 else ""  # one trial: the old folder
    return (
        f"e{config.episodes}{streams}-{config.fitness}-{noise}-{config.steps}steps-"
        f"{config.test_trials}trials"
    )


def run_dir(out_dir: str | Path, config: cmaes.CmaConfig) -> Path:
    """The run directory of a ceiling run (a specialist: one training room) in ``out_dir``."""
    where = _room_dir(config.rooms[0]) if len(config.rooms) == 1 else _generalist_dir(config.rooms)
    return Path(out_dir) / where / _settings_dir(config) / f"s{config.seed}"


def _config(
    rooms: tuple[str, ...],
    seed: int,
    *,
    episodes: int,
    fitness: str,
    noise: bool,
    noise_model: str,
    steps: int,
    test_trials: int,
    trials: int = 1,
) -> cmaes.CmaConfig:
    # The run tests in its training rooms only, so its settings (and folder) do not depend
    # on the other rooms of a matrix: a specialist is reused by every matrix that holds it.
    return cmaes.CmaConfig(
        seed=seed, rooms=rooms, test_rooms=rooms, episodes=episodes, fitness=fitness,
        noise=noise, noise_model=noise_model, steps=steps, test_trials=test_trials,
        trials=trials,
    )  # fmt: skip


# --------------------------------------------------------------------------- the matrix


@dataclass(frozen=True, kw_only=True)
class MatrixRow:
    """One row of the transfer matrix: the controllers trained on ``trained`` (one per seed)."""

    label: str
    """``"Room N"`` (a specialist) or ``"generalist"``."""
    trained: tuple[str, ...]
    scores: dict[str, list[float]]
    """Test room label -> exploration % per seed, in seed order."""
    runs: tuple[cmaes.CmaRun, ...]

    @property
    def is_generalist(self) -> bool:
        """True for the row of the controller trained on every room."""
        return self.label == GENERALIST


@dataclass(frozen=True, kw_only=True)
class Ceiling:
    """The transfer matrix and its references (what :func:`ceiling` returns)."""

    specs: tuple[str, ...]
    """The rooms (specs): training rooms and test columns, in order."""
    labels: tuple[str, ...]
    seeds: tuple[int, ...]
    rows: tuple[MatrixRow, ...]
    baseline: dict[str, tuple[str, list[float]]]
    """Test room label -> (the best baseline's name, its exploration % per seed)."""
    boustrophedon: dict[str, float]
    """Test room label -> the open-loop boustrophedon's exploration %."""
    config: cmaes.CmaConfig
    """The settings of the first run (seed 0, the first room): budget, reading, noise."""
    trained: int
    """Runs optimised now (the others were reused)."""
    seconds: float
    table: str
    """The Markdown matrix (what ``aemrs ceiling`` prints)."""
    out_dir: Path | None


def _check_rooms(rooms: Sequence[str]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    specs = tuple(dict.fromkeys(rooms))
    if not specs:
        raise ConfigError("ceiling rooms: expected at least one room")
    labels = tuple(room_label(s) for s in specs)
    if len(set(labels)) != len(labels):
        dup = next(lb for lb in labels if labels.count(lb) > 1)
        raise ConfigError(f"ceiling rooms: two rooms are both labelled {dup!r}; rename one")
    for s in specs:
        load_room(s)  # a bad room fails here, before anything runs
    return specs, labels


def _check_seeds(seeds: int) -> tuple[int, ...]:
    if not isinstance(seeds, int) or isinstance(seeds, bool):
        raise ConfigError(f"ceiling seeds: expected an integer >= 1, got {seeds!r}")
    try:
        return seeding.check_seeds(seeds, name="ceiling seeds")
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def ceiling(
    rooms: Sequence[str],
    *,
    episodes: int = 72_000,
    seeds: int = 3,
    generalist: bool = False,
    fitness: str = DEFAULT_FITNESS,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    steps: int = 1000,
    test_trials: int = 10,
    trials: int = 1,
    out_dir: str | Path | None = "runs/ceiling",
    threads: int | None = None,
    log: Callable[[str], None] | None = None,
    command: str = "",
) -> Ceiling:
    """Optimise a specialist per room (and a generalist), test each everywhere, write the matrix.

    Args:
        rooms: room specs (``SET:N`` or TOML paths); the rows' training rooms and the columns.
        episodes: the CMA-ES episode budget of each run (specialist and generalist alike).
        seeds: runs per row, seeds ``0..seeds-1``.
        generalist: also optimise one controller on all ``rooms`` at once (a candidate's
            fitness: the mean of one episode per room).
        fitness: the fitness reading, in training and in the tests.
        noise: sensor noise on or off.
        noise_model: how the noise enters a reading (``aemrs.NOISE_MODELS``).
        steps: steps per episode.
        test_trials: test episodes per room and seed (and per baseline).
        trials: training episodes (noise streams) per candidate and room; a candidate's
            fitness is their mean, and each counts against ``episodes``.
        out_dir: where runs are kept and reused and ``ceiling.md`` / ``ceiling.csv`` are
            written; ``None``: nothing is kept.
        threads: worker threads (results do not depend on it).
        log: called with one line per run (``None``: quiet).
        command: the command line to quote in ``ceiling.md``.

    Raises:
        ConfigError: a bad room or setting (checked before anything runs), or a run folder
            holding a run with other settings or of another model version.

    """
    t0 = time.perf_counter()
    specs, labels = _check_rooms(rooms)
    seed_list = _check_seeds(seeds)
    kw: dict[str, Any] = {
        "episodes": episodes, "fitness": fitness, "noise": noise, "noise_model": noise_model,
        "steps": steps, "test_trials": test_trials, "trials": trials,
    }  # fmt: skip
    groups: list[tuple[str, tuple[str, ...]]] = [(room_label(s), (s,)) for s in specs]
    if generalist:
        groups.append((GENERALIST, specs))
    plan = [[_config(group, seed, **kw) for seed in seed_list] for _, group in groups]
    out = Path(out_dir) if out_dir is not None else None
    episode = plan[0][0].episode_kwargs
    counter = _Counter(total=sum(len(p) for p in plan), log=log)
    rows: list[MatrixRow] = []
    for (label, group), configs in zip(groups, plan, strict=True):
        got = tuple(counter.run(config, out, threads) for config in configs)
        scores: dict[str, list[float]] = {lb: [] for lb in labels}
        for run in got:
            tests = test_genome(
                run.genome, specs, trials=test_trials, seed=run.config.seed, threads=threads,
                **episode,
            )  # fmt: skip
            for t in tests:
                scores[t.label].append(t.mean_pct)
        rows.append(MatrixRow(label=label, trained=group, scores=scores, runs=got))
    baseline = _best_baselines(specs, seed_list, test_trials, episode)
    mower = _boustrophedons(specs, steps, fitness)
    result = Ceiling(
        specs=specs, labels=labels, seeds=seed_list, rows=tuple(rows), baseline=baseline,
        boustrophedon=mower, config=plan[0][0], trained=counter.trained,
        seconds=time.perf_counter() - t0, table="", out_dir=out,
    )  # fmt: skip
    result = dataclasses.replace(result, table=format_matrix(result))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        runs.atomic_write_text(out / CEILING_MD, ceiling_document(result, command=command))
        runs.atomic_write_text(out / CEILING_CSV, ceiling_csv(result))
    return result


def _boustrophedons(specs: Sequence[str], steps: int, fitness: str) -> dict[str, float]:
    """Room label -> exploration % of the open-loop boustrophedon in that room."""
    mower = {}
    for s in specs:
        room = load_room(s)
        mower[room_label(s)] = (
            100.0 * _core.rollout_actions(boustrophedon(room, steps), room, fitness=fitness).fitness
        )
    return mower


@dataclass(kw_only=True)
class _Counter:
    """Runs the runs in order, counting those optimised now, one log line each."""

    total: int
    log: Callable[[str], None] | None
    done: int = 0
    trained: int = 0

    def run(self, config: cmaes.CmaConfig, out: Path | None, threads: int | None) -> cmaes.CmaRun:
        t0 = time.perf_counter()
        where = None if out is None else run_dir(out, config)
        run = cmaes.run(config, out_dir=where, threads=threads)
        self.done += 1
        self.trained += run.trained
        if self.log is not None:
            what = (
                f"optimised, {config.generations} generations in {time.perf_counter() - t0:.1f} s"
                if run.trained
                else "reused"
            )
            own = ", ".join(f"{lb} {pct:.1f} %" for lb, pct in run.scores.items())
            name = room_label(config.rooms[0]) if len(config.rooms) == 1 else GENERALIST
            self.log(
                f"ceiling [{self.done}/{self.total}] {name} seed {config.seed}: {what}; "
                f"in its own room(s): {own}"
            )
        return run


def _best_baselines(
    specs: Sequence[str], seeds: Sequence[int], trials: int, episode: dict[str, Any]
) -> dict[str, tuple[str, list[float]]]:
    per: dict[str, dict[str, list[float]]] = {name: {} for name in _core.BASELINES}
    for name in _core.BASELINES:
        for seed in seeds:
            for t in test_baseline(name, specs, trials=trials, seed=seed, **episode):
                per[name].setdefault(t.label, []).append(t.mean_pct)
    best: dict[str, tuple[str, list[float]]] = {}
    for s in specs:
        lb = room_label(s)
        name = max(_core.BASELINES, key=lambda n: float(np.mean(per[n][lb])))
        best[lb] = (name, per[name][lb])
    return best


def _paper(case: int, spec: str) -> str:
    v = paper_pct(case, spec)
    return "-" if v is None else f"{v:g}"


def format_matrix(result: Ceiling) -> str:
    """The transfer matrix in Markdown: rows trained on, columns tested in, references below.

    A specialist's own room is bold; each cell is the mean ± 95 % CI half-width over seeds.
    """
    cells: dict[str, Callable[[str, str], str]] = {}
    rows: list[TableRow] = []
    for row in result.rows:
        name = f"{GENERALIST} (all {len(row.trained)})" if row.is_generalist else row.label

        def cell(spec: str, lb: str, row: MatrixRow = row) -> str:
            text = fmt_ci(row.scores[lb])
            return f"**{text}**" if row.trained == (spec,) else text

        cells[name] = cell
        rows.append(TableRow(label=name, specs=row.trained, index=len(rows)))
    cells["paper, case 1 / case 2"] = lambda spec, lb: f"{_paper(1, spec)} / {_paper(2, spec)}"
    cells["best baseline"] = lambda spec, lb: (
        f"{fmt_ci(result.baseline[lb][1])} ({result.baseline[lb][0]})"
    )
    cells["open-loop boustrophedon"] = lambda spec, lb: f"{result.boustrophedon[lb]:.1f}"
    rows += [TableRow(label=name, specs=result.specs) for name in list(cells)[len(rows) :]]

    def column(spec: str, lb: str) -> Column:
        return Column(header=f"test in {lb}", cell=lambda r: cells[r.label](spec, lb))

    columns = [column(s, lb) for s, lb in zip(result.specs, result.labels, strict=True)]
    return render_table1(rows, columns, first="trained on")


def _settings_text(config: cmaes.CmaConfig, seeds: int, budget: str = "") -> str:
    noise = f"noise {config.noise_model}" if config.noise else "no noise"
    budget = budget or f"a budget of {config.episodes} episodes per run"
    return (
        f"CMA-ES (population {config.popsize}, sigma0 {config.sigma0}, start uniform in "
        f"±{config.init_range:g}), {budget}, seeds "
        f"0..{seeds - 1}; fitness reading {config.fitness}, {noise}, {config.steps} steps, "
        f"a candidate's fitness the mean of {config.trials} episode(s) per training room, "
        f"{config.test_trials} test trials per room and seed"
    )


def ceiling_document(result: Ceiling, *, command: str = "") -> str:
    """``ceiling.md``: what the matrix is, its settings, the matrix."""
    c = result.config
    gen = ""
    for row in result.rows:
        if row.is_generalist:
            g = row.runs[0].config
            gen = f", the generalist {g.generations} of {g.popsize} x {len(g.rooms)} rooms"
    lines = [
        "# The controller class's reach per room (`aemrs ceiling`)",
        "",
        "Each row is an 8-5-2 network optimised with CMA-ES on the room(s) it names alone (a "
        "specialist; the generalist on all of them, a candidate's fitness the mean of one "
        "episode per room), tested in every room. Each cell: exploration %, mean ± 95 % "
        "Student-t CI half-width over the seeds (each seed the mean of its test trials); a "
        "specialist's own room in bold.",
        "",
        "**This is a lower bound on the class's ceiling**: what one optimiser found with one "
        "budget, not the best controller of the class; `aemrs ceiling --growth ROOM` shows how "
        "the own-room score grows with the budget.",
        "",
        f"Settings: {_settings_text(c, len(result.seeds))}: a specialist runs {c.generations} "
        f"CMA generations of {c.popsize} candidates ({c.episodes_used} episodes){gen}.",
        "",
        result.table,
        "References: the paper's Table 1 (case 1: trained in rooms 1, 2, 3; case 2: room 1 "
        "only); the best scripted baseline per room (of "
        f"{', '.join(_core.BASELINES)}; its mean ± CI over the seeds, {c.test_trials} trials "
        "each); an open-loop boustrophedon (`aemrs.ceiling.boustrophedon`: lanes 110 mm "
        "apart along the start wall, quarter turns of 3 x 30°, blind to walls and obstacles; "
        "one noise-free episode).",
        "",
        f"Per-seed values: `{CEILING_CSV}`. {len(result.rows) * len(result.seeds)} runs "
        f"({result.trained} optimised now, the others reused; their histories record "
        f"{_history_seconds(result):.0f} s of optimisation), this command {result.seconds:.0f} "
        f"s; aemrs {_core.__version__}, model version {_core.MODEL_VERSION}.",
    ]
    if command:
        lines += ["", f"Command: `{command}`"]
    return "\n".join(lines) + "\n"


def _history_seconds(result: Ceiling) -> float:
    """The optimisation time the runs' ``history.csv`` files record (0 without run folders)."""
    return runs.history_seconds(
        run.out_dir for row in result.rows for run in row.runs if run.out_dir is not None
    )


def ceiling_csv(result: Ceiling) -> str:
    """``ceiling.csv``: one row per (matrix row or reference, test room)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CEILING_FIELDS)

    def put(kind: str, trained: str, spec: str, values: Sequence[float], note: str = "") -> None:
        mean, half = mean_ci(values) if values else (math.nan, math.nan)
        w.writerow([
            kind, trained, room_label(spec), spec, repr(mean),
            "" if math.isnan(half) else repr(half), len(values),
            ";".join(repr(float(v)) for v in values), note,
        ])  # fmt: skip

    for row in result.rows:
        kind = GENERALIST if row.is_generalist else "specialist"
        trained = ";".join(row.trained)
        for spec, lb in zip(result.specs, result.labels, strict=True):
            put(kind, trained, spec, row.scores[lb])
    for spec, lb in zip(result.specs, result.labels, strict=True):
        for case in (1, 2):
            v = paper_pct(case, spec)
            put(f"paper-case{case}", "", spec, [] if v is None else [v])
        name, values = result.baseline[lb]
        put("best-baseline", "", spec, values, name)
        put("boustrophedon", "", spec, [result.boustrophedon[lb]])
    return buf.getvalue()


# --------------------------------------------------------------------------- growth


@dataclass(frozen=True, kw_only=True)
class Growth:
    """A specialist's own-room score per budget (what :func:`growth` returns)."""

    spec: str
    budgets: tuple[int, ...]
    scores: dict[int, list[float]]
    """Budget -> own-room exploration % per seed."""
    configs: dict[int, cmaes.CmaConfig]
    trained: int
    seconds: float
    table: str
    out_dir: Path | None


def growth(
    room: str,
    *,
    budgets: Sequence[int] = DEFAULT_BUDGETS,
    seeds: int = 3,
    fitness: str = DEFAULT_FITNESS,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    steps: int = 1000,
    test_trials: int = 10,
    trials: int = 1,
    out_dir: str | Path | None = "runs/ceiling",
    threads: int | None = None,
    log: Callable[[str], None] | None = None,
    command: str = "",
) -> Growth:
    """How the specialist of ``room`` grows with the budget: its own-room score per budget.

    The runs are :func:`ceiling`'s (the same folders: a matrix's specialists are reused);
    ``OUT/growth-<room>.md`` and ``.csv`` are written atomically.
    """
    t0 = time.perf_counter()
    (spec,), (label,) = _check_rooms([room])
    seed_list = _check_seeds(seeds)
    budgets = tuple(dict.fromkeys(budgets))
    if not budgets:
        raise ConfigError("ceiling budgets: expected at least one budget")
    kw: dict[str, Any] = {
        "fitness": fitness, "noise": noise, "noise_model": noise_model, "steps": steps,
        "test_trials": test_trials, "trials": trials,
    }  # fmt: skip
    configs = {b: _config((spec,), 0, episodes=b, **kw) for b in budgets}  # checks each budget
    out = Path(out_dir) if out_dir is not None else None
    counter = _Counter(total=len(budgets) * len(seed_list), log=log)
    scores: dict[int, list[float]] = {}
    for b in budgets:
        got = [
            counter.run(_config((spec,), seed, episodes=b, **kw), out, threads)
            for seed in seed_list
        ]
        scores[b] = [run.scores[spec] for run in got]  # CmaRun.scores: test room spec -> %
    columns = [
        Column(header="generations", cell=lambda r: str(configs[int(r.label)].generations)),
        Column(header=f"{label}, own room (mean ± 95 % CI)",
               cell=lambda r: fmt_ci(scores[int(r.label)])),
        Column(header="per seed",
               cell=lambda r: ", ".join(f"{v:.1f}" for v in scores[int(r.label)])),
    ]  # fmt: skip
    rows = [TableRow(label=str(b), specs=(spec,), index=i) for i, b in enumerate(budgets)]
    table = render_table1(rows, columns, first="budget (episodes)")
    result = Growth(
        spec=spec, budgets=budgets, scores=scores, configs=configs, trained=counter.trained,
        seconds=time.perf_counter() - t0, table=table, out_dir=out,
    )  # fmt: skip
    if out is not None:
        settings = _settings_text(configs[budgets[0]], len(seed_list), "each budget below")
        _write_growth(result, out, label, settings, counter.total, command)
    return result


def _write_growth(
    result: Growth, out: Path, label: str, settings: str, total: int, command: str
) -> None:
    """``OUT/growth-<room>.md`` (templates/growth.md.j2) and ``.csv``, atomically."""
    name = f"growth-{_room_dir(result.spec)}"
    out.mkdir(parents=True, exist_ok=True)
    doc = render("growth.md.j2", {
        "label": label, "settings": settings, "table": result.table, "total": total,
        "trained": result.trained, "seconds": result.seconds, "version": _core.__version__,
        "model_version": _core.MODEL_VERSION, "command": command,
    })  # fmt: skip
    runs.atomic_write_text(out / f"{name}.md", doc)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(("room", "spec", "budget", "generations", "mean_pct", "ci95_pct", "values"))
    for b in result.budgets:
        mean, half = mean_ci(result.scores[b])
        w.writerow([label, result.spec, b, result.configs[b].generations, repr(mean),
                    "" if math.isnan(half) else repr(half),
                    ";".join(repr(v) for v in result.scores[b])])  # fmt: skip
    runs.atomic_write_text(out / f"{name}.csv", buf.getvalue())
