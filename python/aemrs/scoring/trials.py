"""Testing a genome in rooms: its trials in each test room (``RoomTest``), and a baseline's.

Trial ``j`` of a genome in a test room is
``rollout(genome, room, seed=seeding.test_seed(run_seed, room), index=j)`` (the stream is
keyed by the room's content, not by its position in the list of test rooms); all
``k`` trials are computed at once with ``evaluate(np.tile(genome, (k, 1)), room, seed=...)``
(bit-identical by the core's contract). Baseline ``b`` (position in ``aemrs.BASELINES``)
uses ``seeding.baseline_seed(run_seed, b, room)`` the same way.

One word for one thing: a genome is *tested* in rooms (here); a population is *evaluated*
(``aemrs.evaluate``, the core's ``Evaluation``: one fitness per individual).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.scoring.paper import paper_pct
from aemrs.sim import seeding
from aemrs.sim.model import (
    DEFAULT_CONTACTS,
    DEFAULT_FITNESS,
    DEFAULT_NOISE_MODEL,
    DEFAULT_START_HEADING,
)
from aemrs.sim.rooms import load_room, room_label

__all__ = ["RoomTest", "room_labels", "test_baseline", "test_genome"]


@dataclass(frozen=True, kw_only=True)
class RoomTest:
    """The test trials of one controller in one room.

    ``fitness`` holds the ``k`` trials' Z_v / Z_max; ``mean`` and ``std`` (sample standard
    deviation, 0 for one trial) are in the same 0..1 units; ``paper`` is the paper's Table 1
    value in percent for the paper's cases in bundled rooms, else ``None``.
    """

    label: str
    room: _core.Room
    test_seed: int
    fitness: np.ndarray
    mean: float
    std: float
    paper: float | None = None
    spec: str = ""
    """The room spec: a bundled room number or the file path."""

    @property
    def mean_pct(self) -> float:
        """Mean exploration in percent."""
        return 100.0 * self.mean

    @property
    def std_pct(self) -> float:
        """Standard deviation of the exploration in percent."""
        return 100.0 * self.std


def room_labels(specs: Sequence[str]) -> dict[str, str]:
    """Room spec -> display label, distinct for distinct specs (labels are for display only).

    A label is ``room_label(spec)`` (``"Room 3"``, the file name); files whose names
    collide are named by their shortest distinct path tail (``a/x.toml``, ``b/x.toml``),
    and specs that still collide get `` (2)``, `` (3)`` in the order of their spec text.
    The result depends on the set of specs alone, not on their order.
    """
    unique = list(dict.fromkeys(specs))
    base = {s: room_label(s) for s in unique}
    out: dict[str, str] = {}
    for label in dict.fromkeys(base.values()):
        group = sorted(s for s in unique if base[s] == label)
        if len(group) == 1:
            out[group[0]] = label
            continue
        files = [s for s in group if not s.isdigit()]
        names = {s: label for s in group if s.isdigit()}
        depth = max((len(Path(s).parts) for s in files), default=1)
        for k in range(2, depth + 1):
            tails = {s: Path(*Path(s).parts[-k:]).as_posix() for s in files}
            if len(set(tails.values())) == len(files):
                names |= tails
                break
        seen: dict[str, int] = {}
        for s in group:
            name = names.get(s, label)
            seen[name] = seen.get(name, 0) + 1
            out[s] = name if seen[name] == 1 else f"{name} ({seen[name]})"
    return out


def _summary(
    spec: str,
    room: _core.Room,
    seed: int,
    fit: np.ndarray,
    paper: float | None,
    label: str | None = None,
) -> RoomTest:
    fit = np.asarray(fit, dtype=np.float64)
    std = float(np.std(fit, ddof=1)) if fit.size > 1 else 0.0
    return RoomTest(
        label=room_label(spec) if label is None else label,
        room=room,
        test_seed=seed,
        fitness=fit,
        mean=float(np.mean(fit)),
        std=std,
        paper=paper,
        spec=spec,
    )


def _check_test(trials: object, seed: object, case: object) -> None:
    """ArgumentError naming ``trials``, ``seed`` or ``case`` if one is bad."""
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise _core.ArgumentError(f"trials: expected an integer >= 1, got {trials!r}")
    seeding.check_seed(seed)
    if case not in (None, 1, 2) or isinstance(case, bool):
        raise _core.ArgumentError(f"case: expected 1, 2 or None, got {case!r}")


def test_genome(
    genome: npt.ArrayLike,
    rooms: Sequence[str],
    *,
    trials: int,
    seed: int,
    steps: int = 1000,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    fitness: str = DEFAULT_FITNESS,
    contacts: str = DEFAULT_CONTACTS,
    sensor_range: float | None = None,
    start_heading: str = DEFAULT_START_HEADING,
    actuator_noise: float = 0.0,
    case: int | None = None,
    threads: int | None = None,
    loaded: Mapping[str, _core.Room] | None = None,
) -> tuple[RoomTest, ...]:
    """Test ``genome`` with ``trials`` episodes in each room spec of ``rooms``.

    Args:
        genome: the (GENOME_SIZE,) controller.
        rooms: room specs (bundled room numbers or TOML paths); each room's test stream
            depends on the room alone, so any subset or order gives the same rows.
        trials: episodes per room (k).
        seed: the run seed the test seeds derive from.
        steps: steps per episode.
        noise: sensor noise on or off.
        noise_model: how the noise enters a reading (``aemrs.NOISE_MODELS``).
        fitness: the fitness reading (``aemrs.FITNESS_RULES``).
        contacts: what a blocked forward move does (``aemrs.sim.model.CONTACTS``).
        sensor_range: the length of every sensor ray, mm (None: the room's, 50).
        start_heading: each episode's start heading (``aemrs.sim.model.START_HEADINGS``).
        actuator_noise: the relative error of each step and turn (0: none).
        case: 1 or 2 to attach the paper's Table 1 values, else None.
        threads: evaluate's worker threads (results do not depend on it).
        loaded: rooms already loaded (spec -> Room, e.g. a run's checked world); the
            others are loaded from their specs.

    """
    _check_test(trials, seed, case)
    g = np.asarray(genome, dtype=np.float64).reshape(1, -1)
    labels = room_labels(rooms)
    out = []
    for spec in rooms:
        room = loaded[spec] if loaded is not None and spec in loaded else load_room(spec)
        test_seed = seeding.test_seed(seed, room)
        fit = _core.evaluate(
            np.tile(g, (trials, 1)),
            room,
            steps=steps,
            seed=test_seed,
            noise=noise,
            noise_model=noise_model,
            fitness=fitness,
            contacts=contacts,
            sensor_range=sensor_range,
            start_heading=start_heading,
            actuator_noise=actuator_noise,
            threads=threads,
        )
        out.append(_summary(spec, room, test_seed, fit, paper_pct(case, spec), labels[spec]))
    return tuple(out)


def test_baseline(
    name: str,
    rooms: Sequence[str],
    *,
    trials: int,
    seed: int,
    steps: int = 1000,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    fitness: str = DEFAULT_FITNESS,
    contacts: str = DEFAULT_CONTACTS,
    sensor_range: float | None = None,
    start_heading: str = DEFAULT_START_HEADING,
    actuator_noise: float = 0.0,
) -> tuple[RoomTest, ...]:
    """Test the scripted baseline ``name`` (one of ``aemrs.BASELINES``) like a genome."""
    _check_test(trials, seed, None)
    if name not in _core.BASELINES:
        raise _core.ArgumentError(
            f"baseline: expected one of {', '.join(_core.BASELINES)}, got {name!r}"
        )
    b = list(_core.BASELINES).index(name)
    labels = room_labels(rooms)
    out = []
    for spec in rooms:
        room = load_room(spec)
        test_seed = seeding.baseline_seed(seed, b, room)
        fit = np.array(
            [
                _core.rollout_baseline(
                    name,
                    room,
                    steps=steps,
                    seed=test_seed,
                    index=j,
                    noise=noise,
                    noise_model=noise_model,
                    fitness=fitness,
                    contacts=contacts,
                    sensor_range=sensor_range,
                    start_heading=start_heading,
                    actuator_noise=actuator_noise,
                ).fitness
                for j in range(trials)
            ]
        )
        out.append(_summary(spec, room, test_seed, fit, None, labels[spec]))
    return tuple(out)


test_genome.__test__ = False  # type: ignore[attr-defined]  # not a pytest test
test_baseline.__test__ = False  # type: ignore[attr-defined]
