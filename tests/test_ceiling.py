"""``aemrs ceiling``: the transfer matrix, its reuse, the boustrophedon, the CLI."""

import csv
import json

import numpy as np
import pytest

import aemrs
from aemrs import _core
from aemrs.experiments import ceiling as ceil
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room
from clirun import fails, invoke

pytest.importorskip("cma")

ROOMS = ("structured:1", "structured:4")
SMALL = {"episodes": 48, "seeds": 2, "steps": 50}

EMPTY = """schema = 1
name = "empty"
size = 2750.0
zones = 50

[start]
x = 55.0
y = 55.0
heading_deg = 0.0
"""


@pytest.fixture(scope="module")
def matrix(tmp_path_factory):
    out = tmp_path_factory.mktemp("ceiling")
    return out, ceil.ceiling(ROOMS, generalist=True, out_dir=out, **SMALL)


def test_matrix_rows_columns_and_own_room_cells(matrix):
    out, result = matrix
    assert result.labels == ("Room 1 (structured)", "Room 4 (structured)")
    assert [r.label for r in result.rows] == [
        "Room 1 (structured)",
        "Room 4 (structured)",
        ceil.GENERALIST,
    ]
    assert [r.trained for r in result.rows] == [("structured:1",), ("structured:4",), ROOMS]
    for row in result.rows:
        assert set(row.scores) == set(result.labels)
        assert all(len(v) == 2 for v in row.scores.values())
        assert [run.config.seed for run in row.runs] == [0, 1]
        label_of = dict(zip(result.specs, result.labels, strict=True))
        for i, run in enumerate(row.runs):  # a run's own test is the matrix's cell
            for spec, pct in run.scores.items():
                assert row.scores[label_of[spec]][i] == pct
    assert result.trained == 6
    lines = result.table.splitlines()
    assert lines[0] == "| trained on | test in Room 1 (structured) | test in Room 4 (structured) |"
    assert [ln.split(" | ")[0] for ln in lines[2:]] == [
        "| Room 1 (structured)", "| Room 4 (structured)", "| generalist (all 2)",
        "| paper, case 1 / case 2", "| best baseline", "| open-loop boustrophedon",
    ]  # fmt: skip
    assert lines[2].split(" | ")[1].startswith("**")  # own room in bold
    assert not lines[2].split(" | ")[2].startswith("**")
    assert "77 / 71" in lines[5] and "75 / 71" in lines[5]
    doc = (out / ceil.CEILING_MD).read_text(encoding="utf-8")
    assert "lower bound" in doc and result.table in doc
    with (out / ceil.CEILING_CSV).open(encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 3 * 2 + 4 * 2
    spec = [r for r in rows if r["kind"] == "specialist" and r["trained_on"] == "structured:4"]
    assert [float(r["mean_pct"]) for r in spec] == [
        pytest.approx(np.mean(result.rows[1].scores[lb])) for lb in result.labels
    ]


def test_a_second_call_reuses_every_run(matrix):
    out, first = matrix
    best = sorted(out.glob("*/*/s*/best.json"))
    assert len(best) == 6
    mtimes = [p.stat().st_mtime_ns for p in best]
    again = ceil.ceiling(ROOMS, generalist=True, out_dir=out, **SMALL)
    assert again.trained == 0
    assert not any(run.trained for row in again.rows for run in row.runs)
    assert [p.stat().st_mtime_ns for p in best] == mtimes
    assert again.table == first.table


def test_a_specialist_is_reused_by_a_matrix_of_other_rooms(matrix):
    out, first = matrix
    alone = ceil.ceiling(ROOMS[:1], out_dir=out, **SMALL)
    assert alone.trained == 0
    assert (
        alone.rows[0].scores["Room 1 (structured)"] == first.rows[0].scores["Room 1 (structured)"]
    )


def test_an_edited_room_file_is_a_new_run(tmp_path):
    room = tmp_path / "empty.toml"
    room.write_text(EMPTY, encoding="utf-8")
    kw = {"episodes": 24, "seeds": 1, "steps": 30, "out_dir": tmp_path / "out"}
    assert ceil.ceiling([str(room)], **kw).trained == 1
    assert ceil.ceiling([str(room)], **kw).trained == 0
    room.write_text(EMPTY.replace("x = 55.0", "x = 110.0"), encoding="utf-8")
    assert ceil.ceiling([str(room)], **kw).trained == 1
    assert len(list((tmp_path / "out").glob("empty-*"))) == 2


def test_boustrophedon_lanes_by_hand_and_deterministic():
    room = load_room("structured:1")  # 2750 mm, start (55, 55) facing east
    actions = ceil.boustrophedon(room, 1000)
    assert actions.dtype == np.int8 and actions.shape == (1000,)
    assert np.array_equal(actions, ceil.boustrophedon(room, 1000))
    lane = [0] * 48
    one = [
        *lane,
        1,
        1,
        1,
        0,
        0,
        1,
        1,
        1,
        *lane,
        2,
        2,
        2,
        0,
        0,
        2,
        2,
        2,
    ]  # 48 = (2750 - 27.5 - 55) // 55
    assert actions[: len(one)].tolist() == one
    assert actions.tolist() == (one * 10)[:1000]


def test_boustrophedon_covers_the_empty_room_as_counted(tmp_path):
    path = tmp_path / "empty.toml"
    path.write_text(EMPTY, encoding="utf-8")
    room = aemrs.Room.load(path)
    actions = ceil.boustrophedon(room, 1000)
    ep = aemrs.rollout_actions(actions, room, fitness="centre")
    # start + 17 lanes x (48 + 2 steps) + the 18th lane's 48 steps, no wall hit
    assert ep.visited == 1 + 17 * 50 + 48
    assert ep.poses[-1].tolist() == [55.0, 55.0 + 17 * 110.0, np.pi]
    # under footprint two zone rows per lane, no overlap (tests/test_core.py's lawn-mower)
    assert aemrs.rollout_actions(actions, room, fitness="footprint").fitness == 0.72


def test_boustrophedon_cell_is_rollout_actions(matrix):
    _, result = matrix
    for spec, label in zip(result.specs, result.labels, strict=True):
        room = load_room(spec)
        ep = aemrs.rollout_actions(ceil.boustrophedon(room, 50), room, fitness="centre")
        assert result.boustrophedon[label] == 100.0 * ep.fitness


def test_best_baseline_is_the_best_of_the_baselines(matrix):
    _, result = matrix
    from aemrs.scoring.trials import test_baseline

    for spec, label in zip(result.specs, result.labels, strict=True):
        means = {
            name: np.mean(
                [
                    test_baseline(name, [spec], trials=10, seed=s, steps=50, fitness="centre",
                                  noise_model="additive-all")[0].mean_pct
                    for s in (0, 1)
                ]
            )
            for name in aemrs.BASELINES
        }  # fmt: skip
        name, values = result.baseline[label]
        assert name == max(means, key=lambda n: means[n])
        assert np.mean(values) == pytest.approx(means[name])


def test_bad_settings_fail_before_anything_runs(tmp_path):
    with pytest.raises(ConfigError, match="cma episodes"):
        ceil.ceiling(ROOMS, episodes=10, out_dir=tmp_path / "a")
    with pytest.raises(ConfigError, match="seeds"):
        ceil.ceiling(ROOMS, seeds=0, out_dir=tmp_path / "a")
    with pytest.raises(ConfigError, match="cma episodes"):  # the generalist's generation: 48
        ceil.ceiling(ROOMS, episodes=30, generalist=True, out_dir=tmp_path / "a")
    for d in ("x", "y"):
        (tmp_path / d).mkdir()
        (tmp_path / d / "r.toml").write_text(EMPTY, encoding="utf-8")
    with pytest.raises(ConfigError, match=r"labelled 'r\.toml'"):
        ceil.ceiling([str(tmp_path / "x/r.toml"), str(tmp_path / "y/r.toml")], out_dir=None)
    assert not (tmp_path / "a").exists()


def test_growth_reuses_the_matrix_runs(matrix):
    out, first = matrix
    g = ceil.growth("structured:1", budgets=(24, 48), seeds=2, steps=50, out_dir=out)
    assert g.trained == 2  # 48 is the matrix's budget
    assert g.scores[48] == first.rows[0].scores["Room 1 (structured)"]
    assert g.table.splitlines()[2].startswith("| 24 | 1 |")
    assert g.table.splitlines()[3].startswith("| 48 | 2 |")
    assert len(list(out.glob("growth-structured-1-*.md"))) == 1
    # every seed, their median and max; no t-interval over two seeds
    v = g.scores[24]
    assert f"| {np.median(v):.1f} [max {max(v):.1f}] | {v[0]:.1f}, {v[1]:.1f} |" in g.table
    assert "±" not in g.table
    (table,) = out.glob("growth-structured-1-*.csv")
    rows = list(csv.DictReader(table.open()))
    assert [float(rows[0][k]) for k in ("median_pct", "max_pct", "mean_pct")] == [
        float(np.median(v)), max(v), float(np.mean(v)),
    ]  # fmt: skip


def test_the_documents_state_the_runs_settings_in_one_sentence(matrix):
    out, result = matrix
    doc = ceil.ceiling_document(result)
    sentence = (
        "CMA-ES (population 24, sigma0 0.5, start uniform in ±1), {}, seeds 0..1; fitness "
        "reading centre, noise additive-all, 50 steps, a candidate's fitness the mean of 1 "
        "episode(s) per training room, 10 test trials per room and seed"
    )
    budget = sentence.format("a budget of 48 episodes per run")
    assert f"Settings: {budget}: a specialist runs 2 CMA generations of 24 candidates (48 " \
        "episodes), the generalist 1 of 24 x 2 rooms.\n" in doc  # fmt: skip
    assert doc.endswith(f"aemrs {aemrs.__version__}, model version {_core.MODEL_VERSION}.\n")
    ceil.growth("structured:4", budgets=(48,), seeds=2, steps=50, out_dir=out, command="x y")
    (grown,) = out.glob("growth-structured-4-*.md")
    text = grown.read_text(encoding="utf-8")
    assert f"Settings: {sentence.format('each budget below')}.\n" in text
    assert text.endswith("\n\nCommand: `x y`\n")


def test_cli_prints_the_matrix_and_reuses(matrix):
    out, first = matrix
    args = ("ceiling", "--rooms", "1,4", "--set", "structured", "--episodes", 48, "--seeds", 2,
            "--steps", 50, "--generalist", "--out", out)  # fmt: skip
    result = invoke(*args)
    assert result.exit_code == 0, result.output
    assert result.stdout == first.table
    assert "0 run(s) optimised now" in result.stderr
    assert "reused" in result.stderr
    quiet = invoke(*args, "--quiet")
    assert quiet.stderr.count("\n") == 1
    growth = invoke("ceiling", "--growth", "structured:1", "--budgets", "48", "--seeds", 2,
                    "--steps", 50, "--out", out, "--quiet")  # fmt: skip
    assert growth.exit_code == 0, growth.output
    assert "| 48 | 2 |" in growth.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--budgets", "48"), "--budgets: only with --growth"),
        (("--growth", "1", "--rooms", "2"), "drop --rooms"),
        (("--growth", "1", "--budgets", "1,x"), "--budgets 1,x: expected episode counts"),
        (("--rooms", "9"), "--rooms: room 9"),
        (("--rooms", "1", "--episodes", "5"), "cma episodes"),
        (("--seeds", "0"), "--seeds"),
        (("--noise-model", "loud"), "--noise-model"),
    ],
)
def test_cli_bad_options_one_line_exit_2(tmp_path, args, message):
    fails("ceiling", "--out", tmp_path / "o", *args, message=message)
    assert not (tmp_path / "o").exists()


def test_cli_episode_options_reach_the_runs(tmp_path):
    """--fitness, --noise/--no-noise, --test-trials, --trials, --threads: each run's settings."""
    base = ("ceiling", "--rooms", "1", "--seeds", 1, "--steps", 40, "--quiet")
    for given, want in (
        (("--fitness", "footprint", "--no-noise", "--test-trials", 2, "--threads", 1,
          "--episodes", 24), {"fitness": "footprint", "noise": False, "test_trials": 2}),
        (("--noise", "--threads", 2, "--episodes", 24), {"noise": True}),
        (("--trials", 2, "--episodes", 48), {"trials": 2}),
    ):  # fmt: skip
        out = tmp_path / str(len(given))
        res = invoke(*base, *given, "--out", out)
        assert res.exit_code == 0, res.output
        (settings,) = out.rglob("config.json")
        config = json.loads(settings.read_text())["config"]
        assert {k: config[k] for k in want} == want
    # threads change nothing: the same matrix with 1 and 2 threads
    one = invoke(*base, "--episodes", 24, "--threads", 1, "--out", tmp_path / "t1").stdout
    assert one == invoke(*base, "--episodes", 24, "--threads", 2, "--out", tmp_path / "t2").stdout
