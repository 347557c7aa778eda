"""The fidelity study declared and checked: its rows, its plan, the checks before it runs.

A row (:class:`Row`) is one reading, or one change from the BASE reading; each set of the
study runs every row as an ``aemrs reproduce`` call (:func:`reproduce_command`). A
:class:`StudyPlan` is everything one ``aemrs study`` call runs, checked (:func:`validate`:
every row's settings, the CMA-ES budgets and every existing run folder, per set) before
anything runs. ``aemrs.experiments.study`` runs it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aemrs.evolve.config import TrainConfig
from aemrs.evolve.options import SETTINGS, build_config
from aemrs.evolve.schema import command_line
from aemrs.experiments.ceiling_runs import PRESETS
from aemrs.experiments.readings import unseen_rooms
from aemrs.experiments.reproduce import check_runs, reading_configs
from aemrs.scoring.paper import paper_average
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import FITNESS_RULES, MODEL_OPTIONS
from aemrs.sim.rooms import ROOM_SETS, default_test_rooms
from aemrs.training import cmaes

__all__ = [
    "CEILING_EPISODES",
    "CEILING_SEEDS",
    "CMA_DIR",
    "CONFIRM_FIRST_SEED",
    "DESIGN_SEEDS",
    "PAPER_AVERAGE",
    "PAPER_EFFECT",
    "PARTS",
    "READING_ROWS",
    "VARIANT_ROWS",
    "Row",
    "StudyCallbacks",
    "StudyPlan",
    "ceiling_search",
    "check_arguments",
    "check_parts",
    "check_sets",
    "cli_flags",
    "cma_rooms",
    "reproduce_command",
    "template_config",
    "validate",
]

PAPER_AVERAGE = {c: float(paper_average(c, default_test_rooms()) or 0.0) for c in (1, 2)}
"""The paper's six-room averages: 76.5 (case 1) and 61.7 (case 2)."""
_PAPER_UNSEEN = {c: paper_average(c, unseen_rooms(default_test_rooms())) or 0.0 for c in (1, 2)}
PAPER_EFFECT = {
    "average": PAPER_AVERAGE[1] - PAPER_AVERAGE[2],
    "unseen": _PAPER_UNSEEN[1] - _PAPER_UNSEEN[2],
}
"""The paper's case 1 - case 2: +14.8 points on the six-room average, +16.7 on rooms 4-6."""


@dataclass(frozen=True, kw_only=True)
class Row:
    """One row of the study: a reading, or one change from the BASE reading."""

    slug: str
    """Its folder below the study's ``--out`` (the reading rows use ``OUT`` itself)."""
    title: str
    change: str
    fitness: str | None = None
    """The reading of a reading row; ``None``: the BASE reading."""
    ga: Mapping[str, Any] = field(default_factory=dict)
    fields: Mapping[str, Any] = field(default_factory=dict)


READING_ROWS = (
    Row(
        slug="footprint",
        title="fitness footprint",
        change="zones the swept body overlaps / zones the body can reach",
        fitness="footprint",
    ),
    Row(
        slug="centre",
        title="fitness centre",
        change="the centre's zone after each step / min(steps + 1, zones a centre can reach)",
        fitness="centre",
    ),
)
VARIANT_ROWS = (
    Row(
        slug="noise-multiplicative",
        title="noise multiplicative",
        change="a non-zero sensor reading is multiplied by (1 + u), u ~ U[-0.05, 0.05), and a "
        "zero reading stays zero (instead of u added to every reading)",
        fields={"noise_model": "multiplicative"},
    ),
    Row(
        slug="noise-additive",
        title="noise additive",
        change="u ~ U[-0.05, 0.05) of full scale is added to the non-zero readings only, a zero "
        "reading stays zero (instead of u added to every reading)",
        fields={"noise_model": "additive"},
    ),
    Row(
        slug="crossover-one-point",
        title="crossover one-point",
        change="one random cut instead of uniform crossover (each gene from either parent)",
        ga={"crossover": "one-point"},
    ),
    Row(
        slug="scheme-literal",
        title="scheme literal",
        change="elites x partners children + the rest random, elites not kept "
        "(instead of the elites kept + the children + the rest random)",
        ga={"scheme": "literal"},
    ),
    Row(
        slug="trials-3",
        title="trials 3",
        change="an individual's fitness is the mean of 3 episodes (noise streams) instead of 1",
        fields={"trials": 3},
    ),
    Row(
        slug="select-best-ever",
        title="select best-ever",
        change="hand on the best individual seen in the last schedule stage "
        "instead of the best of the last generation",
        fields={"select": "best-ever"},
    ),
    Row(
        slug="select-best-of-run",
        title="select best-of-run",
        change="hand on the best individual of all generations, each scored in its own "
        "generation's room (the paper's case-1 hand-on) instead of the best of the last "
        "generation",
        fields={"select": "best-of-run"},
    ),
    Row(
        slug="select-retest",
        title="select retest",
        change="re-test the last generation's elites on 20 episodes and hand on the best mean "
        "instead of the best of the last generation",
        fields={"select": "retest"},
    ),
    Row(
        slug="random-search",
        title="random search",
        change="population x generations genomes drawn from the GA's initial distribution, "
        "one episode each in the training room, the best handed on (instead of the GA)",
        fields={"strategy": "random"},
    ),
    Row(
        slug="contacts-slide",
        title="contacts slide",
        change="a blocked forward move goes on along the contact tangent for the rest of its "
        "length (instead of stopping dead)",
        fields={"contacts": "slide"},
    ),
    Row(
        slug="sensor-range-100",
        title="sensor range 100",
        change="sensor rays 100 mm long, the same response curve (instead of 50 mm)",
        fields={"sensor_range": 100.0},
    ),
    Row(
        slug="start-heading-random",
        title="start heading random",
        change="each episode starts at a uniformly drawn heading (instead of the room's)",
        fields={"start_heading": "random"},
    ),
    Row(
        slug="actuator-noise",
        title="actuator noise",
        change="each step's length and each turn's angle off by a uniform ±5 % draw "
        "(instead of exact 55 mm and 30°)",
        fields={"actuator_noise": 0.05},
    ),
)
_VARIED_GA = {"crossover", "scheme"}
_VARIED_FIELDS = {"noise_model", "trials", "select", "fitness", "strategy", *MODEL_OPTIONS}
_ALLOWED_FIELDS = {"steps", "test_trials"}

PARTS = (*(r.slug for r in VARIANT_ROWS), "cmaes", "ceiling", "confirmation")
"""What ``--rows`` picks from (default all): the variant rows, the CMA-ES generalist, the
ceiling and the confirmation; the two reading rows always run (they choose the base)."""
DESIGN_SEEDS = range(20)
"""Seeds some design or choice used: the paper set's layouts (case 2, seeds 0-9) and their
held-out check (seeds 10-19; scripts/paper_rooms.py, docs/rooms.md)."""
CONFIRM_FIRST_SEED = 100
"""The confirmation's first seed: its seeds are fresh (no row, design or choice used them)."""

CMA_DIR = "cmaes-rooms-1-3"
"""The CMA-ES generalists' folder in a set's runs (``CMA_DIR/<reading>/s<seed>``): trained on
case 1's rooms, so not the folder of the earlier generalists trained on the test rooms."""

CEILING_EPISODES = 72_000
"""The study's ceiling budget per specialist (``aemrs ceiling``'s default)."""
CEILING_SEEDS = 2
"""The study's ceiling seeds per room (``aemrs ceiling`` defaults to 3)."""


StudyCallbacks = Callable[[str, str, int, int], Sequence[Any]]
"""``(row slug, reading, case, seed) -> observers`` of one training run (the slug is
``SET/row``)."""


@dataclass(frozen=True, kw_only=True)
class StudyPlan:
    """Everything a study call runs, checked before anything runs."""

    sets: tuple[str, ...]
    seeds: int
    confirm_seeds: int
    confirm_first: int
    parts: tuple[str, ...]
    """What runs besides the two reading rows (``PARTS``, in their order)."""
    out: Path
    doc: Path
    figure: Path
    ga: dict[str, Any]
    generations: int | None
    fields: dict[str, Any]
    cma_episodes: int
    cma_popsize: int
    cma_sigma0: float
    ceiling_episodes: int
    ceiling_seeds: int
    threads: int | None
    jobs: int | None = None
    ceiling_preset: str | None = None
    """``aemrs ceiling --preset`` of the ceiling (``bounding``: its trials, restarts and
    re-test; warm-started from the base reading's GA runs); None: one trial, no restart."""

    def set_figure(self, room_set: str) -> Path:
        """The rows figure of one set: ``<figure stem>-<set>.png`` beside the figure."""
        return self.figure.with_name(f"{self.figure.stem}-{room_set}{self.figure.suffix}")

    def set_fields(self, room_set: str) -> dict[str, Any]:
        """The run fields of one set's rows."""
        return self.fields | {"room_set": room_set}

    @property
    def confirm_seed_list(self) -> list[int]:
        """The confirmation's seeds: ``confirm_first .. confirm_first + confirm_seeds - 1``."""
        return list(range(self.confirm_first, self.confirm_first + self.confirm_seeds))

    @property
    def variant_rows(self) -> tuple[Row, ...]:
        """The variant rows this call runs."""
        return tuple(r for r in VARIANT_ROWS if r.slug in self.parts)

    def manifest_path(self) -> Path:
        """The run manifest written beside the doc: ``<doc stem>-manifest.json``."""
        return self.doc.with_name(f"{self.doc.stem}-manifest.json")


def cli_flags(ga: Mapping[str, Any], generations: int | None, fields: Mapping[str, Any]) -> str:
    """The ``aemrs reproduce`` options for non-default GA / run settings (the schema's)."""
    return command_line(SETTINGS, {**ga, "generations": generations, **fields})


def template_config(**kwargs: Any) -> TrainConfig:
    """Case 1's config, seed 0, with ``kwargs`` as ``build_config`` arguments."""
    return build_config(case=1, seed=0, **kwargs)


def check_sets(sets: Sequence[str] | None) -> tuple[str, ...]:
    """The room sets to study, each once (default: all); ConfigError naming a bad one."""
    chosen = tuple(dict.fromkeys(ROOM_SETS if sets is None else sets))
    if not chosen or isinstance(sets, str):
        raise ConfigError(f"study sets: expected one or more of {', '.join(ROOM_SETS)}")
    for s in chosen:
        if s not in ROOM_SETS:
            raise ConfigError(f"study sets: expected one of {', '.join(ROOM_SETS)}, got {s!r}")
    return chosen


def check_parts(rows: Sequence[str] | None) -> tuple[str, ...]:
    """The parts ``--rows`` picks (default all ``PARTS``), in ``PARTS`` order; ConfigError."""
    if rows is None:
        return PARTS
    if isinstance(rows, str) or not rows:
        raise ConfigError(f"study rows: expected one or more of {', '.join(PARTS)}")
    for r in rows:
        if r not in PARTS:
            raise ConfigError(f"study rows: expected one of {', '.join(PARTS)}, got {r!r}")
    return tuple(p for p in PARTS if p in rows)


def _check_confirm(seeds: int, confirm_seeds: int, confirm_first: int) -> None:
    """The confirmation's seeds: none a row's (0..N-1) or a design's (``DESIGN_SEEDS``)."""
    if isinstance(confirm_first, bool) or not isinstance(confirm_first, int) or confirm_first < 0:
        raise ConfigError(f"--confirm-first-seed: expected an integer >= 0, got {confirm_first!r}")
    used = set(range(seeds)) | set(DESIGN_SEEDS)
    clash = sorted(used & set(range(confirm_first, confirm_first + confirm_seeds)))
    if clash:
        raise ConfigError(
            f"--confirm-first-seed {confirm_first}: seed {clash[0]} is a row's or a design's "
            f"seed (0-{max(used)}); the confirmation's seeds must be fresh"
        )


def check_arguments(
    seeds: int,
    confirm_seeds: int,
    ceiling_seeds: int,
    doc: Path,
    figure: Path,
    ga: Mapping,
    fields: Mapping,
    confirm_first: int = CONFIRM_FIRST_SEED,
) -> None:
    """``study``'s own arguments (see its doc), checked before anything is planned."""
    for name, value in (("--seeds", seeds), ("--confirm-seeds", confirm_seeds),
                        ("--ceiling-seeds", ceiling_seeds)):  # fmt: skip
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"{name}: expected an integer >= 1, got {value!r}")
    _check_confirm(seeds, confirm_seeds, confirm_first)
    if figure.suffix.lower() != ".png":
        raise ConfigError(f"--figure {figure}: expected a .png file name")
    manifest = doc.with_name(f"{doc.stem}-manifest.json")
    for name, path in (("--doc", doc), ("--figure", figure), ("--doc's manifest", manifest)):
        if path.is_dir():
            raise ConfigError(f"{name} {path}: is a directory, expected a file name")
    varied = sorted((set(ga) & _VARIED_GA) | (set(fields) & _VARIED_FIELDS))
    if varied:
        raise ConfigError(f"study: {varied[0]!r} is what the rows vary; it cannot be set")
    if "room_set" in fields:
        raise ConfigError("study: the room set is chosen with sets= (--set), not a field")
    other = sorted(set(fields) - _ALLOWED_FIELDS)
    if other:
        raise ConfigError(f"study: {other[0]!r} cannot be set (only steps and test trials)")


def validate(plan: StudyPlan) -> None:
    """Every row's settings, the CMA-ES budgets and every existing run directory, per set."""
    for room_set in plan.sets:
        fields = plan.set_fields(room_set)
        for fitness in FITNESS_RULES:
            for row in plan.variant_rows:
                template_config(
                    ga=plan.ga | dict(row.ga), generations=plan.generations, fitness=fitness,
                    **fields | dict(row.fields),
                )  # fmt: skip
        rooms = default_test_rooms(room_set)
        cmaes.CmaConfig(
            episodes=plan.cma_episodes, popsize=plan.cma_popsize, sigma0=plan.cma_sigma0,
            rooms=cma_rooms(template_config(**fields)), test_rooms=rooms,
        )  # fmt: skip
        cmaes.CmaConfig(episodes=plan.ceiling_episodes, rooms=rooms[:1], test_rooms=rooms[:1],
                        **ceiling_search(plan.ceiling_preset))  # fmt: skip
        check_existing(plan, room_set)


def ceiling_search(preset: str | None) -> dict[str, Any]:
    """The ceiling's search settings of ``preset`` (ConfigError: no such preset)."""
    if preset is None:
        return {}
    if preset not in PRESETS:
        raise ConfigError(f"ceiling preset: expected one of {', '.join(PRESETS)}, got {preset!r}")
    return {
        k: PRESETS[preset][k]
        for k in ("trials", "restarts", "restart_generations", "retest_episodes")
    }


def cma_rooms(template: TrainConfig) -> tuple[str, ...]:
    """The CMA-ES generalist's training rooms: case 1's (rooms 1-3), never the test rooms."""
    return template.training_rooms


def check_existing(plan: StudyPlan, room_set: str) -> None:
    """Check the run directories a study would reuse, for either BASE reading."""
    out, ga, fields = plan.out / room_set, plan.ga, plan.set_fields(room_set)

    def configs(fitness: str, seeds: Sequence[int], row_ga: Mapping, row_fields: Mapping) -> dict:
        return reading_configs(fitness, seeds, row_ga, plan.generations, row_fields)

    for fitness in FITNESS_RULES:
        check_runs(out, fitness, configs(fitness, range(plan.seeds), ga, fields))
        if "confirmation" in plan.parts:
            check_runs(out, fitness, configs(fitness, plan.confirm_seed_list, ga, fields))
        for row in plan.variant_rows:
            row_ga, row_fields = dict(ga) | dict(row.ga), dict(fields) | dict(row.fields)
            row_configs = configs(fitness, range(plan.seeds), row_ga, row_fields)
            check_runs(out / row.slug, fitness, row_configs)


def reproduce_command(out: Path, seeds: int, fitness: str, change: str, flags: str) -> str:
    """The ``aemrs reproduce`` command line that is one row (or the confirmation)."""
    parts = ["aemrs reproduce", f"--seeds {seeds}", f"--fitness {fitness}", change, flags]
    parts.append(f"--out {out}")
    return " ".join(p for p in parts if p)
