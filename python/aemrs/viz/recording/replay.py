"""``record_replay``: a step-by-step recording of one episode, and its blueprint.

Entities: ``replay/room/world/...`` (the room, the path, the robot, its sensor rays and the
zones filling in; ``.../follow`` moves with the robot, for a close-up view) and
``replay/{sensors,coverage,actions}``, all on the ``step`` timeline.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from aemrs import _core
from aemrs.viz.recording._rerun import (
    _MARK,
    _PATH,
    _ROBOT_COLOR,
    STEP,
    _panels,
    _room_view,
    _zone_image,
    import_rerun,
    log_room,
    open_stream,
)

if TYPE_CHECKING:
    from aemrs._core import Episode, Room

__all__ = ["ACTION_NAMES", "record_replay"]

ACTION_NAMES = ("forward", "left 30", "right 30", "turn 180")
_TRAIL = -0.5
_FOLLOW = "follow"  # replay/room/world/follow: the robot's position, for the close-up view


def _rays(poses: np.ndarray, readings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (steps, 8, 2, 2) segments of every sensor's axis and (steps, 8, 4) colours."""
    layout = np.asarray(_core.SENSOR_LAYOUT, dtype=np.float64)
    x, y, th = poses[:, 0:1], poses[:, 1:2], poses[:, 2:3]
    c, s = np.cos(th), np.sin(th)
    ox = x + c * layout[:, 0] - s * layout[:, 1]
    oy = y + s * layout[:, 0] + c * layout[:, 1]
    direction = th + layout[:, 2]
    reach = float(_core.SENSOR_RANGE)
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
    half = 2.5 * (float(_core.ROBOT_RADIUS) + float(_core.SENSOR_RANGE))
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
        episode: The episode to show (``_core.rollout(...)``).
        room: The room it ran in.
        path: ``.rrd`` file to write.
        spawn: Start a viewer and stream to it.
        connect: Stream to a running viewer at this URL.
        recording_id: Fixed recording id (derive it from the seed and index).
        title: Recording name shown in the viewer.

    """
    rr, rrb = import_rerun()
    rec = open_stream(recording_id, name=title, path=path, spawn=spawn, connect=connect)
    try:
        base, world = "replay/room", "replay/room/world"
        log_room(rec, base, room)
        poses = np.asarray(episode.poses, dtype=np.float64)
        sensors = np.asarray(episode.sensors, dtype=np.float64)
        actions = np.asarray(episode.actions, dtype=np.int64)
        steps_all = rr.TimeColumn(STEP, sequence=np.arange(len(actions) + 1))
        steps_act = rr.TimeColumn(STEP, sequence=np.arange(len(actions)))
        _log_robot(rec, rr, world, poses, steps_all)
        _log_rays(rec, rr, world, poses, sensors, steps_all)
        _log_zones(rec, rr, world, episode)
        _log_plots(rec, rr, episode, sensors, actions, steps_all, steps_act)
        title = f"{room.name}: {100 * episode.fitness:.1f} %"
        rec.send_blueprint(_replay_blueprint(rrb, base, title, float(room.size)))
        rec.flush()
    except RuntimeError as exc:  # e.g. connect= a viewer that is not there
        raise _core.AemrsError(f"rerun recording: {exc}") from None
    finally:
        rec.disconnect()


def _log_robot(rec: Any, rr: ModuleType, world: str, poses: np.ndarray, steps: Any) -> None:
    """The path (static, faint), the robot disc, its heading and the frame that follows it."""
    n = len(poses) - 1
    rec.log(
        f"{world}/trail",
        rr.LineStrips2D([poses[:, :2]], radii=_TRAIL, colors=(120, 140, 215), draw_order=10.0),
        static=True,
    )
    rec.log(f"{world}/robot", rr.Points2D.from_fields(draw_order=25.0), static=True)
    rec.log(f"{world}/heading", rr.Arrows2D.from_fields(draw_order=30.0), static=True)
    rec.send_columns(
        f"{world}/robot",
        indexes=[steps],
        columns=rr.Points2D.columns(
            positions=poses[:, :2],
            radii=np.full(n + 1, float(_core.ROBOT_RADIUS)),
            colors=np.tile(np.array(_ROBOT_COLOR, dtype=np.uint8), (n + 1, 1)),
        ),
    )
    heading = 2.2 * float(_core.ROBOT_RADIUS)
    rec.send_columns(
        f"{world}/heading",
        indexes=[steps],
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
        indexes=[steps],
        columns=rr.Transform3D.columns(
            translation=np.column_stack([poses[:, :2], np.zeros(n + 1)])
        ),
    )
    rec.log(f"{world}/{_FOLLOW}/eye", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)


def _log_rays(
    rec: Any, rr: ModuleType, world: str, poses: np.ndarray, sensors: np.ndarray, steps: Any
) -> None:
    """The eight sensors' rays at every step, coloured by their reading."""
    rec.log(f"{world}/rays", rr.LineStrips2D.from_fields(draw_order=35.0), static=True)
    # Readings exist for steps 0..n-1; step n (the final pose) gets no rays, so the last
    # readings are not drawn away from the robot.
    n = len(sensors)
    rays, colors = _rays(poses[:n], sensors)
    k = 8 * n
    rec.send_columns(
        f"{world}/rays",
        indexes=[steps],
        columns=rr.LineStrips2D.columns(
            strips=rays.reshape(-1, 2, 2), colors=colors.reshape(-1, 4), radii=np.full(k, _PATH)
        ).partition(np.append(np.full(n, 8), 0)),
    )


def _log_zones(rec: Any, rr: ModuleType, world: str, episode: Episode) -> None:
    """The zones filling in, one image per step that visits a new zone."""
    zone_steps, frames = _zone_frames(episode)
    side = frames.shape[1]
    fmt = rr.components.ImageFormat(width=side, height=side, channel_datatype="U8")
    rec.log(f"{world}/zones", rr.SegmentationImage.from_fields(format=fmt), static=True)
    rec.send_columns(
        f"{world}/zones",
        indexes=[rr.TimeColumn(STEP, sequence=zone_steps)],
        columns=rr.SegmentationImage.columns(buffer=frames.reshape(len(zone_steps), -1)),
    )


def _log_plots(
    rec: Any,
    rr: ModuleType,
    episode: Episode,
    sensors: np.ndarray,
    actions: np.ndarray,
    steps_all: Any,
    steps_act: Any,
) -> None:
    """The readings and the coverage as plots, the chosen actions as text lines."""
    n = len(actions)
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
    rec.send_columns("replay/actions", indexes=[steps_act], columns=rr.TextLog.columns(text=text))
