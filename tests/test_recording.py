"""Rerun recordings read back with rerun.chunk.RrdReader (no viewer needed)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
import rerun.blueprint as rrb
from rerun.chunk import RrdReader

import aemrs
from aemrs.evolve.callbacks import GenerationRecord
from aemrs.evolve.config import GAConfig, Stage, TrainConfig
from aemrs.runs import read_history
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL
from aemrs.training.loop import train
from aemrs.viz.recording import RerunRecorder, record_replay
from clirun import TINY_GA, ok, options

ROOT = Path(__file__).resolve().parents[1]


def tiny_config(seed: int = 7, generations: int = 3) -> TrainConfig:
    return TrainConfig(
        schedule=(Stage(room="1", generations=generations), Stage(room="2", generations=2)),
        ga=GAConfig(population=12, elites=2, partners=3),
        seed=seed,
        steps=300,
        test_rooms=("1", "3"),
        test_trials=2,
    )


class Capture:
    """A callback that keeps the generation records it sees."""

    def __init__(self) -> None:
        self.records: list[GenerationRecord] = []

    def on_start(self, config, *, resumed_from):
        pass

    def on_room(self, stage, room, room_label, first_generation):
        pass

    def on_generation(self, record):
        self.records.append(record)

    def on_finish(self, result):
        self.result = result


@pytest.fixture
def strict():
    """Make rerun raise on misuse instead of logging a warning."""
    rr.set_strict_mode(True)
    yield
    rr.set_strict_mode(False)


def chunks(path: Path, store=None) -> list:
    return list(RrdReader(path).stream(store=store))


def values(chs: list, entity: str, component: str, timeline: str | None = None) -> list:
    """[(time or None, value)] of one component, sorted by time."""
    out = []
    for c in chs:
        if c.entity_path != entity:
            continue
        rb = c.to_record_batch()
        if component not in rb.schema.names:
            continue
        vals = rb.column(component).to_pylist()
        if timeline is None:
            times = [None] * len(vals)
        else:
            times = rb.column(timeline).to_pylist()
        out += list(zip(times, vals, strict=True))
    return sorted(out, key=lambda tv: -1 if tv[0] is None else tv[0])


def data_only(chs: list) -> list:
    """A comparable summary of a recording's data: entity, static, timelines, values."""
    out = []
    for c in chs:
        rb = c.to_record_batch()
        cols = {n: rb.column(n).to_pylist() for n in rb.schema.names if n != "rerun.controls.RowId"}
        out.append(
            (c.entity_path, c.is_static, sorted(c.timeline_names), repr(sorted(cols.items())))
        )
    return sorted(out)


def blueprint_rows(path: Path) -> list[tuple[str, dict]]:
    """[(entity, {component: value})] of the (last) blueprint stored in a recording."""
    store = RrdReader(path).blueprints()[-1]
    rows = []
    for c in chunks(path, store=store):
        rb = c.to_record_batch()
        names = [n for n in rb.schema.names if ":" in n]
        rows.append((c.entity_path, {n: rb.column(n).to_pylist()[-1] for n in names}))
    return rows


def views_by_origin(path: Path) -> dict[str, tuple[str, dict]]:
    """{space origin: (view entity, components)} of the stored blueprint's views."""
    rows = blueprint_rows(path)
    out = {}
    for entity, comps in rows:
        if "ViewBlueprint:space_origin" in comps:
            out[comps["ViewBlueprint:space_origin"][0].strip("/")] = (entity, comps)
    return out


def visual_bounds(path: Path, origin: str) -> dict | None:
    entity, _ = views_by_origin(path)[origin]
    for e, comps in blueprint_rows(path):
        if e == f"{entity}/VisualBounds2D":
            return comps["VisualBounds2D:range"][0]
    return None


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    rr.set_strict_mode(True)
    tmp = tmp_path_factory.mktemp("rec")
    cap = Capture()
    with RerunRecorder(path=tmp / "train.rrd") as rec:
        train(tiny_config(), out_dir=tmp / "run", callbacks=[rec, cap])
    rr.set_strict_mode(False)
    return tmp, cap


def test_training_recording_entities_and_timelines(trained):
    tmp, _ = trained
    reader = RrdReader(tmp / "train.rrd")
    (store,) = reader.recordings()
    assert store.application_id == "aemrs"
    assert store.recording_id == "train-seed-7"
    chs = chunks(tmp / "train.rrd")
    entities = {c.entity_path for c in chs}
    for e in (
        "/train/stage0/world",
        "/train/stage0/world/walls",
        "/train/stage0/world/zones",
        "/train/stage0/world/best",
        "/train/stage1/world/walls",
        "/train/stage1/world/best",
        "/fitness",
        "/log",
        "/test/room0/world/best",
        "/test/room1/world/walls",
        "/test/table",
    ):
        assert e in entities, e
    timelines = {t for c in chs for t in c.timeline_names}
    assert timelines == {"generation"}  # no log_time / log_tick: no wall clock


def test_walls_static_and_equal_to_room(trained):
    tmp, _ = trained
    chs = chunks(tmp / "train.rrd")
    for stage, n in ((0, 1), (1, 2)):
        entity = f"/train/stage{stage}/world/walls"
        assert all(c.is_static for c in chs if c.entity_path == entity)
        ((_, strips),) = values(chs, entity, "LineStrips2D:strips")
        walls = aemrs.Room.bundled(n).walls
        np.testing.assert_allclose(np.asarray(strips).reshape(-1, 4), walls, rtol=1e-6)
    # the y-up flip: (x, y) -> (x, size - y) once per view
    ((_, scale),) = values(chs, "/train/stage0/world", "Transform3D:scale")
    assert scale == [[1.0, -1.0, 1.0]]
    ((_, shift),) = values(chs, "/train/stage0/world", "Transform3D:translation")
    assert shift == [[0.0, aemrs.Room.bundled(1).size, 0.0]]


def test_fitness_equals_history_csv(trained):
    tmp, _ = trained
    chs = chunks(tmp / "train.rrd")
    logged = values(chs, "/fitness", "Scalars:scalars", "generation")
    history = read_history(tmp / "run" / "history.csv")
    assert [g for g, _ in logged] == [row["generation"] for row in history] == list(range(5))
    for (_, got), row in zip(logged, history, strict=True):
        assert got == [row["best"], row["mean"], row["worst"]]
    # the best so far restarts at each stage: one series per stage, only over its generations
    for stage, gens in ((0, [0, 1, 2]), (1, [3, 4])):
        entity = f"/fitness/best_so_far/stage{stage}"
        so_far = values(chs, entity, "Scalars:scalars", "generation")
        assert [g for g, _ in so_far] == gens
        assert [v for _, v in so_far] == [[history[g]["best_so_far"]] for g in gens]
        ((_, names),) = values(chs, entity, "SeriesLines:names")
        assert names == [f"best so far in stage {stage + 1} (Room {stage + 1})"]
    texts = values(chs, "/log", "TextLog:text", "generation")
    assert sum("best" in t for _, (t,) in texts) == 5


def test_logged_path_is_the_replayed_best(trained):
    tmp, cap = trained
    chs = chunks(tmp / "train.rrd")
    for rec in cap.records:
        ep = aemrs.rollout(
            rec.best_genome,
            rec.room,
            seed=rec.eval_seeds[0],
            index=rec.best_index,
            steps=rec.steps,
            noise=rec.noise,
            noise_model=rec.noise_model,
            fitness=rec.fitness,
        )
        assert ep.fitness == rec.best  # one trial: the replay is the path that scored it
        got = dict(
            values(chs, f"/train/stage{rec.stage}/world/best", "LineStrips2D:strips", "generation")
        )
        (strip,) = got[rec.generation]
        np.testing.assert_array_equal(np.asarray(strip), ep.poses[:, :2].astype(np.float32))
        zones = dict(
            values(
                chs,
                f"/train/stage{rec.stage}/world/zones",
                "SegmentationImage:buffer",
                "generation",
            )
        )
        image = np.asarray(zones[rec.generation], dtype=np.uint8).reshape(ep.zone_map.shape)
        np.testing.assert_array_equal(image, ep.zone_map + 1)


def test_test_rooms_and_table(trained):
    tmp, cap = trained
    chs = chunks(tmp / "train.rrd")
    result = cap.result
    for r, test in enumerate(result.tests):
        ep = aemrs.rollout(
            result.best_genome, test.room, seed=test.test_seed, index=0,
            **result.config.episode_kwargs,
        )  # fmt: skip
        assert ep.fitness == test.fitness[0]
        ((t, (strip,)),) = values(chs, f"/test/room{r}/world/best", "LineStrips2D:strips")
        assert t is None  # static
        np.testing.assert_array_equal(np.asarray(strip), ep.poses[:, :2].astype(np.float32))
    ((_, (table,)),) = values(chs, "/test/table", "TextDocument:text")
    assert "Room 1" in table and "Room 3" in table
    assert f"{100 * result.tests[1].mean:.1f}" in table


def test_blueprint_stored(trained):
    tmp, _ = trained
    reader = RrdReader(tmp / "train.rrd")
    blueprints = reader.blueprints()
    assert len(blueprints) == 1  # the config names every stage and test room: one layout
    bp = chunks(tmp / "train.rrd", store=blueprints[0])
    ((_, timeline),) = values(bp, "/time_panel", "TimePanelBlueprint:timeline")
    assert timeline == ["generation"]
    origins = {
        v[0].strip("/")
        for c in bp
        for _, v in values([c], c.entity_path, "ViewBlueprint:space_origin")
    }
    assert {"train/stage0", "train/stage1", "fitness", "log", "test/room0", "test/room1"} <= origins


def test_room_views_show_the_whole_room_with_a_margin(trained):
    # Regression: the stage views were fitted to their contents, so the "start" label at the
    # corner was cut off; every room view now frames the room with a margin.
    tmp, _ = trained
    size = aemrs.Room.bundled(1).size
    for origin in ("train/stage0", "train/stage1", "test/room0", "test/room1"):
        bounds = visual_bounds(tmp / "train.rrd", origin)
        assert bounds is not None, origin
        lo, hi = bounds["x_range"]
        assert lo < 0 < size < hi and bounds["y_range"] == [lo, hi], (origin, bounds)


def test_layout_keeps_rooms_large_and_folds_side_panels(trained):
    # Regression: rerun's automatic grid put case 1's three rooms in one row (tiny views),
    # Table 1 shared the test grid and was cut off, and the side panels took a third.
    tmp, _ = trained
    rows = dict(blueprint_rows(tmp / "train.rrd"))
    grids = [c for c in rows.values() if c.get("ContainerBlueprint:display_name") == ["rooms"]]
    assert [c["ContainerBlueprint:grid_columns"] for c in grids] == [[2], [2]]
    for grid in grids:
        assert all(v.startswith("view/") for v in grid["ContainerBlueprint:contents"])
        assert len(grid["ContainerBlueprint:contents"]) == 2  # the table is not in the grid
    collapsed = rrb.components.PanelState.Collapsed.value
    assert rows["/blueprint_panel"]["PanelBlueprint:state"] == [collapsed]
    assert rows["/selection_panel"]["PanelBlueprint:state"] == [collapsed]
    assert rows["/time_panel"]["TimePanelBlueprint:state"] == [
        rrb.components.PanelState.Expanded.value
    ]


@pytest.mark.parametrize(("n", "columns"), [(1, 1), (2, 2), (3, 2), (4, 2), (6, 3)])
def test_room_grid_columns(n, columns):
    from aemrs.viz.recording import _grid

    views = [rrb.Spatial2DView(origin=f"v{i}") for i in range(n)]
    assert _grid(rrb, views, "rooms").grid_columns == columns


def test_lines_keep_a_visible_width(trained):
    # Regression: walls (6 mm), paths (2.5 mm) and heading arrows (2 mm) were drawn in scene
    # units, thinner than a pixel in a room-sized view; they are now in UI points (< 0).
    tmp, _ = trained
    chs = chunks(tmp / "train.rrd")
    for entity, component in (
        ("/train/stage0/world/walls", "LineStrips2D:radii"),
        ("/train/stage0/world/obstacles", "LineStrips2D:radii"),
        ("/train/stage0/world/best", "LineStrips2D:radii"),
        ("/train/stage0/world/best", "Arrows2D:radii"),
        ("/test/room0/world/best", "LineStrips2D:radii"),
    ):
        got = values(
            chs, entity, component, "generation" if "stage0/world/best" in entity else None
        )
        assert got and all(r < 0 for _, radii in got for r in radii), entity
    discs = values(chs, "/train/stage0/world/best", "Points2D:radii", "generation")
    assert discs and all(r == [aemrs.ROBOT_RADIUS] for _, r in discs)  # true size


def test_table_has_the_average_row(trained):
    tmp, cap = trained
    ((_, (table,)),) = values(chunks(tmp / "train.rrd"), "/test/table", "TextDocument:text")
    last = table.strip().splitlines()[-1]
    mean = np.mean([100 * t.mean for t in cap.result.tests])
    assert last.startswith("| **average** |") and f"| {mean:.1f} |" in last


def test_rrd_verify_passes(trained):
    tmp, _ = trained
    # rerun-sdk (a required dependency) installs the `rerun` CLI beside this interpreter
    exe = shutil.which("rerun", path=os.pathsep.join([str(Path(sys.executable).parent),
                                                       os.environ.get("PATH", "")]))  # fmt: skip
    assert exe is not None, "rerun-sdk installed no rerun CLI"
    proc = subprocess.run(
        [exe, "rrd", "verify", str(tmp / "train.rrd")], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr


def test_same_seed_same_data(tmp_path, strict):
    for name in ("a", "b"):
        with RerunRecorder(path=tmp_path / f"{name}.rrd") as rec:
            train(tiny_config(seed=3, generations=2), callbacks=[rec])
    a, b = data_only(chunks(tmp_path / "a.rrd")), data_only(chunks(tmp_path / "b.rrd"))
    assert a == b
    with RerunRecorder(path=tmp_path / "c.rrd") as rec:
        train(tiny_config(seed=4, generations=2), callbacks=[rec])
    assert data_only(chunks(tmp_path / "c.rrd")) != a


def test_size_per_generation_is_small(tmp_path, strict):
    sizes = {}
    for g in (2, 12):
        with RerunRecorder(path=tmp_path / f"{g}.rrd") as rec:
            train(tiny_config(generations=g).replace(steps=1000), callbacks=[rec])
        sizes[g] = (tmp_path / f"{g}.rrd").stat().st_size
    per_generation = (sizes[12] - sizes[2]) / 10
    # a paper run has 180 generations; budget: well under 10 MB
    assert sizes[2] + 180 * per_generation < 5e6, sizes


KILLED = textwrap.dedent(
    """
    import sys
    from aemrs.evolve.config import GAConfig, Stage, TrainConfig
    from aemrs.viz.recording import RerunRecorder
    from aemrs.training.loop import train

    class Tell:
        def on_start(self, config, *, resumed_from): pass
        def on_room(self, *a): pass
        def on_generation(self, record):
            print(record.generation, flush=True)
        def on_finish(self, result): pass

    config = TrainConfig(schedule=(Stage(room="1", generations=10000),),
                         ga=GAConfig(population=12, elites=2, partners=3), seed=5, steps=200)
    rec = RerunRecorder(path=sys.argv[1])
    train(config, callbacks=[rec, Tell()])
    """
)


def test_hard_kill_keeps_flushed_generations(tmp_path):
    path = tmp_path / "killed.rrd"
    proc = subprocess.Popen(
        [sys.executable, "-c", KILLED, str(path)], stdout=subprocess.PIPE, text=True, cwd=ROOT
    )
    try:
        seen = [int(proc.stdout.readline()) for _ in range(4)]
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
    assert seen == [0, 1, 2, 3]
    with pytest.warns(match="no footer"):
        chs = chunks(path)
    logged = [g for g, _ in values(chs, "/fitness", "Scalars:scalars", "generation")]
    assert logged[:4] == [0, 1, 2, 3]  # every generation flushed before the kill is there
    paths = [
        g for g, _ in values(chs, "/train/stage0/world/best", "LineStrips2D:strips", "generation")
    ]
    assert paths[:4] == [0, 1, 2, 3]


def test_replay_recording(tmp_path, strict):
    room = aemrs.Room.bundled(3)
    genome = np.random.default_rng(1).uniform(-1, 1, aemrs.GENOME_SIZE)
    ep = aemrs.rollout(genome, room, seed=11, index=2, steps=250)
    path = tmp_path / "replay.rrd"
    record_replay(ep, room, path=path, recording_id="replay-test")
    chs = chunks(path)
    assert {t for c in chs for t in c.timeline_names} == {"step"}
    robot = values(chs, "/replay/room/world/robot", "Points2D:positions", "step")
    assert [t for t, _ in robot] == list(range(251))
    np.testing.assert_array_equal(
        np.array([p for _, (p,) in robot]), ep.poses[:, :2].astype(np.float32)
    )
    sensors = values(chs, "/replay/sensors", "Scalars:scalars", "step")
    np.testing.assert_array_equal(np.array([v for _, v in sensors]), ep.sensors)
    rays = values(chs, "/replay/room/world/rays", "LineStrips2D:strips", "step")
    assert [t for t, _ in rays] == list(range(251))
    assert all(len(v) == 8 for _, v in rays[:250])
    # no readings at the final pose: the last rays are not left drawn where the robot was
    assert rays[250][1] == []
    actions = values(chs, "/replay/actions", "TextLog:text", "step")
    assert [t for t, _ in actions] == list(range(250))
    names = ("forward", "left 30", "right 30", "turn 180")
    assert [text.split(": ")[1] for _, (text,) in actions] == [names[a] for a in ep.actions]
    zones = values(chs, "/replay/room/world/zones", "SegmentationImage:buffer", "step")
    last = np.asarray(zones[-1][1], dtype=np.uint8).reshape(ep.zone_map.shape)
    np.testing.assert_array_equal(last, ep.zone_map + 1)
    coverage = values(chs, "/replay/coverage", "Scalars:scalars", "step")
    assert coverage[-1][1] == [ep.visited / ep.max_zones]
    bp = chunks(path, store=RrdReader(path).blueprints()[-1])
    ((_, timeline),) = values(bp, "/time_panel", "TimePanelBlueprint:timeline")
    assert timeline == ["step"]


def test_replay_robot_is_visible(tmp_path, strict):
    # Regression: eight reading labels piled up on the robot and hid it, the disc had no
    # colour of its own and at room scale the sensors were a few pixels; now the rays carry
    # no labels, the disc is coloured and a close-up view follows the robot.
    room = aemrs.Room.bundled(2)
    genome = np.random.default_rng(2).uniform(-1, 1, aemrs.GENOME_SIZE)
    ep = aemrs.rollout(genome, room, seed=5, index=0, steps=120)
    path = tmp_path / "replay.rrd"
    record_replay(ep, room, path=path)
    chs = chunks(path)
    assert not values(chs, "/replay/room/world/rays", "LineStrips2D:labels", "step")
    colors = values(chs, "/replay/room/world/robot", "Points2D:colors", "step")
    assert len(colors) == 121 and len({tuple(c) for _, c in colors}) == 1
    follow = values(chs, "/replay/room/world/follow", "Transform3D:translation", "step")
    np.testing.assert_allclose(
        np.array([t for _, (t,) in follow])[:, :2], ep.poses[:, :2], rtol=1e-6
    )
    ((_, flip),) = values(chs, "/replay/room/world/follow/eye", "Transform3D:scale")
    assert flip == [[1.0, -1.0, 1.0]]  # y up in the close-up too
    views = views_by_origin(path)
    assert "replay/room/world/follow/eye" in views
    half = visual_bounds(path, "replay/room/world/follow/eye")["x_range"][1]
    assert aemrs.ROBOT_RADIUS + aemrs.SENSOR_RANGE < half < room.size / 4


def test_recorder_needs_a_sink(tmp_path):
    with pytest.raises(aemrs.AemrsError, match="path="):
        RerunRecorder()
    with pytest.raises(aemrs.AemrsError, match="does not exist"):
        RerunRecorder(path=tmp_path / "missing" / "x.rrd")


def test_close_is_idempotent_and_finishes_file(tmp_path, strict):
    rec = RerunRecorder(path=tmp_path / "x.rrd")
    rec.close()  # never started: nothing written, no error
    rec = RerunRecorder(path=tmp_path / "y.rrd")
    try:
        train(tiny_config(generations=1), callbacks=[rec])
    finally:
        rec.close()
        rec.close()
    assert RrdReader(tmp_path / "y.rrd").store()  # has a footer: the file is complete


def test_missing_rerun_says_it_is_a_required_dependency_not_an_extra(monkeypatch):
    """rerun-sdk is required (pyproject's dependencies): its absence is a broken install."""
    monkeypatch.setitem(sys.modules, "rerun", None)
    with pytest.raises(aemrs.AemrsError, match="required dependency") as info:
        RerunRecorder(path="x.rrd")
    assert "extra" not in str(info.value)
    assert "pip install 'rerun-sdk>=0.41,<0.42'" in str(info.value)


def test_unreachable_viewer_is_refused_when_the_recorder_is_made(tmp_path):
    url = "rerun+http://127.0.0.1:9/proxy"
    with pytest.raises(aemrs.AemrsError, match=r"no rerun viewer at 127.0.0.1:9 within 2 s"):
        RerunRecorder(path=tmp_path / "x.rrd", connect=url)
    assert list(tmp_path.iterdir()) == []


def test_train_streams_to_a_running_viewer(tmp_path, viewer_url):
    res = ok("train", "--room", "1", "--generations", "2", *options(**TINY_GA, steps=50),
             "--test-rooms", "1", "--quiet", "--out", tmp_path / "run",
             "--rerun-connect", viewer_url)  # fmt: skip
    assert "| Room 1 |" in res.stdout and (tmp_path / "run" / "best.json").is_file()


def test_centre_reading_is_what_the_recording_shows(tmp_path, strict):
    """Under fitness="centre" the logged zones are the centre rule's, and replays score it."""
    cap = Capture()
    config = tiny_config(seed=3).replace(fitness="centre")
    with RerunRecorder(path=tmp_path / "train.rrd") as rec:
        train(config, out_dir=tmp_path / "run", callbacks=[rec, cap])
    chs = chunks(tmp_path / "train.rrd")
    for record in cap.records:
        ep = record.replay()
        assert ep.fitness_rule == "centre" and ep.fitness == record.best
        assert ep.max_zones == min(config.steps + 1, record.room.centre_zones)
        zones = dict(
            values(
                chs,
                f"/train/stage{record.stage}/world/zones",
                "SegmentationImage:buffer",
                "generation",
            )
        )
        image = np.asarray(zones[record.generation], dtype=np.uint8).reshape(ep.zone_map.shape)
        np.testing.assert_array_equal(image, ep.zone_map + 1)
        assert (ep.zone_map == 1).sum() == ep.visited <= config.steps + 1


def test_recording_test_views_are_named_per_room_not_per_label(tmp_path):
    """Test rooms a/x.toml and b/x.toml: two views with two names, both rows in the table."""
    specs = []
    for parent, n in (("a", 1), ("b", 3)):
        (tmp_path / parent).mkdir()
        (tmp_path / parent / "x.toml").write_text(aemrs.Room.bundled(n).to_toml())
        specs.append(str(tmp_path / parent / "x.toml"))
    config = tiny_config(generations=1).replace(test_rooms=tuple(specs))
    recorder = RerunRecorder(path=tmp_path / "train.rrd")
    try:
        train(config, callbacks=[recorder])
    finally:
        recorder.close()
    views = views_by_origin(tmp_path / "train.rrd")
    names = [views[f"test/room{r}"][1]["ViewBlueprint:display_name"][0] for r in (0, 1)]
    assert names == ["a/x.toml (test trial 0)", "b/x.toml (test trial 0)"]
    ((_, (table,)),) = values(chunks(tmp_path / "train.rrd"), "/test/table", "TextDocument:text")
    assert "| a/x.toml |" in table and "| b/x.toml |" in table


def test_train_rerun_with_a_broken_install_says_rerun_is_required(monkeypatch, tmp_path):
    from clirun import fails

    monkeypatch.setitem(sys.modules, "rerun", None)  # rerun-sdk missing: a broken install
    result = fails("train", "--generations", "1", "--out", tmp_path / "r", "--rerun",
                   tmp_path / "x.rrd", message="required dependency")  # fmt: skip
    assert "extra" not in result.stderr


def test_train_rerun_through_the_cli_records_the_run(tmp_path):
    run, rrd = tmp_path / "run", tmp_path / "out.rrd"
    res = ok("train", "--room", "2", "--generations", "3", "--seed", "5",
             *options(**TINY_GA, steps=150, test_rooms="1,3", test_trials=2),
             "--quiet", "--out", run, "--rerun", rrd)  # fmt: skip
    assert f"Recording: {rrd}" in res.stderr
    (store,) = RrdReader(rrd).recordings()
    assert store.application_id == "aemrs" and store.recording_id == "train-seed-5"
    chs = chunks(rrd)
    history = read_history(run / "history.csv")
    logged = values(chs, "/fitness", "Scalars:scalars", "generation")
    assert [g for g, _ in logged] == [row["generation"] for row in history] == [0, 1, 2]
    assert [v for _, v in logged] == [[r["best"], r["mean"], r["worst"]] for r in history]
    entities = {c.entity_path for c in chs}
    assert {"/train/stage0/world/best", "/test/room0/world/best", "/test/room1/world/best"} <= (
        entities
    )


@pytest.mark.parametrize(
    ("given", "changed"),
    [
        (["--trial", "2", "--steps", "150"], {"index": 2, "steps": 150}),
        (["--no-noise"], {"noise": False}),
        (["--noise", "--noise-model", "additive"], {"noise": True, "noise_model": "additive"}),
        (["--fitness", "footprint"], {"fitness": "footprint"}),
    ],
)
def test_replay_options_record_the_episode_rollout_gives(trained, tmp_path, given, changed):
    best = trained[0] / "run" / "best.json"
    genome, _ = aemrs.runs.load_genome(best)
    path = tmp_path / "r.rrd"
    res = ok("replay", best, "--room", "2", "--seed", "9", *given, "--rerun", path)
    # the run's steps and settings; trial 0; the given seed
    run = {"seed": 9, "index": 0, "steps": 300, "fitness": DEFAULT_FITNESS,
           "noise_model": DEFAULT_NOISE_MODEL}  # fmt: skip
    ep = aemrs.rollout(genome, aemrs.Room.bundled(2), **(run | changed))
    assert f"{100 * ep.fitness:.1f} % explored ({ep.visited} of {ep.max_zones} zones" in res.output
    chs = chunks(path)
    sensors = np.array([v for _, v in values(chs, "/replay/sensors", "Scalars:scalars", "step")])
    np.testing.assert_array_equal(sensors, ep.sensors)
    coverage = values(chs, "/replay/coverage", "Scalars:scalars", "step")
    assert coverage[-1][1] == [ep.visited / ep.max_zones]
    # ...and the option mattered: the default replay is another episode or reading
    default = aemrs.rollout(genome, aemrs.Room.bundled(2), **run)
    assert ep.fitness != default.fitness or ep.sensors.tobytes() != default.sensors.tobytes()
