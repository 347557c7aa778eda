"""PNG figures: they exist, have the expected size and are not blank."""

from __future__ import annotations

import csv
import struct
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from matplotlib.image import imread

import aemrs
from aemrs.cli.viz import figures as figures_cmd
from aemrs.cli.viz import replay as replay_cmd
from aemrs.evolve.config import GAConfig, Stage, TrainConfig
from aemrs.scoring import collect
from aemrs.sim.rooms import room_id
from aemrs.training.loop import train
from aemrs.viz import figures
from clirun import TINY_GA, ok, options


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def assert_not_blank(path: Path) -> np.ndarray:
    img = imread(path)[..., :3]
    assert img.std() > 0.05  # not a flat image
    dark = (img.max(axis=-1) < 0.25).mean()  # walls, text, lines
    assert 0.002 < dark < 0.5
    return img


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("fig") / "run"
    config = TrainConfig(
        schedule=(Stage(room="1", generations=3), Stage(room="2", generations=3)),
        ga=GAConfig(population=12, elites=2, partners=3),
        seed=2,
        steps=400,
        test_rooms=("1", "2", "3", "4"),
        test_trials=2,
    )
    train(config, out_dir=out)
    return out


def test_run_figures(run_dir):
    written = figures.write_run_figures(collect.read_run(run_dir))
    assert written == [run_dir / "figures" / "paths.png", run_dir / "figures" / "fitness.png"]
    paths, fitness = written
    assert png_size(paths) == (800, 2 * 430 + 30)  # 2 x 2 panels for 4 test rooms, title
    assert png_size(fitness) == (900, 480)
    img = assert_not_blank(paths)
    blue = (img[..., 2] > 0.5) & (img[..., 0] < 0.3) & (img[..., 1] < 0.3)  # the navy path
    assert blue.mean() > 0.001
    r, g, b, a = figures._VISITED
    visited = 1 - a * (1 - np.array([r, g, b]))  # the zone colour over white
    shaded = np.all(np.abs(img - visited) < 0.03, axis=-1)
    assert shaded.mean() > 0.002
    assert_not_blank(fitness)
    assert not list((run_dir / "figures").glob("*.tmp"))  # written atomically


def test_paths_are_the_tables_test_trials(run_dir, tmp_path):
    from aemrs.runs.run_dir import read_run_config

    panels = figures.test_panels(read_run_config(run_dir))
    with (run_dir / "table.csv").open() as fh:
        table = list(csv.DictReader(fh))
    assert [(label, seed) for label, _, seed in panels] == [
        (row["room"], int(row["test_seed"])) for row in table
    ]
    genome, _ = aemrs.runs.load_genome(run_dir / "best.json")
    a = figures.paths_figure(genome, panels[:1], tmp_path / "a.png", steps=400)
    b = figures.paths_figure(genome, panels[1:2], tmp_path / "b.png", steps=400)
    c = figures.paths_figure(genome, panels[:1], tmp_path / "c.png", steps=400)
    assert a.read_bytes() == c.read_bytes()  # deterministic
    assert a.read_bytes() != b.read_bytes()


def test_rooms_gallery(tmp_path):
    path = figures.rooms_gallery(tmp_path / "rooms.png")
    assert png_size(path) == (1200, 860)
    assert_not_blank(path)


def test_run_figures_are_drawn_from_the_record_alone(run_dir, tmp_path):
    # figures take data: once read, the run folder is not needed to draw its figures
    first = figures.write_run_figures(collect.read_run(run_dir), tmp_path / "a")
    copy = tmp_path / "run"
    copy.mkdir()
    for f in run_dir.iterdir():
        if f.is_file():
            (copy / f.name).write_bytes(f.read_bytes())
    record = collect.read_run(copy)
    for f in copy.iterdir():
        f.unlink()
    again = figures.write_run_figures(record, tmp_path / "b")
    assert [p.read_bytes() for p in again] == [p.read_bytes() for p in first]


def test_fitness_figure_needs_history(tmp_path):
    with pytest.raises(aemrs.AemrsError, match="empty history"):
        figures.fitness_figure([], tmp_path / "f.png")


def test_not_a_run_dir(tmp_path):
    with pytest.raises(aemrs.AemrsError, match=r"config\.json"):
        figures.write_run_figures(collect.read_run(tmp_path))


def test_missing_matplotlib_names_the_extra(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(aemrs.AemrsError, match=r"pip install 'aemrs\[figures\]'"):
        figures.rooms_gallery(tmp_path / "x.png")


def test_figures_command(run_dir, tmp_path):
    runner = CliRunner()
    res = runner.invoke(figures_cmd, [str(run_dir), "--gallery", str(tmp_path / "g.png")])
    assert res.exit_code == 0, res.output
    assert "paths.png" in res.output and "g.png" in res.output
    assert (tmp_path / "g.png").is_file()
    # --set draws another bundled set: the same picture as the API's for that set
    res = runner.invoke(figures_cmd, ["--gallery", str(tmp_path / "p.png"), "--set", "structured"])
    assert res.exit_code == 0, res.output
    want = figures.rooms_gallery(tmp_path / "want.png", room_set="structured")
    assert (tmp_path / "p.png").read_bytes() == want.read_bytes()
    assert (tmp_path / "p.png").read_bytes() != (tmp_path / "g.png").read_bytes()
    res = runner.invoke(figures_cmd, [])
    assert res.exit_code == 2 and "give a RUN folder" in res.output
    res = runner.invoke(figures_cmd, [str(tmp_path)])
    assert res.exit_code == 2
    assert "holds no run folder" in res.output and "Traceback" not in res.output


def test_replay_command(run_dir, tmp_path):
    from rerun.chunk import RrdReader

    runner = CliRunner()
    out = tmp_path / "replay.rrd"
    best = str(run_dir / "best.json")
    res = runner.invoke(replay_cmd, [best, "--room", "3", "--rerun", str(out)])
    assert res.exit_code == 0, res.output
    assert "Room 3, trial 0" in res.output and "the run's test seed" in res.output
    # the default replay is the run's test trial 0 in that room, with table.csv's test seed
    genome, doc = aemrs.runs.load_genome(best)
    with (run_dir / "table.csv").open() as fh:
        table = {row["room"]: row for row in csv.DictReader(fh)}
    seed = int(table["Room 3"]["test_seed"])
    assert seed == aemrs.sim.seeding.test_seed(doc["seed"], aemrs.Room.bundled(3))
    ep = aemrs.rollout(
        genome, aemrs.Room.bundled(3), seed=seed, index=0, steps=400,
        fitness=doc["config"]["fitness"], noise_model=doc["config"]["noise_model"],
    )  # fmt: skip
    assert f"{100 * ep.fitness:.1f} % explored" in res.output
    key = room_id(aemrs.Room.bundled(3))[:12]
    assert RrdReader(out).recordings()[0].recording_id == f"replay-Room-3-{key}-{seed}-0"
    res = runner.invoke(replay_cmd, [best, "--room", "3"])
    assert res.exit_code == 2 and "--rerun" in res.output
    res = runner.invoke(replay_cmd, [best, "--room", "9", "--rerun", str(out)])
    assert res.exit_code == 2 and "1..6" in res.output
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    res = runner.invoke(replay_cmd, [str(bad), "--rerun", str(out)])
    assert res.exit_code == 2 and "bad.json" in res.output and "format" in res.output


def test_run_figures_key_test_rooms_by_room_not_by_label(tmp_path, monkeypatch):
    """Test rooms a/x.toml and b/x.toml: each panel its own title and its own table note."""
    specs = []
    for parent, n in (("a", 1), ("b", 2)):
        (tmp_path / parent).mkdir()
        (tmp_path / parent / "x.toml").write_text(aemrs.Room.bundled(n).to_toml())
        specs.append(str(tmp_path / parent / "x.toml"))
    config = TrainConfig(
        schedule=(Stage(room="1", generations=1),),
        ga=GAConfig(population=12, elites=2, partners=3),
        steps=200,
        test_rooms=tuple(specs),
        test_trials=2,
    )
    result = train(config, out_dir=tmp_path / "run")
    seen = {}

    def paths_figure(genome, rooms, path, *, notes, **kw):
        seen["labels"] = [label for label, _, _ in rooms]
        seen["notes"] = notes
        return Path(path)

    monkeypatch.setattr(figures, "paths_figure", paths_figure)
    monkeypatch.setattr(figures, "fitness_figure", lambda h, path, **kw: Path(path))
    figures.write_run_figures(collect.read_run(tmp_path / "run"))
    assert seen["labels"] == ["a/x.toml", "b/x.toml"]
    assert seen["notes"] == [
        f"all 2 trials: {t.mean_pct:.1f} ± {t.std_pct:.1f} %" for t in result.tests
    ]
    assert len(set(seen["notes"])) == 2


def test_replays_of_two_rooms_with_one_file_name_are_two_recordings(run_dir, tmp_path):
    """The replay's recording id names the room by content: a/x.toml and b/x.toml differ."""
    from rerun.chunk import RrdReader

    ids = []
    for parent, n in (("a", 1), ("b", 2)):
        (tmp_path / parent).mkdir()
        room = tmp_path / parent / "x.toml"
        room.write_text(aemrs.Room.bundled(n).to_toml())
        out = tmp_path / f"{parent}.rrd"
        res = CliRunner().invoke(replay_cmd, [str(run_dir / "best.json"), "--room", str(room),
                                              "--seed", "7", "--rerun", str(out)])  # fmt: skip
        assert res.exit_code == 0, res.output
        ids.append(RrdReader(out).recordings()[0].recording_id)
    key = room_id(aemrs.Room.bundled(1))[:12]
    assert ids[0] == f"replay-x.toml-{key}-7-0" and ids[0] != ids[1]


def test_train_figures_through_the_cli_writes_the_run_figures(tmp_path):
    out = tmp_path / "run"
    res = ok("train", "--case", "2", "--generations", "2",
             *options(**TINY_GA, steps=200, test_rooms="1,2", test_trials=1),
             "--quiet", "--out", out, "--figures")  # fmt: skip
    written = [out / "figures" / "paths.png", out / "figures" / "fitness.png"]
    assert [ln for ln in res.stderr.splitlines() if ln.startswith("Figure: ")] == [
        f"Figure: {p}" for p in written
    ]
    assert png_size(written[0]) == (800, 430 + 30)  # 1 x 2 panels for 2 test rooms, title
    assert png_size(written[1]) == (900, 480)
    for path in written:
        assert_not_blank(path)
    # the same figures as `aemrs figures` makes of the run afterwards
    first = [p.read_bytes() for p in written]
    assert figures.write_run_figures(collect.read_run(out)) == written
    assert [p.read_bytes() for p in written] == first


def test_replay_streams_to_a_running_viewer(run_dir, viewer_url):
    res = ok("replay", run_dir / "best.json", "--rerun-connect", viewer_url)
    assert "Room 1, trial 0" in res.output and "% explored" in res.output
