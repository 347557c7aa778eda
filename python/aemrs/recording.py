"""Rerun recordings of training runs and of single episodes (the only module that imports rerun).

``RerunRecorder`` is a training callback (see :mod:`aemrs.callbacks`): every generation it
replays the generation's best individual (same seed and index, so it is the path that earned
the fitness) and logs the path, heading and visited zones in the training room, the best /
mean / worst fitness and one text line, then flushes. At the end it logs the chosen
individual's test run in every test room and the Table 1 numbers. ``record_replay`` writes a
step-by-step recording of one episode.

Entity layout (room coordinates in mm, y up through one static flip transform per view):

* ``train/stage{k}/world/{walls,obstacles,start}`` static, ``.../zones`` and ``.../best``
  on the ``generation`` timeline; ``fitness`` (series best, mean, worst, best_so_far); ``log``.
* ``test/room{r}/world/...`` static, ``test/table`` (markdown).
* ``replay/room/world/...`` (``.../follow`` moves with the robot, for a close-up view) and
  ``replay/{sensors,coverage,actions}`` on the ``step`` timeline.

No wall-clock timeline is logged and recording ids derive from the seed, so two runs with one
seed record the same data.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

import aemrs
from aemrs.config import load_room, room_label

if TYPE_CHECKING:
    from types import TracebackType

    from aemrs._core import Episode, Room
    from aemrs.callbacks import GenerationRecord

__all__ = ["APP_ID", "GENERATION", "STEP", "RerunRecorder", "record_replay"]

APP_ID = "aemrs"
GENERATION = "generation"
DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"
STEP = "step"
ACTION_NAMES = ("forward", "left 30", "right 30", "turn 180")
# Zone classes of the SegmentationImage: zone_map value + 1.
_ZONE_CLASSES = (
    (0, "unreachable", (110, 110, 110, 170)),
    (1, "unvisited", (0, 0, 0, 0)),
    (2, "visited", (70, 150, 255, 120)),
)
# Line widths in UI points (rerun reads a negative radius as points): walls, paths and rays
# stay visible at any zoom; discs keep their true size in mm.
_WALL = -1.25
_PATH = -0.75
_MARK = -1.0
_TRAIL = -0.5
_ROBOT_COLOR = (240, 150, 30, 220)
_FOLLOW = "follow"  # replay/room/world/follow: the robot's position, for the close-up view
_FITNESS = (
    ("best", (40, 170, 60)),
    ("mean", (70, 120, 230)),
    ("worst", (220, 70, 60)),
    ("best_so_far", (150, 150, 150)),
)


def _rerun() -> tuple[ModuleType, ModuleType]:
    try:
        import rerun as rr
        import rerun.blueprint as rrb
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise aemrs.AemrsError(
            "recordings need rerun-sdk 0.41: pip install 'aemrs[rerun]'"
        ) from exc
    return rr, rrb


def open_stream(
    recording_id: str,
    *,
    name: str,
    path: str | Path | None = None,
    spawn: bool = False,
    connect: str | None = None,
) -> Any:
    """Open a deterministic ``rr.RecordingStream`` to a file, a spawned viewer and/or a URL.

    Args:
        recording_id: Fixed recording id (derive it from the seed).
        name: Recording name shown in the viewer.
        path: ``.rrd`` file to stream into (written as it goes; readable after a hard kill).
        spawn: Start a viewer and stream to it.
        connect: Stream to a running viewer at this URL (``rerun+http://host:9876/proxy``).

    Returns:
        The recording stream (not the global one).

    Raises:
        aemrs.AemrsError: No sink was given or ``path``'s folder does not exist.

    """
    rr, _ = _rerun()
    if path is None and not spawn and connect is None:
        raise aemrs.AemrsError("a recording needs a file path, spawn=True or a connect URL")
    if path is not None and not Path(path).parent.is_dir():
        raise aemrs.AemrsError(f"recording {path}: folder {Path(path).parent} does not exist")
    rec = rr.RecordingStream(APP_ID, recording_id=recording_id, send_properties=False)
    rec.set_log_time_enabled(False)
    rec.set_log_tick_enabled(False)
    sinks: list[Any] = []
    if path is not None:
        sinks.append(rr.FileSink(str(path)))
    if spawn:
        rec.spawn(connect=False)  # the spawned viewer listens on the default URL
        sinks.append(rr.GrpcSink(DEFAULT_URL))
    if connect is not None and not (spawn and connect == DEFAULT_URL):
        sinks.append(rr.GrpcSink(connect))
    rec.set_sinks(*sinks)
    rec.send_recording_name(name)
    rec.log("/", rr.AnnotationContext(list(_ZONE_CLASSES)), static=True)
    return rec


def _circle(x: float, y: float, r: float, n: int = 48) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    return np.stack([x + r * np.cos(t), y + r * np.sin(t)], axis=1)


def log_room(rec: Any, base: str, room: Room) -> None:
    """Log ``room`` statically under ``base``: ``base/world`` (y-up flip), walls, obstacles, start.

    Args:
        rec: The recording stream.
        base: Entity path of the view's origin, e.g. ``train/stage0``.
        room: The room.

    """
    rr, _ = _rerun()
    size = float(room.size)
    rec.log(
        f"{base}/world",
        rr.Transform3D(translation=[0.0, size, 0.0], scale=[1.0, -1.0, 1.0]),
        static=True,
    )
    walls = np.asarray(room.walls, dtype=np.float64).reshape(-1, 2, 2)
    rec.log(
        f"{base}/world/walls",
        rr.LineStrips2D(walls, radii=_WALL, colors=(20, 20, 20), draw_order=20.0),
        static=True,
    )
    obstacles = [_circle(x, y, r) for x, y, r in np.asarray(room.obstacles).reshape(-1, 3)]
    rec.log(
        f"{base}/world/obstacles",
        rr.LineStrips2D(obstacles, radii=_WALL, colors=(20, 20, 20), draw_order=20.0),
        static=True,
    )
    x, y, _ = room.start
    rec.log(
        f"{base}/world/start",
        rr.Points2D([[x, y]], radii=12.0, colors=(230, 50, 50), labels="start", draw_order=40.0),
        static=True,
    )
    zone = size / room.zones
    rec.log(f"{base}/world/zones", rr.Transform3D(scale=[zone, zone, 1.0]), static=True)


def _zone_image(zone_map: np.ndarray) -> np.ndarray:
    return (np.asarray(zone_map, dtype=np.int16) + 1).astype(np.uint8)


def log_episode(rec: Any, base: str, episode: Episode, *, static: bool = False) -> None:
    """Log an episode's visited zones, path, final disc and headings under ``base/world``.

    Args:
        rec: The recording stream.
        base: Entity path of the view's origin.
        episode: The episode.
        static: Log as static data (test runs) instead of at the current time.

    """
    rr, _ = _rerun()
    world = f"{base}/world"
    poses = np.asarray(episode.poses, dtype=np.float64)
    rec.log(
        f"{world}/zones",
        rr.SegmentationImage(_zone_image(episode.zone_map), draw_order=-10.0),
        static=static,
    )
    end = poses[-1]
    marks = poses[:: max(1, len(poses) // 20)]
    if not np.array_equal(marks[-1], end):
        marks = np.vstack([marks, end])
    length = 4.0 * float(aemrs.ROBOT_RADIUS)
    rec.log(
        f"{world}/best",
        rr.LineStrips2D([poses[:, :2]], radii=_PATH, colors=(30, 60, 200), draw_order=10.0),
        rr.Arrows2D(
            origins=marks[:, :2],
            vectors=length * np.stack([np.cos(marks[:, 2]), np.sin(marks[:, 2])], axis=1),
            radii=_MARK,
            colors=(200, 90, 20),
            draw_order=30.0,
        ),
        rr.Points2D(
            [end[:2]], radii=float(aemrs.ROBOT_RADIUS), colors=_ROBOT_COLOR, draw_order=25.0
        ),
        static=static,
    )


def _room_view(rrb: ModuleType, base: str, name: str, size: float | None = None) -> Any:
    if size is None:  # fit the view to its contents
        return rrb.Spatial2DView(origin=base, name=name)
    pad = 0.03 * size
    bounds = rrb.VisualBounds2D(x_range=[-pad, size + pad], y_range=[-pad, size + pad])
    return rrb.Spatial2DView(origin=base, name=name, visual_bounds=bounds)


def _room_size(spec: str) -> float | None:
    """The side of the room ``spec`` names, or None when it cannot be loaded (yet)."""
    try:
        return float(load_room(spec).size)
    except (aemrs.AemrsError, OSError):
        return None


def _grid(rrb: ModuleType, views: list[Any], name: str) -> Any:
    """A grid of square room views: ceil(sqrt(n)) columns keeps each view large."""
    return rrb.Grid(*views, grid_columns=math.ceil(math.sqrt(len(views))), name=name)


def _panels(rrb: ModuleType, timeline: str) -> tuple[Any, ...]:
    """Side panels folded away (the views get the room), the time panel open on ``timeline``."""
    return (
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline=timeline, state="expanded"),
    )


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

    """

    def __init__(
        self, *, path: str | Path | None = None, spawn: bool = False, connect: str | None = None
    ) -> None:
        _rerun()
        if path is None and not spawn and connect is None:
            raise aemrs.AemrsError("RerunRecorder needs path=, spawn=True or connect=")
        if path is not None and not Path(path).parent.is_dir():
            raise aemrs.AemrsError(f"recording {path}: folder {Path(path).parent} does not exist")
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
        rr, _ = _rerun()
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
                widths=[2.0, 2.0, 2.0, 1.0],
            ),
            static=True,
        )
        schedule = getattr(config, "schedule", None)
        if schedule is not None and hasattr(config, "stage_start"):
            for i, stage in enumerate(schedule):
                name = _stage_name(i, stage.label, config.stage_start(i))
                self._stage_views[i] = (name, _room_size(stage.room))
        for r, spec in enumerate(getattr(config, "test_rooms", ())):
            self._test_views[r] = (f"{room_label(spec)} (test trial 0)", _room_size(spec))
        self._rec.set_time(GENERATION, sequence=resumed_from)
        if resumed_from:
            self._rec.log("log", rr.TextLog(f"resumed at generation {resumed_from}", level="WARN"))
        self._send_blueprint()
        self._flush()

    def on_room(self, stage: int, room: Room, room_label: str, first_generation: int) -> None:
        """Log the new room's geometry statically and add its view."""
        rr, _ = _rerun()
        rec = self._require()
        base = f"train/stage{stage}"
        log_room(rec, base, room)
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
        rr, _ = _rerun()
        rec = self._require()
        episode = record.replay()
        rec.set_time(GENERATION, sequence=record.generation)
        log_episode(rec, f"train/stage{record.stage}", episode)
        rec.log("fitness", rr.Scalars([float(getattr(record, name)) for name, _ in _FITNESS]))
        rec.log(
            "log",
            rr.TextLog(
                f"generation {record.generation} ({record.room_label}): best {record.best:.4f} "
                f"mean {record.mean:.4f} worst {record.worst:.4f} "
                f"best so far {record.best_so_far:.4f}",
                level="INFO",
            ),
        )
        self._flush()

    def on_finish(self, result: Any) -> None:
        """Log the chosen individual's test run (trial 0) in every test room and Table 1."""
        rr, _ = _rerun()
        rec = self._require()
        cfg = result.config
        rows = ["| room | trial 0 % | mean % | std % | paper % |", "|---|---|---|---|---|"]
        trial0: list[float] = []
        means: list[float] = []
        papers: list[float] = []
        for r, test in enumerate(result.tests):
            episode = aemrs.rollout(
                result.best_genome,
                test.room,
                seed=test.test_seed,
                index=0,
                steps=cfg.steps,
                noise=cfg.noise,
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
            raise aemrs.AemrsError(f"rerun recording: {exc}") from None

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
        _, rrb = _rerun()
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


def _rays(poses: np.ndarray, readings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (steps, 8, 2, 2) segments of every sensor's axis and (steps, 8, 4) colours."""
    layout = np.asarray(aemrs.SENSOR_LAYOUT, dtype=np.float64)
    x, y, th = poses[:, 0:1], poses[:, 1:2], poses[:, 2:3]
    c, s = np.cos(th), np.sin(th)
    ox = x + c * layout[:, 0] - s * layout[:, 1]
    oy = y + s * layout[:, 0] + c * layout[:, 1]
    direction = th + layout[:, 2]
    reach = float(aemrs.SENSOR_RANGE)
    start = np.stack([ox, oy], axis=-1)
    end = start + reach * np.stack([np.cos(direction), np.sin(direction)], axis=-1)
    v = np.clip(readings, 0.0, 1.0)[..., None]
    quiet, loud = np.array([150.0, 150.0, 150.0, 140.0]), np.array([230.0, 20.0, 20.0, 255.0])
    colors = np.round(quiet + v * (loud - quiet)).astype(np.uint8)
    return np.stack([start, end], axis=2), colors


def _zone_frames(episode: Episode) -> tuple[np.ndarray, np.ndarray]:
    """Return the steps at which the visited set grows (0 first) and the zones after each."""
    first = np.asarray(episode.first_visit)
    base = _zone_image(np.where(np.asarray(episode.zone_map) < 0, -1, 0))
    steps = np.unique(np.concatenate([[0], first[first >= 0]])).astype(np.int64)
    frames = np.repeat(base[None], len(steps), axis=0)
    for k, t in enumerate(steps):
        frames[k][(first >= 0) & (first <= t)] = 2
    return steps, frames


def _replay_blueprint(rrb: ModuleType, base: str, title: str, size: float) -> Any:
    """The replay layout: the room, a close-up that follows the robot, the plots, the actions."""
    half = 2.5 * (float(aemrs.ROBOT_RADIUS) + float(aemrs.SENSOR_RANGE))
    close_up = rrb.Spatial2DView(
        origin=f"{base}/world/{_FOLLOW}/eye",
        contents=f"{base}/world/**",
        name="close-up",
        visual_bounds=rrb.VisualBounds2D(x_range=[-half, half], y_range=[-half, half]),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            _room_view(rrb, base, title, size),
            rrb.Vertical(
                rrb.Horizontal(
                    close_up,
                    rrb.TimeSeriesView(origin="replay/coverage", name="explored"),
                ),
                rrb.TimeSeriesView(origin="replay/sensors", name="sensor readings"),
                rrb.TextLogView(origin="replay/actions", name="actions"),
                row_shares=[3, 2, 2],
            ),
            column_shares=[3, 2],
        ),
        *_panels(rrb, STEP),
    )


def record_replay(
    episode: Episode,
    room: Room,
    *,
    path: str | Path | None = None,
    spawn: bool = False,
    connect: str | None = None,
    recording_id: str = "replay",
    title: str = "aemrs replay",
) -> None:
    """Write a step-by-step recording of one episode (on the ``step`` timeline).

    Logged: the room (static), the whole path (static, faint), the robot disc and heading and
    its eight sensors' axis rays coloured by their reading at every step (none at the final
    pose, which has no reading), the zones filling in, a frame that follows the robot for the
    close-up view, the chosen action, the readings and the coverage as plots. Per-step data
    goes through ``send_columns``.

    Args:
        episode: The episode to show (``aemrs.rollout(...)``).
        room: The room it ran in.
        path: ``.rrd`` file to write.
        spawn: Start a viewer and stream to it.
        connect: Stream to a running viewer at this URL.
        recording_id: Fixed recording id (derive it from the seed and index).
        title: Recording name shown in the viewer.

    """
    rr, rrb = _rerun()
    rec = open_stream(recording_id, name=title, path=path, spawn=spawn, connect=connect)
    try:
        base, world = "replay/room", "replay/room/world"
        log_room(rec, base, room)
        poses = np.asarray(episode.poses, dtype=np.float64)
        sensors = np.asarray(episode.sensors, dtype=np.float64)
        actions = np.asarray(episode.actions, dtype=np.int64)
        n = len(actions)
        rec.log(
            f"{world}/trail",
            rr.LineStrips2D([poses[:, :2]], radii=_TRAIL, colors=(120, 140, 215), draw_order=10.0),
            static=True,
        )
        rec.log(f"{world}/robot", rr.Points2D.from_fields(draw_order=25.0), static=True)
        rec.log(f"{world}/heading", rr.Arrows2D.from_fields(draw_order=30.0), static=True)
        rec.log(f"{world}/rays", rr.LineStrips2D.from_fields(draw_order=35.0), static=True)
        steps_all = rr.TimeColumn(STEP, sequence=np.arange(n + 1))
        steps_act = rr.TimeColumn(STEP, sequence=np.arange(n))
        rec.send_columns(
            f"{world}/robot",
            indexes=[steps_all],
            columns=rr.Points2D.columns(
                positions=poses[:, :2],
                radii=np.full(n + 1, float(aemrs.ROBOT_RADIUS)),
                colors=np.tile(np.array(_ROBOT_COLOR, dtype=np.uint8), (n + 1, 1)),
            ),
        )
        heading = 2.2 * float(aemrs.ROBOT_RADIUS)
        rec.send_columns(
            f"{world}/heading",
            indexes=[steps_all],
            columns=rr.Arrows2D.columns(
                origins=poses[:, :2],
                vectors=heading * np.stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])], axis=1),
                radii=np.full(n + 1, _MARK),
                colors=np.tile(np.array((20, 20, 20, 255), dtype=np.uint8), (n + 1, 1)),
            ),
        )
        # The close-up view's frame: follows the robot (translation only), y up.
        rec.send_columns(
            f"{world}/{_FOLLOW}",
            indexes=[steps_all],
            columns=rr.Transform3D.columns(
                translation=np.column_stack([poses[:, :2], np.zeros(n + 1)])
            ),
        )
        rec.log(f"{world}/{_FOLLOW}/eye", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
        # Readings exist for steps 0..n-1; step n (the final pose) gets no rays, so the last
        # readings are not drawn away from the robot.
        rays, colors = _rays(poses[:n], sensors)
        k = 8 * n
        rec.send_columns(
            f"{world}/rays",
            indexes=[steps_all],
            columns=rr.LineStrips2D.columns(
                strips=rays.reshape(-1, 2, 2), colors=colors.reshape(-1, 4), radii=np.full(k, _PATH)
            ).partition(np.append(np.full(n, 8), 0)),
        )
        zone_steps, frames = _zone_frames(episode)
        side = frames.shape[1]
        fmt = rr.components.ImageFormat(width=side, height=side, channel_datatype="U8")
        rec.log(f"{world}/zones", rr.SegmentationImage.from_fields(format=fmt), static=True)
        rec.send_columns(
            f"{world}/zones",
            indexes=[rr.TimeColumn(STEP, sequence=zone_steps)],
            columns=rr.SegmentationImage.columns(buffer=frames.reshape(len(zone_steps), -1)),
        )
        rec.log(
            "replay/sensors",
            rr.SeriesLines(names=[f"s{i}" for i in range(sensors.shape[1])]),
            static=True,
        )
        rec.send_columns(
            "replay/sensors", indexes=[steps_act], columns=rr.Scalars.columns(scalars=sensors)
        )
        first = np.asarray(episode.first_visit)
        counts = np.bincount(first[first >= 0], minlength=n + 1)[: n + 1]
        coverage = np.cumsum(counts) / float(episode.max_zones)
        rec.log("replay/coverage", rr.SeriesLines(names="explored"), static=True)
        rec.send_columns(
            "replay/coverage", indexes=[steps_all], columns=rr.Scalars.columns(scalars=coverage)
        )
        text = [f"step {t}: {ACTION_NAMES[a]}" for t, a in enumerate(actions)]
        rec.send_columns(
            "replay/actions", indexes=[steps_act], columns=rr.TextLog.columns(text=text)
        )
        title = f"{room.name}: {100 * episode.fitness:.1f} %"
        rec.send_blueprint(_replay_blueprint(rrb, base, title, float(room.size)))
        rec.flush()
    except RuntimeError as exc:  # e.g. connect= a viewer that is not there
        raise aemrs.AemrsError(f"rerun recording: {exc}") from None
    finally:
        rec.disconnect()
