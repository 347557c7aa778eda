"""``aemrs results``: a finished ``reproduce`` folder read back, and ``docs/results.md``.

:func:`load_results` computes the statistics again from the per-seed scores, with the same
functions as ``reproduce``; :func:`results_document` renders them as the README's Results;
:func:`reproduce_command` is the command line that made the folder.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aemrs import _core, runs
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.options import SETTINGS as RUN_SETTINGS
from aemrs.evolve.options import build_config
from aemrs.evolve.schema import command_line
from aemrs.experiments.report import render
from aemrs.scoring.trials import room_labels
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import DEFAULT_ROOM_SET, bundled_ref, bundled_sets
from aemrs.viz.progress import duration

if TYPE_CHECKING:
    pass
from aemrs.experiments.readings import (
    CASES,
    ReproduceResult,
    _room_keys,
    _summarise,
    _tables,
)
from aemrs.experiments.reproduce import FORMAT, SCORES, SETTINGS, _check_seeds, parse_fitness

__all__ = ["load_results", "reproduce_command", "results_document"]


def _read_scores(path: Path) -> dict[tuple[str, str, str], dict[int, float]]:
    """``reproduce.csv``: (reading, controller, room key) -> seed -> %."""
    found: dict[tuple[str, str, str], dict[int, float]] = {}
    with path.open(encoding="utf-8", newline="") as fh:
        try:
            for row in csv.DictReader(fh):
                key = (row["fitness"], row["controller"], row["room_key"])
                found.setdefault(key, {})[int(row["seed"])] = float(row["exploration_pct"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"{path}: malformed ({exc})") from None
    return found


def load_results(out_dir: str | Path) -> ReproduceResult:
    """Rebuild a finished ``reproduce`` from its folder: ``reproduce.json`` + ``reproduce.csv``.

    The statistics are computed again from the per-seed scores (nothing is read from
    ``reproduce.md``), with the same functions as ``reproduce``.

    Raises:
        ConfigError: not a reproduce folder, or its files are missing, malformed or
            incomplete (an unfinished ``reproduce``: run it again).

    """
    out = Path(out_dir)
    path = out / SETTINGS
    if not path.is_file():
        raise ConfigError(f"{out}: no {SETTINGS} (not an `aemrs reproduce` output folder)")
    doc = runs.read_json(path)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("version") != 2:
        raise ConfigError(f"{path}: expected an {FORMAT!r} version 2 file")
    try:
        seeds = _check_seeds(doc["seeds"])
        readings = parse_fitness(list(doc["fitness"]))
        configs = {
            f: {c: TrainConfig.from_dict(doc["readings"][f][f"case{c}"]) for c in (1, 2)}
            for f in readings
        }
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: malformed ({exc})") from None
    if not (out / SCORES).is_file():
        raise ConfigError(f"{out}: no {SCORES} (has `aemrs reproduce` finished?)")
    names = (*CASES, *_core.BASELINES)
    found = _read_scores(out / SCORES)
    results = {}
    for f in readings:
        specs = configs[f][1].test_rooms
        key_of = _room_keys(specs)
        labels = room_labels(specs)
        scores: dict[str, dict[str, list[float]]] = {}
        for n in names:
            scores[n] = {}
            for spec in specs:
                per_seed = found.get((f, n, key_of[spec]), {})
                if set(per_seed) != set(seeds):
                    raise ConfigError(
                        f"{out / SCORES}: no score of {n} in {labels[spec]} (content key "
                        f"{key_of[spec]}) under the {f} reading for every seed (an unfinished "
                        "reproduce, or a room that changed since? run it again)"
                    )
                scores[n][key_of[spec]] = [per_seed[s] for s in seeds]
        results[f] = _summarise(
            fitness=f,
            seeds=seeds,
            specs=specs,
            scores=scores,
            configs=configs[f],
            run_dirs={f"case{c}": [out / f / f"case{c}-s{s}" for s in seeds] for c in (1, 2)},
            trained=0,
        )
    return ReproduceResult(
        seeds=seeds,
        fitness=readings,
        readings=results,
        table=_tables(seeds, readings, results),
        out_dir=out,
    )


_NOT_REPRODUCE = ("case", "schedule", "room", "seed", "fitness", "test_rooms")
"""The settings ``aemrs reproduce`` sets itself (its cases, seeds, readings, test rooms)."""


def _values(config: TrainConfig) -> dict[str, Any]:
    """A case-1 config's settings as ``aemrs reproduce`` spells them (name -> value)."""
    ref = bundled_ref(config.schedule[0].room)
    out = {"generations": config.schedule[0].generations,
           "room_set": ref[0] if ref else DEFAULT_ROOM_SET}  # fmt: skip
    for s in RUN_SETTINGS:
        if s.target in ("ga", "field") and s.name not in _NOT_REPRODUCE:
            out[s.name] = getattr(config.ga if s.target == "ga" else config, s.name)
    return out


def reproduce_command(result: ReproduceResult) -> str:
    """The ``aemrs reproduce`` command line that makes ``result`` (``--out`` aside).

    Its run settings are the schema's (``schema.command_line``), those that differ from the
    paper's case 1 in the same room set.
    """
    first = result.readings[result.fitness[0]].configs
    seeds = result.seeds
    flags = [f"--seeds {len(seeds)}"]
    if seeds != tuple(range(seeds[0], seeds[0] + len(seeds))):
        raise ConfigError(f"seeds {seeds}: not consecutive, no single command makes them")
    if seeds[0]:
        flags.append(f"--first-seed {seeds[0]}")
    if len(result.fitness) == 1:
        flags.append(f"--fitness {result.fitness[0]}")
    config = first[1]
    values = _values(config)
    paper = build_config(case=1, seed=config.seed, fitness=config.fitness,
                         room_set=values["room_set"])  # fmt: skip
    taken = [s for s in RUN_SETTINGS if s.name not in _NOT_REPRODUCE]
    defaults = _values(paper) | {"room_set": DEFAULT_ROOM_SET}
    flags.append(command_line(taken, values, defaults))
    return " ".join(["aemrs reproduce", *(f for f in flags if f)])


def _training_seconds(result: ReproduceResult) -> float:
    return runs.history_seconds(
        d
        for reading in result.readings.values()
        for dirs in reading.run_dirs.values()
        for d in dirs
    )


def results_document(out_dir: str | Path, *, command: str | None = None) -> str:
    """``docs/results.md``: the README's Results, generated from a ``reproduce`` folder.

    Args:
        out_dir: the folder of a finished ``aemrs reproduce`` (its ``reproduce.json`` and
            ``reproduce.csv``).
        command: the command line to state as the generator (default ``aemrs results``).

    """
    result = load_results(out_dir)
    doc = runs.read_json(Path(out_dir) / SETTINGS)
    made = reproduce_command(result)
    config = result.readings[result.fitness[0]].configs[1]
    paper = build_config(case=1, seed=config.seed, fitness=config.fitness)
    return render(
        "results.md.j2",
        {
            "command": command or "aemrs results", "made": made,
            "version": doc.get("aemrs_version", "?"),
            "model": doc.get("model_version", "unrecorded"), "seeds": result.seeds,
            "readings": result.fitness, "paper": config == paper,
            "test_trials": config.test_trials, "baselines": _core.BASELINES,
            "room_sets": bundled_sets(config.test_rooms),
            "history": duration(_training_seconds(result)),
            "tables": [
                result.readings[f].table.replace("## Fitness reading", "### Fitness reading")
                for f in result.fitness
            ],
        },
    )  # fmt: skip
