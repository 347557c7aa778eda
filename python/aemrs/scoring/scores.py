"""The score table: run folders read into one tidy table, run x test room -> score.

Every analysis that needs a run's test scores or its training time reads them here, from
any run folder (a GA or a CMA-ES run's: its ``config.json`` records the run's settings under
``config`` and its test rooms' content keys under ``rooms.test``):

* :func:`read_scores` - one folder: its settings, its seconds (``history.csv``), and, when
  it has finished, one :class:`Score` per test room (from ``table.csv``: the mean and sd
  over the room's test trials, and how many there were; the trials' own scores are not
  kept in a run folder).
* :func:`score_table` - many folders: a :class:`ScoreTable`, whose ``rows`` are the tidy
  table (run x room) and whose ``seconds`` is the training time all the folders record.

Figures, statistics and documents then take these numbers, never a folder.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aemrs.runs import files
from aemrs.runs.run_dir import tested_rooms
from aemrs.scoring.trials import room_labels
from aemrs.sim.errors import ConfigError

__all__ = ["RunScores", "Score", "ScoreTable", "read_scores", "score_table"]


@dataclass(frozen=True, kw_only=True)
class Score:
    """One row of the score table: one run tested in one room (percentages)."""

    run: Path
    """The run folder, as given."""
    room: str
    """The room's content key, as the run recorded it (runs are compared by it)."""
    spec: str
    label: str
    """The room's display label among the run's test rooms (``room_labels``)."""
    mean_pct: float
    """The mean exploration % over the room's test trials: the run's score there."""
    std_pct: float
    trials: int


@dataclass(frozen=True, kw_only=True)
class RunScores:
    """One run folder's scores, training time and settings."""

    path: Path
    settings: Mapping[str, Any]
    """The run's settings as its settings file records them (its ``config``)."""
    seconds: float
    """The training time its ``history.csv`` records (0 without one)."""
    rooms: Mapping[str, str]
    """Test room spec -> its content key as recorded, in the run's order."""
    labels: Mapping[str, str]
    """Test room spec -> its display label among the run's test rooms."""
    scores: tuple[Score, ...] | None
    """One per test room, in the run's order; ``None``: the run has not finished."""

    @property
    def finished(self) -> bool:
        """Whether the run ended and was tested (``best.json`` and ``table.csv`` written)."""
        return self.scores is not None

    def by_spec(self) -> dict[str, float]:
        """Room spec -> score (ConfigError: the run has not finished)."""
        return {s.spec: s.mean_pct for s in self._finished()}

    def by_key(self) -> dict[str, float]:
        """Room content key -> score, rooms of equal content once (ConfigError: unfinished)."""
        out: dict[str, float] = {}
        for s in self._finished():
            out.setdefault(s.room, s.mean_pct)
        return out

    def _finished(self) -> tuple[Score, ...]:
        if self.scores is None:
            raise ConfigError(f"{self.path}: the run has not finished")
        return self.scores


@dataclass(frozen=True)
class ScoreTable:
    """Run folders' scores: ``rows`` is the tidy table (run x room -> score)."""

    runs: tuple[RunScores, ...]

    @property
    def rows(self) -> tuple[Score, ...]:
        """Every finished run's scores, run by run, room by room."""
        return tuple(s for r in self.runs if r.scores is not None for s in r.scores)

    @property
    def seconds(self) -> float:
        """The training time the runs' histories record, summed."""
        return sum((r.seconds for r in self.runs), 0.0)


def _settings(run: Path) -> tuple[Path, Mapping[str, Any]]:
    path = run / files.CONFIG
    if not path.is_file():
        raise ConfigError(f"{run}: no run folder (no {files.CONFIG})")
    doc = files.read_json(path)
    if not isinstance(doc, dict) or not isinstance(doc.get("config"), dict):
        raise ConfigError(f"{path}: malformed: no 'config' object")
    return path, doc


def _test_keys(path: Path, doc: Mapping[str, Any], specs: Iterable[str]) -> list[str]:
    recorded = doc.get("rooms", {}).get("test")
    recorded = recorded if isinstance(recorded, dict) else {}
    missing = [s for s in specs if not isinstance(recorded.get(s), str)]
    if missing:
        raise ConfigError(f"{path}: field 'rooms.test': no content key of room {missing[0]}")
    return [recorded[s] for s in specs]


def read_scores(run_dir: str | Path) -> RunScores:
    """A run folder's scores (``None`` before it has finished), seconds and settings.

    Raises:
        ConfigError: no settings file, or it, ``table.csv`` or ``history.csv`` is malformed
            or disagrees with the settings (the file named).

    """
    run = Path(run_dir)
    path, doc = _settings(run)
    config = doc["config"]
    try:
        specs = [str(s) for s in config["test_rooms"]]
        trials = int(config["test_trials"])
    except (KeyError, TypeError, ValueError):
        raise ConfigError(f"{path}: malformed: no 'test_rooms' and 'test_trials'") from None
    try:
        seconds = files.history_seconds([run])
    except (KeyError, ValueError) as exc:
        raise ConfigError(f"{run / files.HISTORY}: malformed ({exc!r})") from None
    keys = dict(zip(specs, _test_keys(path, doc, specs), strict=True))
    labels = room_labels(specs)
    tested = tested_rooms(run, test_rooms=specs, test_trials=trials)
    scores = None
    if tested is not None:
        scores = tuple(
            Score(
                run=run,
                room=keys[t.spec],
                spec=t.spec,
                label=labels[t.spec],
                mean_pct=t.mean_pct,
                std_pct=t.std_pct,
                trials=t.trials,
            )
            for t in tested
        )
    return RunScores(
        path=run, settings=config, seconds=seconds, rooms=keys, labels=labels, scores=scores
    )


def score_table(run_dirs: Iterable[str | Path]) -> ScoreTable:
    """The scores of every folder of ``run_dirs`` (see :func:`read_scores`), in their order."""
    return ScoreTable(tuple(read_scores(d) for d in run_dirs))
