"""A run directory as a whole: its ``config.json`` document and the checks before a run.

``config.json`` records the run's format, strategy (``ga`` or ``random``: a
``TrainConfig`` with that ``strategy``; ``cma-es``: a ``CmaConfig``), seed, aemrs version,
resolved config and its world (the model version and every room's content key,
:func:`run_world`);
:func:`check_start` and :func:`check_resume` check, touching nothing, that a run can start
in a folder or continue in the world it was made in.
"""

from __future__ import annotations

import csv
import shlex
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aemrs import _core
from aemrs.evolve.cma import CmaConfig
from aemrs.evolve.config import STRATEGIES, TrainConfig
from aemrs.runs import files
from aemrs.sim.errors import ConfigError, one_line
from aemrs.sim.rooms import load_room, room_id

__all__ = [
    "RUN_FORMAT",
    "RUN_VERSION",
    "RunConfig",
    "TestedRoom",
    "check_resume",
    "check_run",
    "check_start",
    "config_document",
    "config_from_document",
    "finished_scores",
    "is_finished",
    "read_config",
    "read_run_config",
    "room_keys",
    "run_document",
    "run_world",
    "tested_rooms",
]

RUN_FORMAT = "aemrs-run"
RUN_VERSION = 3
"""The run-folder format this aemrs writes and reads; a folder of another is refused.

3: ``config.json`` names its strategy, and CMA-ES runs have the GA runs' folder."""

_CMAES_V1 = "cmaes.json"
"""What a CMA-ES run folder held before it was a run folder (format version 1)."""

RunConfig = TrainConfig | CmaConfig
"""A run's config: a GA run's or a CMA-ES run's."""

_CONFIGS: dict[str, type[TrainConfig] | type[CmaConfig]] = {
    **dict.fromkeys(STRATEGIES, TrainConfig),
    CmaConfig.STRATEGY: CmaConfig,
}


def room_keys(
    train: Sequence[str], test: Sequence[str], rooms: Mapping[str, _core.Room] | None = None
) -> dict[str, dict[str, str]]:
    """``{"train": {spec: room_id}, "test": {...}}``: the content keys a run records.

    ``rooms`` holds the rooms already loaded (spec -> Room); any other is loaded by spec.
    """

    def key(spec: str) -> str:
        return room_id(rooms[spec] if rooms is not None and spec in rooms else load_room(spec))

    return {"train": {s: key(s) for s in train}, "test": {s: key(s) for s in test}}


def run_world(config: RunConfig, rooms: dict[str, _core.Room]) -> dict[str, Any]:
    """What ``config.json`` records of the run's world: model version and room keys."""
    return {
        "model_version": _core.MODEL_VERSION,
        "rooms": room_keys(config.training_rooms, config.test_rooms, rooms),
    }


def run_document(config: RunConfig, rooms: dict[str, _core.Room]) -> dict[str, Any]:
    """The ``config.json`` document of a run: format, versions, strategy, seed, world, config."""
    return {
        "format": RUN_FORMAT,
        "version": RUN_VERSION,
        "strategy": config.strategy,
        "aemrs_version": _core.__version__,
        "seed": config.seed,
        **run_world(config, rooms),
        "config": config.to_dict(),
    }


def config_document(config: RunConfig) -> dict[str, Any]:
    """A run's config as JSON with its strategy named (what a Ray task is handed)."""
    return {"strategy": config.strategy, "config": config.to_dict()}


def config_from_document(doc: Mapping[str, Any]) -> RunConfig:
    """The config of a :func:`config_document` (ConfigError: another strategy, bad fields)."""
    kind = _CONFIGS.get(doc.get("strategy"))  # type: ignore[arg-type]
    if kind is None:
        raise ConfigError(f"field 'strategy': expected one of {', '.join(_CONFIGS)}")
    config = kind.from_dict(doc.get("config"))
    if config.strategy != doc["strategy"]:
        raise ConfigError(
            f"field 'strategy': {doc['strategy']!r}, but the config's is {config.strategy!r}"
        )
    return config


def _read_doc(out_dir: str | Path) -> tuple[Path, dict[str, Any], RunConfig]:
    path = Path(out_dir) / files.CONFIG
    if not path.is_file():
        raise ConfigError(f"{out_dir}: not an aemrs run directory (no {files.CONFIG})")
    doc = files.read_json(path)
    if not isinstance(doc, dict) or doc.get("format") != RUN_FORMAT:
        raise ConfigError(f"{path}: field 'format': expected {RUN_FORMAT!r}")
    if doc.get("version") != RUN_VERSION:
        made_by = f"aemrs {doc.get('aemrs_version', '(unknown version)')}"
        raise ConfigError(
            f"{path}: a run folder of format version {doc.get('version')!r} ({made_by}); this "
            f"aemrs reads version {RUN_VERSION} only: re-run it (remove {Path(out_dir)} or "
            "choose another --out)"
        )
    try:
        return path, doc, config_from_document(doc)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def read_config(out_dir: str | Path) -> RunConfig:
    """Read the config saved in a run directory's ``config.json`` (either strategy's)."""
    return _read_doc(out_dir)[2]


def read_run_config(out_dir: str | Path) -> TrainConfig:
    """Read the config of a GA run's ``config.json`` (ConfigError: a CMA-ES run)."""
    config = read_config(out_dir)
    if not isinstance(config, TrainConfig):
        raise ConfigError(
            f"{Path(out_dir) / files.CONFIG}: a {config.strategy} run; expected a GA run"
        )
    return config


def check_start(config: RunConfig, out_dir: str | Path | None) -> dict[str, _core.Room]:
    """Check that a fresh run can start, touching nothing: return its rooms (spec -> Room).

    Raises:
        ConfigError: not a config, a room that cannot be loaded, or ``out_dir`` already
            holds a run.
        RoomError / OSError: a room file is invalid or unreadable.

    """
    if not isinstance(config, TrainConfig | CmaConfig):
        hint = " (None only with resume=True and the run's out_dir)" if config is None else ""
        got = type(config).__name__
        raise ConfigError(f"config: expected a TrainConfig or a CmaConfig{hint}, got {got}")
    rooms = config.load_rooms()
    if out_dir is not None:
        out = Path(out_dir)
        if out.exists() and not out.is_dir():
            raise ConfigError(f"{out}: exists and is not a directory")
        if (out / _CMAES_V1).exists():
            raise ConfigError(
                f"{out}: a CMA-ES run folder of format version 1 ({_CMAES_V1}); this aemrs "
                f"reads version {RUN_VERSION} only: re-run it (remove {out} or choose another "
                "--out)"
            )
        if (out / files.CONFIG).exists() or (out / files.CHECKPOINT).exists():
            raise ConfigError(
                f"{out}: already holds a run; resume it "
                f"(aemrs train --resume {shlex.quote(str(out))}) or choose another --out"
            )
    return rooms


_ROLES = (("train", "training"), ("test", "test"))


def check_resume(out_dir: str | Path) -> tuple[RunConfig, dict[str, _core.Room]]:
    """Check that the run in ``out_dir`` continues in its own world, touching nothing.

    The run's ``config.json`` must record the model version and every training and test
    room's content key, and they must match this aemrs and the rooms as they are now.
    A folder of another format version (:data:`RUN_VERSION`) is refused: re-run it.

    Returns:
        The saved config and its rooms (spec -> Room, as loaded and checked).

    Raises:
        ConfigError: not a run directory, a run of another format version, another model
            version, or a room that changed or can no longer be loaded (named).

    """
    path, doc, config = _read_doc(out_dir)
    made_by = f"aemrs {doc.get('aemrs_version', '(unknown version)')}"
    recorded = doc.get("rooms")
    version = doc.get("model_version")
    if "model_version" not in doc or not isinstance(recorded, dict):
        raise ConfigError(
            f"{path}: fields 'model_version' and 'rooms': expected the model version and "
            "every room's content key; without them the run cannot be checked to continue "
            "in the same world: re-run it with another --out"
        )
    if version != _core.MODEL_VERSION:
        raise ConfigError(
            f"{path}: the run was made with model version {version!r} ({made_by}); this "
            f"aemrs {_core.__version__} simulates model version {_core.MODEL_VERSION}, which "
            "gives other results for the same seed: resume it with the aemrs that made it, "
            "or start afresh with another --out"
        )
    roles = {"train": config.training_rooms, "test": config.test_rooms}
    if any(
        not isinstance(recorded.get(r), dict) or set(recorded[r]) != set(specs)
        for r, specs in roles.items()
    ):
        raise ConfigError(
            f"{path}: field 'rooms': expected the content key of every training and test "
            "room of the config"
        )
    rooms: dict[str, _core.Room] = {}
    changed = []
    for spec in dict.fromkeys((*config.training_rooms, *config.test_rooms)):
        role = " and ".join(n for r, n in _ROLES if spec in roles[r])
        what = f"{role} room {spec}"
        try:
            rooms[spec] = load_room(spec)
        except (_core.AemrsError, OSError) as exc:
            changed.append(f"{what} can no longer be loaded ({one_line(exc)})")
            continue
        now = room_id(rooms[spec])
        was = {recorded[r][spec] for r in roles if spec in roles[r]}
        if was != {now}:
            changed.append(
                f"{what} has changed since the run started (content key "
                f"{', '.join(sorted(was))}, now {now})"
            )
    if changed:
        raise ConfigError(
            f"{path}: resuming would continue in another world: {'; '.join(changed)}; "
            "restore the room or start afresh with another --out"
        )
    return config, rooms


@dataclass(frozen=True, kw_only=True)
class TestedRoom:
    """One row of a finished run's ``table.csv``: a test room and its score over the trials."""

    spec: str
    mean_pct: float
    std_pct: float
    trials: int


TestedRoom.__test__ = False  # type: ignore[attr-defined]  # not a pytest test


def tested_rooms(
    run_dir: str | Path, *, test_rooms: Sequence[str], test_trials: int
) -> tuple[TestedRoom, ...] | None:
    """The rows of a finished run's ``table.csv`` (the one parser of it), else ``None``.

    A run is finished when its ``best.json`` and ``table.csv`` exist (both are written after
    the last generation, each atomically); ``None`` means not finished.

    Raises:
        ConfigError: ``table.csv`` is malformed (named, with what is wrong), or it does not
            hold the rooms ``test_rooms`` (specs, in order) with ``test_trials`` trials each.

    """
    run = Path(run_dir)
    path = run / files.TABLE_CSV
    if not (run / files.BEST).is_file() or not path.is_file():
        return None
    try:
        with path.open(encoding="utf-8", newline="") as fh:
            rows = list(csv.DictReader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ConfigError(f"{path}: malformed ({exc})") from None
    out = tuple(_tested_room(path, i, r) for i, r in enumerate(rows, 2))
    specs, trials = [t.spec for t in out], {t.trials for t in out}
    if tuple(specs) != tuple(test_rooms) or trials != {test_trials}:
        raise ConfigError(
            f"{path}: holds rooms {', '.join(specs) or '(none)'} with trials "
            f"{sorted(trials)}; expected rooms {', '.join(test_rooms)} with {test_trials} "
            "trials each (the run's config): restore the file or remove the run"
        )
    return out


def _tested_room(path: Path, line: int, row: Mapping[str, str | None]) -> TestedRoom:
    """Line ``line`` of ``table.csv`` at ``path`` (ConfigError naming what is wrong)."""
    for name in ("spec", "trials", "mean_pct"):
        if row.get(name) is None:
            raise ConfigError(f"{path}: malformed: line {line} has no {name!r} field")
    try:
        trials, mean = int(row["trials"] or ""), float(row["mean_pct"] or "")
    except ValueError:
        raise ConfigError(
            f"{path}: malformed: line {line}: expected a number in 'trials' and 'mean_pct', "
            f"got {row['trials']!r}, {row['mean_pct']!r}"
        ) from None
    try:
        std = float(row.get("std_pct") or "nan")
    except ValueError:
        raise ConfigError(
            f"{path}: malformed: line {line}: expected a number in 'std_pct', "
            f"got {row['std_pct']!r}"
        ) from None
    return TestedRoom(spec=str(row["spec"]), mean_pct=mean, std_pct=std, trials=trials)


def finished_scores(
    run_dir: str | Path, *, test_rooms: Sequence[str], test_trials: int
) -> dict[str, float] | None:
    """Room spec -> mean exploration % of a finished run's ``table.csv``, else ``None``.

    :func:`tested_rooms`'s means (its ``None`` and errors).
    """
    got = tested_rooms(run_dir, test_rooms=test_rooms, test_trials=test_trials)
    return None if got is None else {t.spec: t.mean_pct for t in got}


def check_run(run_dir: str | Path, config: RunConfig) -> None:
    """An existing run must have ``config`` and its world (model version, rooms).

    Raises:
        ConfigError: the run has other settings, another model version, or changed rooms.

    """
    if read_config(run_dir) != config:
        raise ConfigError(
            f"{run_dir}: holds a run with other settings; use another --out or remove it"
        )
    check_resume(run_dir)  # a finished run of another world is not reused either


def is_finished(run_dir: Path, config: RunConfig) -> bool:
    """Whether ``run_dir`` holds the finished, tested run of ``config``."""
    done = finished_scores(run_dir, test_rooms=config.test_rooms, test_trials=config.test_trials)
    return done is not None
