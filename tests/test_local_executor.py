"""The local executor trains several runs at once: the same files, progress and Ctrl-C.

A run's GA step is Python on one core; the executor fills the others with more runs
(``--jobs``, default: as many as keep the cores busy). Whatever ``--jobs`` is, every run's
files are those of one run at a time (the wall times in ``history.csv`` aside).
"""

import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from aemrs import runs
from aemrs.evolve.callbacks import TrainCallback
from aemrs.experiments import sweep
from aemrs.experiments.executors import LocalExecutor
from aemrs.experiments.executors.local import concurrency
from aemrs.sim.errors import ConfigError
from clirun import TINY, fails, invoke, ok, options
from seams import interrupt_at
from test_sweep import tree

GRID = ["--case", "1", "--case", "2", "--seeds", "2", "--grid", "crossover=uniform,one-point"]


@pytest.mark.parametrize(
    ("runs_", "jobs", "threads", "cores", "want"),
    [
        (8, None, None, 2, (2, 1)),  # a run per core, each on its core
        (8, None, None, 4, (4, 1)),
        (1, None, None, 4, (1, None)),  # one run: alone, every core
        (3, 2, None, 4, (2, 2)),  # two at once, the cores shared
        (8, None, 2, 2, (1, 2)),  # threads that take every core: one at a time
        (8, None, 2, 4, (2, 2)),
        (8, 1, None, 4, (1, None)),  # one at a time: every core, as before
        (8, 3, 1, 2, (3, 1)),  # asked for: oversubscribed
        (0, None, None, 2, (1, None)),
    ],
)
def test_how_many_runs_at_once(runs_, jobs, threads, cores, want):
    assert concurrency(runs_, jobs=jobs, threads=threads, cores=cores) == want


@pytest.mark.parametrize("jobs", [0, -1, 1.5, True, "2"])
def test_bad_jobs_is_a_config_error(jobs):
    with pytest.raises(ConfigError, match="jobs: expected None or an integer >= 1"):
        LocalExecutor(jobs=jobs)


def test_bad_jobs_on_the_command_line_exit_2(tmp_path):
    fails("sweep", *GRID, *TINY, "--out", tmp_path / "s", "--jobs", "0", message="--jobs")
    fails("reproduce", "--seeds", "1", *TINY, "--out", tmp_path / "r", "--jobs", "x",
          message="--jobs")  # fmt: skip
    fails("sweep", *GRID, *TINY, "--out", tmp_path / "s", "--executor", "ray", "--jobs", "2",
          message="--jobs is for --executor local")  # fmt: skip
    assert not (tmp_path / "s").exists() and not (tmp_path / "r").exists()


@pytest.fixture(scope="module")
def one_at_a_time(tmp_path_factory):
    """The grid sweep, one run at a time (what the executor did before ``--jobs``)."""
    out = tmp_path_factory.mktemp("jobs") / "one"
    res = ok("sweep", *GRID, *TINY, "--out", out, "--quiet", "--jobs", "1")
    return out, res


@pytest.mark.parametrize("jobs", ["2", "3"])
def test_runs_at_once_write_the_files_of_one_at_a_time(one_at_a_time, tmp_path, jobs):
    out, res = one_at_a_time
    again = ok("sweep", *GRID, *TINY, "--out", tmp_path, "--quiet", "--jobs", jobs)
    assert again.stdout == res.stdout  # the summary table
    assert tree(tmp_path) == tree(out)


class _Log(TrainCallback):
    def __init__(self, key, events):
        self.key, self.events = key, events

    def on_start(self, config, *, resumed_from):
        self.events.append(("start", self.key, threading.current_thread().name))

    def on_finish(self, result):
        self.events.append(("finish", self.key, threading.current_thread().name))


def test_two_jobs_train_two_runs_at_once_in_plan_order(tmp_path):
    spec = sweep.SweepSpec(
        settings=tuple(
            (k, v) for k, v in {"population": 12, "elites": 2, "partners": 3, "generations": 3,
                                "steps": 200, "test_trials": 1}.items()
        ),
        cases=(2,), seeds=4,
    )  # fmt: skip
    planned = sweep.plan(spec)
    events: list[tuple[str, str, str]] = []
    ex = LocalExecutor(jobs=2)
    done = list(ex.run(planned, tmp_path, callbacks=lambda run: [_Log(run.key, events)]))
    assert sorted(r.key for r in done) == sorted(r.key for r in planned)
    starts = [k for what, k, _ in events if what == "start"]
    assert set(starts[:2]) == {planned[0].key, planned[1].key}  # started in plan order
    assert set(starts) == {r.key for r in planned}
    # the second run starts before the first ends, on another thread
    first_finish = next(i for i, e in enumerate(events) if e[0] == "finish")
    assert [e[0] for e in events[:2]] == ["start", "start"] and first_finish >= 2
    assert len({thread for _, _, thread in events}) == 2
    assert threading.current_thread().name not in {t for _, _, t in events}
    for run in planned:
        assert (tmp_path / run.key / runs.TABLE_CSV).is_file()


def test_ctrl_c_in_one_of_two_runs_stops_both_and_the_sweep_continues(one_at_a_time, tmp_path):
    out, _ = one_at_a_time
    with pytest.MonkeyPatch.context() as m:
        interrupt_at(m, 3)  # in one of the first two runs, the other under way
        res = invoke("sweep", *GRID, *TINY, "--out", tmp_path, "--quiet", "--jobs", "2")
    assert res.exit_code == 130 and "Traceback" not in res.output
    assert "Interrupted" in res.stderr
    assert not list(tmp_path.rglob("*.tmp")) and not (tmp_path / "summary.csv").exists()
    assert 0 < len(list(tmp_path.rglob(runs.CONFIG))) <= 2  # no third run started
    again = ok("sweep", *GRID, *TINY, "--out", tmp_path, "--quiet", "--jobs", "2")
    assert "run now" in again.stderr
    assert tree(tmp_path) == tree(out)


def test_a_failing_run_stops_the_other_and_is_raised(tmp_path, monkeypatch):
    train_module = sys.modules["aemrs.training.loop"]
    real, calls = train_module.test_genome, []

    def test_genome(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError("the first run's test fails")
        return real(*args, **kwargs)

    monkeypatch.setattr(train_module, "test_genome", test_genome)
    spec = sweep.SweepSpec(
        settings=(("population", 12), ("elites", 2), ("partners", 3), ("steps", 60),
                  ("test_trials", 1)),
        cases=(1,), seeds=3,
    )  # fmt: skip
    planned = sweep.plan(spec)
    with pytest.raises(RuntimeError, match="the first run's test fails"):
        list(LocalExecutor(jobs=2).run(planned, tmp_path))
    assert not list(tmp_path.rglob("*.tmp"))
    assert not (tmp_path / planned[2].key).exists()  # the third never started
    for run_dir in tmp_path.rglob(runs.CONFIG):
        runs.load_checkpoint(run_dir.parent / runs.CHECKPOINT)  # each started run is whole


SIGNAL = ["--case", "1", "--case", "2", "--seeds", "2",
          *options(population=24, elites=2, partners=5, generations=40, steps=300,
                   test_trials=1)]  # fmt: skip


def _generations(root: Path) -> list[int]:
    return [
        max(0, len(p.read_text().splitlines()) - 1) for p in root.rglob(runs.HISTORY) if p.is_file()
    ]


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_a_real_ctrl_c_stops_the_runs_under_way_and_the_sweep_resumes(tmp_path):
    out = tmp_path / "s"
    cmd = [sys.executable, "-m", "aemrs.cli", "sweep", *SIGNAL, "--out", str(out), "--jobs", "2"]
    proc = subprocess.Popen(  # SIGINT handled even when this test runs in the background
        cmd, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while sum(g > 1 for g in _generations(out)) < 2:  # both runs under way
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert time.monotonic() - sent < 10, "both runs stop at their next generation"
    assert "Traceback" not in err and "Interrupted" in err
    assert not list(out.rglob("*.tmp"))
    assert not (out / "summary.csv").exists()
    for config in out.rglob(runs.CONFIG):
        run_dir = config.parent
        if not (run_dir / runs.CHECKPOINT).exists():  # a run started just before the signal
            assert runs.read_history(run_dir / runs.HISTORY) == [], run_dir  # did nothing yet
            continue
        state, _ = runs.load_checkpoint(run_dir / runs.CHECKPOINT)
        assert state["next_generation"] > 0
    ok("sweep", *SIGNAL, "--out", out, "--quiet", "--jobs", "2")
    ok("sweep", *SIGNAL, "--out", tmp_path / "one", "--quiet", "--jobs", "1")
    assert tree(out) == tree(tmp_path / "one")


def test_a_study_with_runs_at_once_is_the_study_one_at_a_time(tmp_path):
    from test_interrupts import study_args, table_lines

    assert study_args(tmp_path)[0] == "study"
    fails(*study_args(tmp_path / "bad"), "--jobs", "0", message="--jobs")
    assert not (tmp_path / "bad").exists()
    ok(*study_args(tmp_path / "one"), "--jobs", "1")
    ok(*study_args(tmp_path / "two"), "--jobs", "2")
    assert table_lines(tmp_path / "two" / "f.md") == table_lines(tmp_path / "one" / "f.md")
    # every GA run's files (the ceiling's and CMA-ES's docs state their wall times)
    one, two = (
        {k: v for k, v in tree(tmp_path / d / "runs").items() if "/case" in k}
        for d in ("one", "two")
    )
    assert one and one == two
