"""A CMA-ES reference: one generalist controller optimised on all the training rooms at once.

The fidelity study's reference row. CMA-ES (the ``cma`` package, ``pip install
'aemrs[cma]'``) searches the network's GENOME_SIZE weights directly; a candidate's fitness
is the mean over the training rooms (the bundled ones) of one episode each, and the run
stops when the episode budget (a paper run's: 200 individuals x 180 generations = 36 000
episodes, so 6 000 candidates, 250 generations of 24) is spent. All candidates of one CMA
generation are scored with one ``aemrs.evaluate`` call per room. The individual handed on
is the best candidate of the last generation (as the paper's GA hands on the best of its
last), and it is tested exactly like a trained individual (``aemrs.test_genome``, the run
seed's test seeds).

Seeding (``aemrs.sim.seeding``, no global RNG): the start point is uniform in
``[-init_range, init_range]`` from ``generator(seed, CMAES, 0)``; CMA's normal draws come
from ``generator(seed, CMAES, 1)`` (its ``randn`` option, mirrors off); generation ``g``
in training room ``r`` uses the simulator seed ``derive(seed, CMAES, 2, g, r)``, candidate
``i`` the core's stream ``(that seed, i)``.

A run directory holds ``cmaes.json`` (the settings), ``history.csv`` (one row per CMA
generation, the run files' columns), ``best.json`` (``aemrs replay`` / ``aemrs eval`` read
it), ``table.csv`` and ``table.md``. A finished directory with the same settings, model
version and rooms (each room's content key, recorded in ``cmaes.json``) is reused.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core, runs
from aemrs.evolve.cma import CmaES
from aemrs.runs.run_dir import finished_scores, room_keys
from aemrs.scoring.table import write_tables
from aemrs.scoring.trials import test_genome
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError, check_int
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, FITNESS_RULES, NOISE_MODELS
from aemrs.sim.rooms import (
    canonical_spec,
    default_test_rooms,
    load_room,
    room_label,
)

__all__ = ["CMAES_FORMAT", "SETTINGS", "CmaConfig", "CmaRun", "optimise", "run"]

CMAES_FORMAT = "aemrs-cmaes"
SETTINGS = "cmaes.json"


@dataclass(frozen=True, kw_only=True)
class CmaConfig:
    """Everything that fixes a CMA-ES reference run, its seed included."""

    seed: int = 0
    rooms: tuple[str, ...] = field(default_factory=default_test_rooms)
    """Training rooms; a candidate's fitness is the mean of one episode in each."""
    episodes: int = 36_000
    """Episode budget: ``generations = episodes // (popsize * len(rooms))``."""
    popsize: int = 24
    sigma0: float = 0.5
    init_range: float = 1.0
    steps: int = 1000
    noise: bool = True
    noise_model: str = DEFAULT_NOISE_MODEL
    fitness: str = DEFAULT_FITNESS
    test_rooms: tuple[str, ...] = field(default_factory=default_test_rooms)
    test_trials: int = 10
    trials: int = 1
    """Episodes (noise streams) per candidate and training room; its fitness is their mean."""

    def __post_init__(self) -> None:
        try:
            seeding.check_seed(self.seed)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        for name in ("rooms", "test_rooms"):
            value = getattr(self, name)
            if not isinstance(value, tuple) or not value:
                raise ConfigError(f"cma {name}: expected at least one room")
            if not all(isinstance(s, str) and s for s in value):
                raise ConfigError(f"cma {name}: expected room specs")
            object.__setattr__(self, name, tuple(canonical_spec(s) for s in value))
        check_int("cma popsize", self.popsize, 2, _core.MAX_POPULATION)
        check_int("cma steps", self.steps, 1)
        check_int("cma test_trials", self.test_trials, 1, _core.MAX_TEST_TRIALS)
        check_int("cma episodes", self.episodes, 1)
        check_int("cma trials", self.trials, 1, _core.MAX_TEST_TRIALS)
        for name in ("sigma0", "init_range"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < np.inf:
                raise ConfigError(f"cma {name}: expected a positive number, got {v!r}")
        if self.noise_model not in NOISE_MODELS:
            raise ConfigError(f"cma noise_model: expected one of {NOISE_MODELS}")
        if self.fitness not in FITNESS_RULES:
            raise ConfigError(f"cma fitness: expected one of {FITNESS_RULES}")
        if self.generations < 1:
            trials = f" x {self.trials} trials" if self.trials > 1 else ""
            raise ConfigError(
                f"cma episodes: {self.episodes} is less than one CMA generation "
                f"({self.popsize} candidates x {len(self.rooms)} rooms{trials} = "
                f"{self._per_generation} episodes)"
            )

    @property
    def _per_generation(self) -> int:
        return self.popsize * len(self.rooms) * self.trials

    @property
    def generations(self) -> int:
        """CMA generations the budget pays for."""
        return self.episodes // self._per_generation

    @property
    def episodes_used(self) -> int:
        """Episodes actually run (the budget rounded down to whole generations)."""
        return self.generations * self._per_generation

    @property
    def episode_kwargs(self) -> dict[str, Any]:
        """The episode settings as ``aemrs.evaluate`` keyword arguments."""
        return {
            "steps": self.steps,
            "noise": self.noise,
            "noise_model": self.noise_model,
            "fitness": self.fitness,
        }

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (``from_dict`` reads it back)."""
        d = dataclasses.asdict(self)
        d["rooms"] = list(self.rooms)
        d["test_rooms"] = list(self.test_rooms)
        return d

    @classmethod
    def from_dict(cls, data: object) -> CmaConfig:
        """Rebuild a config from ``to_dict`` output (bad fields raise ConfigError)."""
        if not isinstance(data, Mapping):
            raise ConfigError("cma config: expected a JSON object")
        d = dict(data)
        unknown = sorted(set(d) - {f.name for f in dataclasses.fields(cls)})
        if unknown:
            raise ConfigError(f"cma config: unknown field {unknown[0]!r}")
        for name in ("rooms", "test_rooms"):
            if name in d:
                if not isinstance(d[name], list):
                    raise ConfigError(f"cma {name}: expected a list of room specs")
                d[name] = tuple(d[name])
        try:
            return cls(**d)
        except TypeError as exc:
            raise ConfigError(f"cma config: malformed field ({exc})") from None


@dataclass(frozen=True, kw_only=True)
class CmaRun:
    """A finished (or reused) CMA-ES run: the handed-on genome and its test scores."""

    config: CmaConfig
    genome: np.ndarray
    fitness: float
    """Its training fitness (mean over the training rooms, one episode each)."""
    generation: int
    scores: dict[str, float]
    """Test room spec -> mean exploration % over the test trials (``table.csv``)."""
    out_dir: Path | None
    trained: bool
    """False when a finished run directory was reused."""


def optimise(
    config: CmaConfig,
    *,
    threads: int | None = None,
    on_generation: Callable[[dict[str, Any]], None] | None = None,
) -> tuple[np.ndarray, float, int, list[dict[str, Any]]]:
    """Run CMA-ES: (best genome of the last generation, its fitness, generation, history).

    ``history`` holds one ``runs.HISTORY_FIELDS`` row per CMA generation (``room`` names the
    training rooms; ``best_so_far`` is the best candidate fitness so far).
    """
    strategy = CmaES(popsize=config.popsize, sigma0=config.sigma0, init_range=config.init_range)
    with strategy.session():
        return _optimise(strategy, config, threads, on_generation)


def _optimise(
    strategy: CmaES,
    config: CmaConfig,
    threads: int | None,
    on_generation: Callable[[dict[str, Any]], None] | None,
) -> tuple[np.ndarray, float, int, list[dict[str, Any]]]:
    rooms = [load_room(spec) for spec in config.rooms]
    label = "Rooms " + ",".join(room_label(s).removeprefix("Room ") for s in config.rooms)
    history: list[dict[str, Any]] = []
    top = -np.inf
    best = (np.zeros(_core.GENOME_SIZE), -np.inf, -1)
    state = strategy.init(config.seed)
    for g in range(config.generations):  # CMA's own stop criteria are advisory: the budget rules
        t0 = time.perf_counter()
        candidates, state = strategy.ask(state)
        fit = np.zeros(len(candidates))
        for r, room in enumerate(rooms):
            for t in range(config.trials):  # trial 0's stream is the one-trial run's
                fit += _core.evaluate(
                    candidates,
                    room,
                    seed=seeding.derive(config.seed, seeding.CMAES, 2, g, r, *([t] if t else [])),
                    threads=threads,
                    **config.episode_kwargs,
                )
        fit /= len(rooms) * config.trials
        state = strategy.tell(state, fit)
        b = int(np.argmax(fit))
        best = (candidates[b].copy(), float(fit[b]), g)
        top = max(top, float(fit[b]))
        row = {
            "generation": g,
            "room": label,
            "best": float(fit[b]),
            "elite_mean": strategy.elite_mean(fit, np.argsort(-fit, kind="stable")),
            "mean": float(np.mean(fit)),
            "worst": float(np.min(fit)),
            "best_so_far": top,
            "seconds": time.perf_counter() - t0,
        }
        history.append(row)
        if on_generation is not None:
            on_generation(row)
    return best[0], best[1], best[2], history


def _read_settings(path: Path) -> CmaConfig:
    doc = runs.read_json(path)
    if not isinstance(doc, dict) or doc.get("format") != CMAES_FORMAT:
        raise ConfigError(f"{path}: field 'format': expected {CMAES_FORMAT!r}")
    if doc.get("model_version") != _core.MODEL_VERSION:
        raise ConfigError(
            f"{path}: field 'model_version': the run was made with model version "
            f"{doc.get('model_version')!r}, this aemrs simulates {_core.MODEL_VERSION} (other "
            "results for the same seed); use another --out or remove it"
        )
    try:
        return CmaConfig.from_dict(doc.get("config"))
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _world(config: CmaConfig) -> dict[str, dict[str, str]]:
    """Each training and test room's content key, as ``cmaes.json`` keeps it."""
    return room_keys(config.rooms, config.test_rooms)


def _check_rooms(path: Path, config: CmaConfig) -> None:
    """A finished run is reused only in the rooms it was made in (same content keys)."""
    recorded = runs.read_json(path).get("rooms")
    now = _world(config)
    if not isinstance(recorded, dict) or any(
        not isinstance(recorded.get(r), dict) or set(recorded[r]) != set(now[r]) for r in now
    ):
        raise ConfigError(
            f"{path}: field 'rooms': expected the content key of every training and test room "
            "(an older aemrs did not record them, so the run cannot be checked to be of these "
            "rooms); use another --out or remove it"
        )
    for role, name in (("train", "training"), ("test", "test")):
        for spec, key in now[role].items():
            if recorded[role][spec] != key:
                raise ConfigError(
                    f"{path}: {name} room {spec} has changed since the run was made (content "
                    f"key {recorded[role][spec]}, now {key}); restore the room, or use another "
                    "--out or remove it"
                )


def _reused(config: CmaConfig, out: Path | None) -> CmaRun | None:
    """The finished run of ``config`` in ``out``, or None (ConfigError: another run there)."""
    if out is None or not (out / SETTINGS).exists():
        return None
    if _read_settings(out / SETTINGS) != config:
        raise ConfigError(
            f"{out}: holds a CMA-ES run with other settings; use another --out or remove it"
        )
    done = finished_scores(out, test_rooms=config.test_rooms, test_trials=config.test_trials)
    if done is None:
        return None
    _check_rooms(out / SETTINGS, config)
    genome, doc = runs.load_genome(out / runs.BEST)
    return CmaRun(
        config=config,
        genome=genome,
        fitness=float(doc["fitness"]),
        generation=int(doc["generation"]),
        scores=done,
        out_dir=out,
        trained=False,
    )


def run(
    config: CmaConfig,
    *,
    out_dir: str | Path | None = None,
    threads: int | None = None,
    on_generation: Callable[[dict[str, Any]], None] | None = None,
) -> CmaRun:
    """Optimise, test and save a CMA-ES run, or reuse the finished one in ``out_dir``.

    ``cmaes.json`` records the settings, the model version and each training and test
    room's content key; a finished run is reused only when all of them match.

    Raises:
        ConfigError: ``out_dir`` holds a CMA-ES run with other settings, of another model
            version, or whose rooms have changed since (the room named).

    """
    out = Path(out_dir) if out_dir is not None else None
    reused = _reused(config, out)
    if reused is not None:
        return reused
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        runs.write_json(
            out / SETTINGS,
            {
                "format": CMAES_FORMAT,
                "version": 1,
                "aemrs_version": _core.__version__,
                "model_version": _core.MODEL_VERSION,
                "seed": config.seed,
                "rooms": _world(config),
                "config": config.to_dict(),
            },
        )
    genome, fitness, generation, history = optimise(
        config, threads=threads, on_generation=on_generation
    )
    tests = test_genome(
        genome,
        config.test_rooms,
        trials=config.test_trials,
        seed=config.seed,
        threads=threads,
        **config.episode_kwargs,
    )
    if out is not None:
        runs.write_history(out / runs.HISTORY, history)
        doc = runs.genome_document(
            genome,
            fitness=fitness,
            generation=generation,
            seed=config.seed,
            config={"optimizer": "cma-es", **config.to_dict()},
        )
        runs.write_json(out / runs.BEST, doc)
        write_tables(out, tests)
    return CmaRun(
        config=config,
        genome=np.array(genome, dtype=np.float64),
        fitness=fitness,
        generation=generation,
        scores={t.spec: t.mean_pct for t in tests},
        out_dir=out,
        trained=True,
    )
