"""The one module that imports rerun (lazily), and what both recorders share.

Constants (application id, timeline names, the default viewer URL, zone classes, line widths),
:func:`check_targets` (a recording's file and viewer, checked before anything runs),
:func:`open_stream` (a deterministic recording stream and its sinks), :func:`log_room` (the room
under a view's y-up flip transform), :func:`log_episode` (an episode's zones, path and heading)
and the blueprint pieces used by both layouts. rerun is imported only when a function here runs,
so ``import aemrs`` and training without a recording never load it.
"""

from __future__ import annotations

import math
import os
import urllib.parse
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from aemrs import _core
from aemrs.runs.targets import check_writable_file

if TYPE_CHECKING:
    from aemrs._core import Episode, Room

APP_ID = "aemrs"
GENERATION = "generation"
DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"
CONNECT_TIMEOUT = 2.0
"""Seconds a viewer's address has to accept a connection before the recording is refused."""
_SCHEMES = {"rerun": 443, "rerun+https": 443, "rerun+http": 80}
"""The URL schemes rerun's gRPC client takes, with the port each implies."""
_WRITE_MESSAGES = "/rerun.sdk_comms.v1alpha1.MessageProxyService/WriteMessages"
_GRPC_WEB = {"content-type": "application/grpc-web+proto", "x-grpc-web": "1"}
STEP = "step"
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
_ROBOT_COLOR = (240, 150, 30, 220)


def import_rerun() -> tuple[ModuleType, ModuleType]:
    """Import rerun and ``rerun.blueprint`` on first use.

    Returns:
        The modules ``rerun`` and ``rerun.blueprint``.

    Raises:
        aemrs.AemrsError: rerun-sdk (a required dependency) cannot be imported: a broken
            install; the message says how to repair it.

    """
    # rerun's Rust side logs coloured WARN / ERROR lines on stderr (e.g. while it retries a
    # viewer that went away); aemrs reports a recording's failure as its one Error: line
    # instead. RUST_LOG is read when rerun is first imported; a value the user set is kept.
    os.environ.setdefault("RUST_LOG", "off")
    try:
        import rerun as rr
        import rerun.blueprint as rrb
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise _core.AemrsError(
            f"recordings need rerun-sdk 0.41, a required dependency of aemrs, which cannot be "
            f"imported here ({exc}): the install is broken; repair it with: "
            "pip install 'rerun-sdk>=0.41,<0.42'"
        ) from exc
    return rr, rrb


def viewer_address(url: str, *, where: str = "connect") -> tuple[str, int]:
    """``(host, port)`` of a viewer URL as rerun takes it: ``rerun+http://HOST:PORT/proxy``.

    Raises:
        aemrs.AemrsError: ``url`` is not such a URL (the message starts with ``where``).

    """
    expected = (
        f"expected a URL like {DEFAULT_URL} (scheme rerun://, rerun+http:// or "
        "rerun+https://, path /proxy)"
    )
    try:
        parts = urllib.parse.urlsplit(url)
        port = parts.port
    except ValueError as exc:
        raise _core.AemrsError(f"{where} {url}: {exc}; {expected}") from None
    if parts.scheme not in _SCHEMES or not parts.hostname or parts.path != "/proxy":
        raise _core.AemrsError(f"{where} {url}: {expected}")
    return parts.hostname, port if port is not None else _SCHEMES[parts.scheme]


def check_viewer(url: str, *, where: str = "connect", timeout: float = CONNECT_TIMEOUT) -> None:
    """Refuse a viewer URL that is malformed or where no rerun viewer answers in time.

    The check is an empty stream of rerun's ``WriteMessages`` call (gRPC-web over HTTP/1.1,
    which rerun's server takes, as its web viewer uses it): a viewer answers ``grpc-status
    0`` and shows nothing. Anything else (nothing listening, no answer within ``timeout``
    seconds, another server, a proxy) is refused; rerun itself would retry quietly for
    several seconds and then fail in the middle of the run.

    Raises:
        aemrs.AemrsError: naming ``where``, the URL and the timeout.

    """
    import http.client  # with email and ssl, ~30 ms: loaded for a viewer check only

    host, port = viewer_address(url, where=where)
    scheme = urllib.parse.urlsplit(url).scheme
    kind = http.client.HTTPConnection if scheme == "rerun+http" else http.client.HTTPSConnection
    conn = kind(host, port, timeout=timeout)
    try:
        conn.request("POST", _WRITE_MESSAGES, body=b"", headers=_GRPC_WEB)
        reply = conn.getresponse()
        body = reply.read(256)
    except OSError as exc:  # refused, unreachable, timed out, TLS
        why = "no answer" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise _core.AemrsError(
            f"{where} {url}: no rerun viewer at {host}:{port} within {timeout:g} s ({why}); "
            "start one with: rerun"
        ) from None
    except http.client.HTTPException as exc:
        reply, body = None, repr(exc).encode()
    finally:
        conn.close()
    ok = (
        reply is not None
        and reply.status == 200
        and (reply.getheader("grpc-status") == "0" or b"grpc-status:0" in body)
    )
    if not ok:
        what = f"HTTP {reply.status}" if reply is not None else body.decode(errors="replace")
        raise _core.AemrsError(
            f"{where} {url}: {host}:{port} answers, but not as a rerun viewer ({what})"
        )


def check_targets(
    path: str | Path | None,
    connect: str | None,
    *,
    spawn: bool = False,
    where: tuple[str, str] = ("path", "connect"),
    timeout: float = CONNECT_TIMEOUT,
) -> None:
    """Check a recording's file and viewer before anything runs (nothing is written).

    Args:
        path: The ``.rrd`` file: it must be creatable (or writable) in an existing folder.
        connect: The viewer URL: well formed, and a viewer there within ``timeout`` seconds
            (unless it is the default URL and ``spawn``: the spawned viewer will be there).
        spawn: A viewer is spawned (on the default URL) when the recording opens.
        where: The names of the two in messages (the CLI gives its options).
        timeout: Seconds the viewer has to accept the connection.

    Raises:
        aemrs.AemrsError: rerun cannot be imported, or the first target that fails, as one
            line.

    """
    if path is None and connect is None and not spawn:
        return
    import_rerun()  # a broken install is reported first
    if path is not None:
        check_writable_file(path, where[0])
    if connect is not None and not (spawn and connect == DEFAULT_URL):
        check_viewer(connect, where=where[1], timeout=timeout)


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
        aemrs.AemrsError: No sink was given, or a target fails :func:`check_targets`.

    """
    rr, _ = import_rerun()
    if path is None and not spawn and connect is None:
        raise _core.AemrsError("a recording needs a file path, spawn=True or a connect URL")
    check_targets(path, connect, spawn=spawn)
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
    rr, _ = import_rerun()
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
    rr, _ = import_rerun()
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
    length = 4.0 * float(_core.ROBOT_RADIUS)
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
            [end[:2]], radii=float(_core.ROBOT_RADIUS), colors=_ROBOT_COLOR, draw_order=25.0
        ),
        static=static,
    )


def _room_view(rrb: ModuleType, base: str, name: str, size: float | None = None) -> Any:
    if size is None:  # fit the view to its contents
        return rrb.Spatial2DView(origin=base, name=name)
    pad = 0.03 * size
    bounds = rrb.VisualBounds2D(x_range=[-pad, size + pad], y_range=[-pad, size + pad])
    return rrb.Spatial2DView(origin=base, name=name, visual_bounds=bounds)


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
