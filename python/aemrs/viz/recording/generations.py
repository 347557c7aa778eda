"""``RerunRecorder``: the training callback that records a run, and its blueprint.

Every generation it replays the generation's best individual (same seed and index, so it is
the path that earned the fitness) and logs the path, heading and visited zones in the training
room, the best / mean / worst fitness, the best so far within the stage and one text line, then
flushes. At the end it logs the chosen individual's test run in every test room and the Table 1
numbers. Entities: ``train/stage{k}/world/...``, ``fitness``, ``fitness/best_so_far/stage{k}``,
``log``, ``config``, ``test/room{r}/world/...`` and ``test/table`` (see :mod:`aemrs.viz.recording`).

The best so far restarts at each schedule stage (rooms of different difficulty are not
compared), so each stage has its own series (entity ``fitness/best_so_far/stage{k}``): the
plot shows one line per stage and never joins the end of one stage to the start of the next.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aemrs import _core
from aemrs.scoring.trials import room_labels
from aemrs.sim.rooms import load_room
from aemrs.viz.recording._rerun import (
    GENERATION,
    _grid,
    _panels,
    _room_view,
    check_targets,
    import_rerun,
    log_episode,
    log_room,
    open_stream,
)

if TYPE_CHECKING:
    from types import TracebackType

    from aemrs._core import Room
    from aemrs.evolve.callbacks import GenerationRecord

__all__ = ["RerunRecorder"]

_FITNESS = (
    ("best", (40, 170, 60)),
    ("mean", (70, 120, 230)),
    ("worst", (220, 70, 60)),
)
_BEST_SO_FAR_COLOR = (150, 150, 150)


def _best_so_far_entity(stage: int) -> str:
    """The series of the best so far within schedule stage ``stage``."""
    return f"fitness/best_so_far/stage{stage}"


def _room_size(spec: str) -> float | None:
    """The side of the room ``spec`` names, or None when it cannot be loaded (yet)."""
    try:
        return float(load_room(spec).size)
    except (_core.AemrsError, OSError):
        return None


def _stage_name(stage: int, label: str, first_generation: int) -> str:
    return f"stage {stage + 1}: {label} (from generation {first_generation})"


def _config_text(config: Any) -> str:
    if dataclasses.is_dataclass(config) and not isinstance(config, type):
        return json.dumps(dataclasses.asdict(config), indent=2, default=str)
    return repr(config)


class RerunRecorder:
    """Training callback that streams a run into a rerun recording.

    Use it as a context manager (or call :meth:`close` in a ``finally``) so the file is
    complete after Ctrl-C; every generation is flushed, so a hard kill loses at most the
    generation being logged. Never spawns a viewer unless ``spawn=True``.

    Args:
        path: ``.rrd`` file to write.
        spawn: Start a rerun viewer and stream to it.
        connect: Stream to a running viewer at this URL instead of (or as well as) a file.

    Raises:
        aemrs.AemrsError: no target given, or one fails ``_rerun.check_targets`` (a file
            that cannot be written, a malformed URL, no viewer answering within
            ``CONNECT_TIMEOUT`` seconds): when the recorder is made, before any run starts.

    """

    def __init__(
        self, *, path: str | Path | None = None, spawn: bool = False, connect: str | None = None
    ) -> None:
        import_rerun()
        if path is None and not spawn and connect is None:
            raise _core.AemrsError("RerunRecorder needs path=, spawn=True or connect=")
        check_targets(path, connect, spawn=spawn)  # a bad file or no viewer: before the run
        self.path = None if path is None else Path(path)
        self.spawn = spawn
        self.connect = connect
        self._rec: Any = None
        self._stage_views: dict[int, tuple[str, float | None]] = {}
        self._test_views: dict[int, tuple[str, float | None]] = {}
        self._sent: object = None
        self._closed = False

    # -- TrainCallback ------------------------------------------------------------------------

    def on_start(self, config: Any, *, resumed_from: int) -> None:
        """Open the recording (id ``train-seed-{seed}``) and log the config."""
        rr, _ = import_rerun()
        seed = int(getattr(config, "seed", 0))
        self._rec = open_stream(
            f"train-seed-{seed}",
            name=f"aemrs train, seed {seed}",
            path=self.path,
            spawn=self.spawn,
            connect=self.connect,
        )
        self._rec.log("config", rr.TextDocument(_config_text(config)), static=True)
        self._rec.log(
            "fitness",
            rr.SeriesLines(
                colors=[c for _, c in _FITNESS],
                names=[n for n, _ in _FITNESS],
                widths=[2.0, 2.0, 2.0],
            ),
            static=True,
        )
        schedule = getattr(config, "schedule", None)
        if schedule is not None and hasattr(config, "stage_start"):
            stages = room_labels([stage.room for stage in schedule])
            for i, stage in enumerate(schedule):
                name = _stage_name(i, stages[stage.room], config.stage_start(i))
                self._stage_views[i] = (name, _room_size(stage.room))
        specs = tuple(getattr(config, "test_rooms", ()))
        labels = room_labels(specs)  # distinct display names: views are keyed by position
        for r, spec in enumerate(specs):
            self._test_views[r] = (f"{labels[spec]} (test trial 0)", _room_size(spec))
        self._rec.set_time(GENERATION, sequence=resumed_from)
        if resumed_from:
            self._rec.log("log", rr.TextLog(f"resumed at generation {resumed_from}", level="WARN"))
        self._send_blueprint()
        self._flush()

    def on_room(self, stage: int, room: Room, room_label: str, first_generation: int) -> None:
        """Log the new room's geometry statically and add its view."""
        rr, _ = import_rerun()
        rec = self._require()
        base = f"train/stage{stage}"
        log_room(rec, base, room)
        rec.log(
            _best_so_far_entity(stage),
            rr.SeriesLines(
                colors=[_BEST_SO_FAR_COLOR],
                names=[f"best so far in stage {stage + 1} ({room_label})"],
                widths=[1.5],
            ),
            static=True,
        )
        name = _stage_name(stage, room_label, first_generation)
        self._stage_views.setdefault(stage, (name, float(room.size)))
        rec.set_time(GENERATION, sequence=first_generation)
        rec.log(
            "log",
            rr.TextLog(f"generation {first_generation}: training in {room_label}", level="WARN"),
        )
        self._send_blueprint()
        self._flush()

    def on_generation(self, record: GenerationRecord) -> None:
        """Replay the generation's best and log path, zones, fitness and a text line."""
        rr, _ = import_rerun()
        rec = self._require()
        episode = record.replay()
        rec.set_time(GENERATION, sequence=record.generation)
        log_episode(rec, f"train/stage{record.stage}", episode)
        rec.log("fitness", rr.Scalars([float(getattr(record, name)) for name, _ in _FITNESS]))
        rec.log(_best_so_far_entity(record.stage), rr.Scalars([float(record.best_so_far)]))
        rec.log(
            "log",
            rr.TextLog(
                f"generation {record.generation} ({record.room_label}): best {record.best:.4f} "
                f"mean {record.mean:.4f} worst {record.worst:.4f} "
                f"best so far in this stage {record.best_so_far:.4f}",
                level="INFO",
            ),
        )
        self._flush()

    def on_finish(self, result: Any) -> None:
        """Log the chosen individual's test run (trial 0) in every test room and Table 1."""
        rr, _ = import_rerun()
        rec = self._require()
        cfg = result.config
        rows = ["| room | trial 0 % | mean % | std % | paper % |", "|---|---|---|---|---|"]
        trial0: list[float] = []
        means: list[float] = []
        papers: list[float] = []
        for r, test in enumerate(result.tests):
            episode = _core.rollout(
                result.best_genome,
                test.room,
                seed=test.test_seed,
                index=0,
                **cfg.episode_kwargs,
            )
            base = f"test/room{r}"
            log_room(rec, base, test.room)
            log_episode(rec, base, episode, static=True)
            paper = "" if test.paper is None else f"{float(test.paper):.1f}"
            mean, std = 100.0 * float(test.mean), 100.0 * float(test.std)
            rows.append(
                f"| {test.label} | {100 * episode.fitness:.1f} | {mean:.1f} | {std:.1f} | {paper} |"
            )
            trial0.append(100 * episode.fitness)
            means.append(mean)
            if test.paper is not None:
                papers.append(float(test.paper))
            self._test_views.setdefault(r, (f"{test.label} (test trial 0)", float(test.room.size)))
        if trial0:
            paper = f"{np.mean(papers):.1f}" if len(papers) == len(trial0) else ""
            rows.append(
                f"| **average** | {np.mean(trial0):.1f} | {np.mean(means):.1f} |  | {paper} |"
            )
        table = "# Table 1: exploration of the chosen individual\n\n" + "\n".join(rows)
        rec.log("test/table", rr.TextDocument(table, media_type="text/markdown"), static=True)
        rec.log("log", rr.TextLog("finished: test runs logged under test/", level="INFO"))
        self._send_blueprint()
        self._flush()

    # -- lifetime -----------------------------------------------------------------------------

    def close(self) -> None:
        """Flush and close the recording (writes the file's footer); safe to call twice."""
        if self._closed:
            return
        self._closed = True
        if self._rec is not None:
            rec, self._rec = self._rec, None
            try:
                rec.flush()
            except RuntimeError:  # a viewer that went away; the file sink is flushed anyway
                pass
            finally:
                rec.disconnect()

    def __enter__(self) -> RerunRecorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _flush(self) -> None:
        try:
            self._require().flush()
        except RuntimeError as exc:  # e.g. --rerun-connect to a viewer that is not there
            raise _core.AemrsError(f"rerun recording: {exc}") from None

    def _require(self) -> Any:
        if self._rec is None:
            raise RuntimeError("RerunRecorder: on_start was not called (or it is closed)")
        return self._rec

    def _send_blueprint(self) -> None:
        """Send the layout (once per run when the config names its stages and test rooms)."""
        layout = (tuple(self._stage_views.items()), tuple(self._test_views.items()))
        if layout == self._sent:
            return
        self._sent = layout
        _, rrb = import_rerun()
        stage_views = [
            _room_view(rrb, f"train/stage{s}", name, size)
            for s, (name, size) in sorted(self._stage_views.items())
        ] or [rrb.Spatial2DView(origin="train", name="training room")]
        training = rrb.Horizontal(
            _grid(rrb, stage_views, "rooms"),
            rrb.Vertical(
                rrb.TimeSeriesView(origin="fitness", name="fitness"),
                rrb.TextLogView(origin="log", name="log"),
                row_shares=[2, 1],
            ),
            column_shares=[3, 2],
            name="training",
        )
        tabs = [training]
        if self._test_views:
            views = [
                _room_view(rrb, f"test/room{r}", name, size)
                for r, (name, size) in sorted(self._test_views.items())
            ]
            tabs.append(
                rrb.Horizontal(
                    _grid(rrb, views, "rooms"),
                    rrb.TextDocumentView(origin="test/table", name="Table 1"),
                    column_shares=[3, 1],
                    name="test rooms",
                )
            )
        self._require().send_blueprint(
            rrb.Blueprint(
                rrb.Tabs(*tabs, active_tab=0),
                *_panels(rrb, GENERATION),
            )
        )
