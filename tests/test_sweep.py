"""``aemrs sweep``: the plan, the spec file, the summary, resuming, and the Ray executor.

The Ray tests start one local Ray instance bound to 127.0.0.1 (dashboard and usage
reporting off); Ray is a dev dependency (``pip install -e ".[dev]"``), never skipped.
"""

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from aemrs import runs
from aemrs.evolve.options import SETTINGS, build_config
from aemrs.experiments import sweep
from aemrs.experiments.executors import LocalExecutor
from aemrs.sim.rooms import bundled_spec
from clirun import TINY, TINY_CASE2, TINY_GA, fails, invoke, ok, options
from seams import on_evaluations

GRID = ["--case", "1", "--case", "2", "--seeds", "2", "--grid", "crossover=uniform,one-point"]


def without_timings(path):
    """A run file's content with the wall-time fields (history ``seconds``) left out."""
    if path.name == runs.HISTORY:
        rows = list(csv.DictReader(path.open()))
        return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]
    if path.name == runs.CHECKPOINT:
        state, arrays = runs.load_checkpoint(path)  # no timings: the history is in history.csv
        return state, {k: v.tobytes() for k, v in sorted(arrays.items())}
    return path.read_bytes()


def tree(root):
    """Every file below ``root`` (relative path -> content without timings)."""
    root = Path(root)
    return {
        p.relative_to(root).as_posix(): without_timings(p)
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def snapshot(root):
    return {p: p.stat().st_mtime_ns for p in Path(root).rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The grid sweep with the local executor (through the CLI)."""
    out = tmp_path_factory.mktemp("sweep") / "ref"
    res = ok("sweep", *GRID, *TINY, "--out", out, "--quiet")
    return out, res


def test_the_layout_and_the_summary(reference):
    out, res = reference
    cells = ("uniform", "one-point")
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [*cells, "summary.csv", "summary.md", "summary.png", "sweep.toml"]
    )
    for cell in cells:
        assert sorted(p.name for p in (out / cell).iterdir()) == [
            "case1-s0", "case1-s1", "case2-s0", "case2-s1",
        ]  # fmt: skip
    doc = json.loads((out / "one-point" / "case2-s1" / runs.CONFIG).read_text())
    assert doc["config"]["ga"]["crossover"] == "one-point" and doc["seed"] == 1
    assert doc["config"]["case"] == 2 and doc["config"]["ga"]["population"] == 12
    md = (out / "summary.md").read_text()
    assert res.stdout == md
    assert "| room | uniform case1 | uniform case2 | one-point case1 | one-point case2 |" in md
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert len(rows) == 4 * 7  # 4 cells x (6 rooms + the average)
    # mean ± 95 % CI over the seeds, from the runs' own tables (scipy's t quantile)
    from scipy import stats

    row = next(
        r for r in rows if r["cell"] == "one-point" and r["experiment"] == "case1"
        and r["room"] == "Room 4"
    )  # fmt: skip
    values = [
        float(next(t for t in csv.DictReader((out / "one-point" / f"case1-s{s}" /
              runs.TABLE_CSV).open()) if t["room"] == "Room 4")["mean_pct"])
        for s in (0, 1)
    ]  # fmt: skip
    assert float(row["mean_pct"]) == pytest.approx(np.mean(values))
    half = stats.t.ppf(0.975, 1) * stats.sem(values)
    assert float(row["ci95_pct"]) == pytest.approx(half)
    assert row["crossover"] == "one-point" and row["seeds"] == "2"


def test_a_run_dir_is_what_train_writes(reference, tmp_path):
    out, _ = reference
    ok("train", "--case", "2", "--seed", "1", "--crossover", "one-point", *TINY_CASE2,
       "--out", tmp_path / "t", "--quiet")  # fmt: skip
    assert tree(tmp_path / "t") == tree(out / "one-point" / "case2-s1")


def test_the_spec_file_round_trips_and_runs_the_same_sweep(reference, tmp_path):
    out, _ = reference
    spec = sweep.SweepSpec.from_toml(out / "sweep.toml")
    assert sweep.SweepSpec.from_toml(out / "sweep.toml").to_toml() == spec.to_toml()
    assert spec.cases == (1, 2) and spec.seeds == 2
    assert dict(spec.grid) == {"crossover": ("uniform", "one-point")}
    assert dict(spec.settings)["population"] == 12
    ok("sweep", out / "sweep.toml", "--out", tmp_path / "again", "--quiet")
    assert tree(tmp_path / "again") == tree(out)
    fails(
        "sweep", out / "sweep.toml", "--seeds", "3", "--out", tmp_path / "x", message=""
    )  # fmt: skip  (a usage error: the file holds the settings)


def test_sweep_has_every_train_setting_option():
    from aemrs.cli import sweep_command, train_command

    train = {p.name for p in train_command.params}
    swept = {p.name for p in sweep_command.params}
    not_settings = {"seed", "out", "resume", "start_from", "quiet", "threads", "rerun_path",
                    "rerun_spawn", "rerun_connect", "figures", "case", "schedule"}  # fmt: skip
    assert train - not_settings <= swept
    assert train - not_settings == {s.name for s in SETTINGS if s.sweep}
    assert {"cases", "schedules", "grid", "seeds", "first_seed", "executor", "ray_address"} <= swept
    out = invoke("sweep", "--help").output
    assert "--grid KEY=V1,V2,..." in out and "--ray-address" in out


def test_plan_order_and_configs():
    spec = sweep.SweepSpec(
        settings=(("population", 12), ("elites", 2), ("partners", 3), ("generations", 2)),
        cases=(1, 2),
        grid=(("fitness", ("centre", "footprint")),),
        seeds=(3, 5),
    )
    planned = sweep.plan(spec)
    assert [r.key for r in planned] == [
        f"{f}/case{c}-s{s}" for f in ("centre", "footprint") for s in (3, 5) for c in (1, 2)
    ]
    run = planned[1]
    assert run.config == build_config(
        case=2, generations=6, ga={"population": 12, "elites": 2, "partners": 3}, seed=3,
        fitness="centre",
    )  # fmt: skip
    schedules = sweep.plan(sweep.SweepSpec(schedules=("4:2", "5:2,6:2"), seeds=1))
    assert [r.key for r in schedules] == ["schedule1-s0", "schedule2-s0"]
    assert sweep.plan(sweep.SweepSpec(settings=(("room", "3"),)))[0].key == "run-s0"


def test_rerunning_a_finished_sweep_does_no_work(reference, monkeypatch):
    out, res = reference
    import aemrs.experiments.planned as sweep_module  # run_one trains

    def no_training(*args, **kwargs):
        raise AssertionError("a finished run was trained again")

    monkeypatch.setattr(sweep_module, "train", no_training)
    runs_before = {p: t for p, t in snapshot(out).items() if "case" in p.parent.name}
    again = ok("sweep", *GRID, *TINY, "--out", out)
    assert again.stdout == res.stdout
    assert "8 runs (0 run now, 8 already done)" in again.stderr
    assert {p: t for p, t in snapshot(out).items() if p in runs_before} == runs_before


def test_an_interrupted_sweep_resumes_to_the_same_result(reference, tmp_path, monkeypatch):
    out, _ = reference
    train_module = sys.modules["aemrs.training.loop"]
    real, tests = train_module.test_genome, []

    def test_genome(*args, **kwargs):
        tests.append(1)
        if len(tests) == 2:  # the second run's test
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    with monkeypatch.context() as m:
        m.setattr(train_module, "test_genome", test_genome)
        res = invoke("sweep", *GRID, *TINY, "--out", tmp_path, "--quiet")
    assert res.exit_code == 130 and "Traceback" not in res.output
    assert "Interrupted" in res.stderr
    assert not list(tmp_path.rglob("*.tmp")) and not (tmp_path / "summary.csv").exists()
    started = [p.parent for p in tmp_path.rglob(runs.CONFIG)]
    assert 0 < len(started) < 8
    again = ok("sweep", *GRID, *TINY, "--out", tmp_path, "--quiet")
    assert "run now" in again.stderr
    assert tree(tmp_path) == tree(out)


def test_the_spec_is_canonical():
    a = sweep.SweepSpec(settings=(("steps", 60), ("mutation-rate", 0.1)), seeds=2)
    b = sweep.SweepSpec(settings=(("mutation_rate", 0.1), ("steps", 60)), seeds=2)
    assert a == b and dict(a.settings) == {"mutation_rate": 0.1, "steps": 60}
    assert sweep.plan(a)[0].config.ga.mutation_rate == 0.1
    spec = sweep.SweepSpec(
        settings=(("noise", False), ("test_rooms", "1,2"), ("elites", 2), ("partners", 3)),
        schedules=("4:2",),
        grid=(("fitness", ("centre", "footprint")), ("population", (20, 30))),
        seeds=(3, 7),
    )
    text = spec.to_toml()
    assert "noise = false" in text and "seeds = [3, 7]" in text
    assert [k for k, _ in spec.grid] == ["fitness", "population"]  # the grid keeps its order
    assert sweep.SweepSpec.from_mapping(__import__("tomllib").loads(text), where="x") == spec
    assert [r.key for r in sweep.plan(spec)][:3] == [
        "centre,20/schedule1-s3", "centre,20/schedule1-s7", "centre,30/schedule1-s3",
    ]  # fmt: skip


def test_the_spec_file_may_name_the_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.toml").write_text(
        'out = "here"\nseeds = 1\nroom = "2"\npopulation = 12\nelites = 2\npartners = 3\n'
        'generations = 1\nsteps = 30\ntest_trials = 1\ntest_rooms = "2"\n'
    )
    res = ok("sweep", "spec.toml", "--quiet")
    assert (tmp_path / "here" / "run-s0" / runs.TABLE_CSV).is_file()
    assert "| Room 2 |" in res.stdout
    doc = json.loads((tmp_path / "here" / "run-s0" / runs.CONFIG).read_text())
    assert doc["config"]["schedule"] == [{"room": bundled_spec(2), "generations": 1}]


def test_the_sweep_progress_lines_off_a_terminal():
    import io

    from aemrs.viz.progress import SweepProgress

    buf = io.StringIO()
    bar = SweepProgress(buf, interval=0.0)
    bar.start(total=3, done=1)
    bar.advance("a/case1-s0")
    bar.advance("a/case2-s0")
    bar.close()
    lines = buf.getvalue().splitlines()
    assert lines[0] == "sweep: 1/3 runs done, 2 to run"
    assert lines[1].startswith("sweep: 2/3 runs done (last: a/case1-s0), ") and "left" in lines[1]
    assert lines[2].startswith("sweep: 3/3 runs done (last: a/case2-s0), done in ")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--grid", "popsize=10,20"], "popsize"),
        (["--grid", "population=12,abc"], "population"),
        (["--grid", "mutation-rate=0.1,2"], "--grid mutation-rate: '2': 2.0 is not in the range"),
        (["--grid", "seed=1,2"], "'seed'"),
        (["--grid", "case=1,2"], "'case'"),
        (["--grid", "crossover=uniform,uniform"], "crossover"),
        (["--grid", "crossover=uniform", "--grid", "crossover=one-point"], "crossover"),
        (["--grid", "steps=0,10"], "steps"),
        (["--grid", "population"], "--grid population"),
        (["--grid", "population=12", "--population", "12"], "population"),
    ],
)
def test_bad_grid_keys_and_values_exit_2_before_any_run(tmp_path, args, message):
    out = tmp_path / "s"
    fails("sweep", *TINY, *args, "--out", out, "--quiet", message=message)
    assert not out.exists()


def test_a_bad_spec_file_names_the_field(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text('seeds = 2\npopsize = 3\n[grid]\ncrossover = ["uniform"]\n')
    fails("sweep", spec, "--out", tmp_path / "s", message="popsize")
    spec.write_text('seeds = 2\n[grid]\nfitness = ["centre", "area"]\n')
    fails("sweep", spec, "--out", tmp_path / "s", message="fitness")
    assert not (tmp_path / "s").exists()


def test_another_sweep_in_the_folder_is_refused(reference, tmp_path):
    out, _ = reference
    before = snapshot(out)
    three = [a if a != "2" or GRID[i - 1] != "--seeds" else "3" for i, a in enumerate(GRID)]
    fails("sweep", *three, *TINY, "--out", out, message="another sweep")
    assert snapshot(out) == before


def test_ray_missing_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    fails("sweep", *TINY, "--executor", "ray", "--out", tmp_path / "s", message="aemrs[ray]")
    assert not (tmp_path / "s").exists()


# --------------------------------------------------------------------------- Ray


@pytest.fixture(scope="module")
def ray_local():
    import ray

    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    if ray.is_initialized():  # pragma: no cover
        ray.shutdown()
    ray.init(
        address="local",
        num_cpus=2,
        include_dashboard=False,
        _node_ip_address="127.0.0.1",
        log_to_driver=False,
        configure_logging=False,
    )
    yield ray
    ray.shutdown()


def test_ray_gives_the_same_sweep_as_local(reference, ray_local, tmp_path):
    out, res = reference
    got = ok("sweep", *GRID, *TINY, "--out", tmp_path, "--executor", "ray", "--quiet")
    assert got.stdout == res.stdout
    assert tree(tmp_path) == tree(out)


CMA_SWEEP = ["--strategy", "cma-es", "--rooms", "1,4", "--test-rooms", "2", "--episodes", "48",
             "--popsize", "8", "--steps", "40", "--test-trials", "2", "--first-seed", "2",
             "--quiet"]  # fmt: skip
"""A CMA-ES run as ``aemrs sweep`` plans it: 3 generations of 8 candidates in rooms 1 and 4."""


def test_a_cmaes_run_through_sweep_on_ray_equals_the_local_one(ray_local, tmp_path):
    """``aemrs sweep --strategy cma-es``: both executors give the same files, bit for bit."""
    from aemrs.evolve.cma import CmaConfig

    local = ok("sweep", *CMA_SWEEP, "--out", tmp_path / "local")
    ray = ok("sweep", *CMA_SWEEP, "--out", tmp_path / "ray", "--executor", "ray")
    assert ray.stdout == local.stdout
    assert tree(tmp_path / "ray") == tree(tmp_path / "local")
    run = tmp_path / "ray" / "cma-es-s2"
    assert json.loads((run / runs.CONFIG).read_text())["strategy"] == "cma-es"
    assert runs.read_config(run) == CmaConfig(
        seed=2, rooms=("paper:1", "paper:4"), test_rooms=("paper:2",),  # the default set
        episodes=48, popsize=8, steps=40, test_trials=2,
    )  # fmt: skip
    history = list(csv.DictReader((run / runs.HISTORY).open()))
    assert len(history) == 3  # 48 episodes // (8 candidates x 2 rooms)
    again = ok("sweep", *CMA_SWEEP, "--out", tmp_path / "ray", "--executor", "ray")
    assert "(0 run now, 1 already done)" in again.stderr  # finished: kept as it is


CEILING = ["--rooms", "1,4", "--generalist", "--episodes", "48", "--seeds", "2", "--steps",
           "40", "--test-trials", "1", "--quiet"]  # fmt: skip
"""A tiny ceiling: 2 specialists and a generalist, 2 seeds each (6 CMA-ES runs)."""


def test_a_ceiling_on_ray_or_one_run_at_a_time_equals_the_local_one(ray_local, tmp_path):
    """The ceiling's CMA-ES runs are a sweep's planned runs: any executor, the same files."""
    local = ok("ceiling", *CEILING, "--out", tmp_path / "local")
    ray = ok("ceiling", *CEILING, "--out", tmp_path / "ray", "--executor", "ray")
    one = ok("ceiling", *CEILING, "--out", tmp_path / "one", "--jobs", "1")
    assert ray.stdout == local.stdout == one.stdout
    assert "6 run(s) optimised now" in ray.stderr

    def files(root):  # ceiling.md names its folder and states its wall time
        return {k: v for k, v in tree(root).items() if k != "ceiling.md"}

    assert files(tmp_path / "ray") == files(tmp_path / "local") == files(tmp_path / "one")
    again = ok("ceiling", *CEILING, "--out", tmp_path / "ray", "--executor", "ray")
    assert "0 run(s) optimised now" in again.stderr and again.stdout == local.stdout
    fails("ceiling", *CEILING, "--ray-address", "auto", "--out", tmp_path / "x",
          message="--ray-address needs --executor ray")  # fmt: skip


def _parent(pid: int) -> int:
    stat = Path(f"/proc/{pid}/stat").read_text()
    return int(stat.rsplit(")", 1)[1].split()[1])


def _descends_from(pid: int, ancestor: int) -> bool:
    while pid > 1:
        if pid == ancestor:
            return True
        try:
            pid = _parent(pid)
        except OSError:
            return False
    return False


def _task_processes():
    """PIDs of the Ray workers this test process started that run a task (ray::aemrs_run...).

    Only this process's own Ray instance (its raylet forks the workers) is looked at: Ray
    workers of anything else on the machine are never touched.
    """
    found = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                cmd = (d / "cmdline").read_bytes()
            except OSError:
                continue
            if cmd.startswith(b"ray::aemrs_run") and _descends_from(int(d.name), os.getpid()):
                found.append(int(d.name))
    return found


def test_the_kill_test_sees_only_its_own_ray_workers(tmp_path):
    # a process titled like a Ray task but not started by this test (orphaned: its parent,
    # a subshell, exits) is not one to kill; one of this test's children is
    pidfile = tmp_path / "pid"
    subprocess.run(["bash", "-c", f"(exec -a ray::aemrs_run sleep 60 & echo $! > {pidfile})"],
                   check=True)  # fmt: skip
    own = subprocess.Popen(["bash", "-c", "exec -a ray::aemrs_run sleep 60"])
    stranger = int(pidfile.read_text())
    try:
        deadline = time.monotonic() + 10
        while not Path(f"/proc/{own.pid}/cmdline").read_bytes().startswith(b"ray::"):
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert Path(f"/proc/{stranger}/cmdline").read_bytes().startswith(b"ray::aemrs_run")
        found = _task_processes()
        assert own.pid in found and stranger not in found
    finally:
        own.kill()
        own.wait()
        os.kill(stranger, signal.SIGKILL)


SLOW = ["--case", "2", "--seeds", "3", "--population", "40", "--elites", "4", "--partners", "5",
        "--generations", "60", "--steps", "1000", "--test-trials", "2"]  # fmt: skip


@pytest.mark.skipif(not Path("/proc/self/cmdline").exists(), reason="needs /proc")
def test_a_killed_ray_worker_is_retried_with_the_same_result(ray_local, tmp_path):
    from aemrs.experiments.executors import RayExecutor

    spec = sweep.SweepSpec(
        settings=(("population", 40), ("elites", 4), ("partners", 5), ("generations", 60),
                  ("steps", 1000), ("test_trials", 2)),
        cases=(2,), seeds=3,
    )  # fmt: skip
    local = sweep.sweep(spec, out_dir=tmp_path / "local", executor=LocalExecutor(threads=1))
    killed = []
    stop = threading.Event()

    def killer():
        while not stop.is_set() and not killed:
            for pid in _task_processes():
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                break
            time.sleep(0.005)

    thread = threading.Thread(target=killer, daemon=True)
    thread.start()
    try:
        got = sweep.sweep(spec, out_dir=tmp_path / "ray", executor=RayExecutor(threads=1))
    finally:
        stop.set()
        thread.join()
    assert killed, "no Ray worker of this test was running a task to kill"
    assert got.table == local.table
    assert tree(tmp_path / "ray") == tree(tmp_path / "local")


def test_ray_resumes_an_interrupted_local_sweep(reference, ray_local, tmp_path, monkeypatch):
    out, _ = reference
    train_module = sys.modules["aemrs.training.loop"]
    real_evolve, started = train_module._evolve, []

    def evolve(*args, **kwargs):  # each run's evaluations are counted from 0
        started.append(0)
        return real_evolve(*args, **kwargs)

    def hook(_):
        if len(started) == 2:  # the second run (case 2, seed 0)
            started[-1] += 1
            if started[-1] == 2:  # its generation 1 (generation 0 is one evaluation)
                raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(train_module, "_evolve", evolve)
        on_evaluations(m, hook)  # counts one run's evaluations: one run at a time
        res = invoke("sweep", *GRID, *TINY, "--out", tmp_path, "--quiet", "--jobs", "1")
    assert res.exit_code == 130
    ckpt = tmp_path / "uniform" / "case2-s0" / runs.CHECKPOINT
    assert runs.load_checkpoint(ckpt)[0]["next_generation"] == 1  # unfinished, resumable
    ok("sweep", *GRID, *TINY, "--out", tmp_path, "--executor", "ray", "--quiet")
    assert tree(tmp_path) == tree(out)


def test_ctrl_c_on_ray_exits_130_and_the_same_command_continues(
    reference, ray_local, tmp_path, monkeypatch
):
    out, _ = reference
    import aemrs.experiments.executors.ray as executors

    real = executors.write_files
    written = []

    def write_files(run_dir, files):
        if len(written) == 3:  # Ctrl-C while the driver collects the fourth run
            raise KeyboardInterrupt
        written.append(run_dir)
        real(run_dir, files)

    with monkeypatch.context() as m:
        m.setattr(executors, "write_files", write_files)
        res = invoke("sweep", *GRID, *TINY, "--out", tmp_path, "--executor", "ray", "--quiet")
    assert res.exit_code == 130 and "Traceback" not in res.output
    assert "Interrupted" in res.stderr
    assert not list(tmp_path.rglob("*.tmp")) and not (tmp_path / "summary.csv").exists()
    assert len(list(tmp_path.rglob(runs.TABLE_CSV))) == 3
    ok("sweep", *GRID, *TINY, "--out", tmp_path, "--executor", "ray", "--quiet")
    assert tree(tmp_path) == tree(out)


def test_reproduce_on_ray_is_the_same(ray_local, tmp_path):
    args = ["reproduce", "--seeds", "2", "--fitness", "centre", *TINY, "--quiet"]
    local = ok(*args, "--out", tmp_path / "local")
    got = ok(*args, "--out", tmp_path / "ray", "--executor", "ray", "--ray-address", "auto")
    assert got.stdout == local.stdout
    assert tree(tmp_path / "ray") == tree(tmp_path / "local")


def test_a_dead_workers_task_folder_is_removed(tmp_path, monkeypatch):
    import subprocess
    import tempfile

    from aemrs.experiments.executors import ray as executors

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # reaped: its pid names no process now
    (tmp_path / f"aemrs-run-{dead.pid}-abc").mkdir()
    (tmp_path / f"aemrs-run-{os.getppid()}-abc").mkdir()  # a live process's
    (tmp_path / "aemrs-run-other").mkdir()  # not a task folder
    executors._remove_dead_dirs()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [f"aemrs-run-{os.getppid()}-abc", "aemrs-run-other"]
    )


# --------------------------------------------------------------------- identity by content

SMALL = (("room", "1"), ("generations", 1), ("population", 12), ("elites", 2),
         ("partners", 3), ("steps", 60), ("test_trials", 2))  # fmt: skip


def two_rooms_one_name(tmp_path):
    """``a/x.toml`` (room 1) and ``b/x.toml`` (room 2): two rooms, one file name."""
    specs = []
    for parent, n in (("a", 1), ("b", 2)):
        (tmp_path / parent).mkdir()
        path = tmp_path / parent / "x.toml"
        path.write_text(aemrs_room(n).to_toml())
        specs.append(str(path))
    return specs


def aemrs_room(n):
    import aemrs

    return aemrs.Room.bundled(n, "structured")  # rooms 1 and 2 that tiny runs score apart


def table_scores(run_dir):
    rows = list(csv.DictReader((run_dir / runs.TABLE_CSV).open()))
    return {r["spec"]: float(r["mean_pct"]) for r in rows}


def test_sweep_summary_keys_rooms_by_content_not_by_label(tmp_path):
    """Two test rooms named x.toml: two columns, each its own scores, the average of both."""
    a, b = two_rooms_one_name(tmp_path)
    spec = sweep.SweepSpec(settings=(*SMALL, ("test_rooms", f"{a},{b}")), seeds=2)
    result = sweep.sweep(spec, out_dir=tmp_path / "out", figure=False)
    (cell,) = result.cells
    per_seed = [table_scores(tmp_path / "out" / r.key) for r in result.runs]
    assert per_seed[0][a] != per_seed[0][b]  # different rooms, different scores
    from aemrs.sim.rooms import room_id

    ka, kb = room_id(aemrs_room(1)), room_id(aemrs_room(2))
    assert cell.keys == (ka, kb)
    assert cell.scores[ka] == [s[a] for s in per_seed]
    assert cell.scores[kb] == [s[b] for s in per_seed]
    assert cell.scores[sweep.AVERAGE] == [(s[a] + s[b]) / 2 for s in per_seed]
    assert cell.names == {ka: "a/x.toml", kb: "b/x.toml"}
    assert "| a/x.toml |" in result.table and "| b/x.toml |" in result.table
    rows = list(csv.DictReader((tmp_path / "out" / "summary.csv").open()))
    assert [(r["room"], r["room_key"]) for r in rows] == [
        ("a/x.toml", ka), ("b/x.toml", kb), ("average", ""),
    ]  # fmt: skip
    assert float(rows[0]["mean_pct"]) == pytest.approx(np.mean(cell.scores[ka]))


def test_a_malformed_table_csv_is_reported_as_malformed_not_as_unfinished(tmp_path):
    spec = sweep.SweepSpec(settings=(*SMALL, ("test_rooms", "1,2")), seeds=1)
    out = tmp_path / "out"
    result = sweep.sweep(spec, out_dir=out, figure=False)
    table = out / result.runs[0].key / runs.TABLE_CSV
    good = table.read_text()
    table.write_text(good.replace(good.splitlines()[1].split(",")[2], "lots", 1))
    with pytest.raises(sweep.ConfigError, match=r"table\.csv: malformed.*mean_pct"):
        sweep.summarise(result.runs, out)
    before = snapshot(out)
    with pytest.raises(sweep.ConfigError, match=r"table\.csv: malformed.*mean_pct"):
        sweep.sweep(spec, out_dir=out, figure=False)  # refused, not resumed over
    assert snapshot(out) == before
    room2, room3 = f"Room 2,{bundled_spec(2)},", f"Room 3,{bundled_spec(3)},"
    assert room2 in good
    table.write_text(good.replace(room2, room3, 1))  # not the config's room
    with pytest.raises(sweep.ConfigError, match=r"table\.csv: .*rooms .*expected"):
        sweep.summarise(result.runs, out)


def test_room_labels_are_distinct_stable_and_for_display_only():
    from aemrs.scoring.trials import room_labels

    specs = ["/r/a/x.toml", "/r/b/x.toml", "1", "/s/a/x.toml", "/r/y.toml"]
    labels = room_labels(specs)
    assert labels == {
        "/r/a/x.toml": "r/a/x.toml", "/r/b/x.toml": "r/b/x.toml", "1": "Room 1",
        "/s/a/x.toml": "s/a/x.toml", "/r/y.toml": "y.toml",
    }  # fmt: skip
    for order in (specs[::-1], specs[2:] + specs[:2]):
        assert room_labels(order) == labels  # the set of rooms fixes the names, not the order
    assert room_labels(["x.toml", "./x.toml"]) == {"./x.toml": "x.toml", "x.toml": "x.toml (2)"}
    assert room_labels(["1", "2"]) == {"1": "Room 1", "2": "Room 2"}


def test_a_runs_table_names_two_rooms_with_one_file_name_apart(tmp_path):
    a, b = two_rooms_one_name(tmp_path)
    ga = {"population": 12, "elites": 2, "partners": 3}
    config = build_config(
        room="1", generations=1, ga=ga, steps=60, test_trials=2, test_rooms=f"{a},{b}"
    )
    from aemrs.training.loop import train

    result = train(config, out_dir=tmp_path / "run")
    assert [t.label for t in result.tests] == ["a/x.toml", "b/x.toml"]
    md = (tmp_path / "run" / runs.TABLE_MD).read_text()
    assert "| a/x.toml |" in md and "| b/x.toml |" in md
    assert [r["room"] for r in csv.DictReader((tmp_path / "run" / runs.TABLE_CSV).open())] == [
        "a/x.toml", "b/x.toml",
    ]  # fmt: skip


def test_a_schedule_of_two_rooms_with_one_file_name_names_them_apart(tmp_path):
    """history.csv's room (and what callbacks see) tells the two training rooms apart."""
    a, b = two_rooms_one_name(tmp_path)
    config = build_config(
        schedule=f"{a}:1,{b}:1", ga={"population": 12, "elites": 2, "partners": 3},
        steps=60, test_trials=1, test_rooms="1",
    )  # fmt: skip
    from aemrs.evolve.callbacks import TrainCallback
    from aemrs.training.loop import train

    seen = []

    class Rooms(TrainCallback):
        def on_room(self, stage, room, room_label, first_generation):
            seen.append(room_label)

    train(config, out_dir=tmp_path / "run", callbacks=[Rooms()])
    history = runs.read_history(tmp_path / "run" / runs.HISTORY)
    assert [r["room"] for r in history] == seen == ["a/x.toml", "b/x.toml"]


def test_ray_address_needs_the_ray_executor(tmp_path):
    for command in (["sweep", "--case", "2"], ["reproduce"]):
        fails(*command, *TINY, "--ray-address", "auto", "--out", tmp_path / "x",
              message="--ray-address needs --executor ray")  # fmt: skip
    assert not (tmp_path / "x").exists()


def test_first_seed_starts_the_seeds_there_and_each_run_is_the_train_run(tmp_path):
    ok("sweep", "--case", "2", "--seeds", "2", "--first-seed", "3", *TINY, "--out",
       tmp_path / "s", "--quiet")  # fmt: skip
    made = sorted(p.parent.relative_to(tmp_path / "s").as_posix()
                  for p in (tmp_path / "s").rglob(runs.BEST))  # fmt: skip
    assert made == ["case2-s3", "case2-s4"]
    ok("train", "--case", "2", "--seed", "4", *TINY_CASE2, "--quiet", "--out", tmp_path / "t")
    assert tree(tmp_path / "s" / "case2-s4") == tree(tmp_path / "t")


def test_a_sweeps_train_options_make_each_run_the_train_run(tmp_path):
    small = options(**TINY_GA, steps=60, test_trials=2)
    fixed = ["--crossover", "one-point", "--scheme", "literal", "--select", "best-ever",
             "--fitness", "centre", "--no-noise", "--noise-model", "additive", "--trials", "2",
             "--mutation-rate", "0.05", "--test-rooms", "1,3", "--generations", "2"]  # fmt: skip
    for experiment, also in ((["--room", "2"], ["--threads", "1"]),
                             (["--schedule", "2:2,3:1"], ["--noise"])):  # fmt: skip
        where = tmp_path / experiment[0].strip("-")
        settings = [*small, *fixed, *also] if "--room" in experiment else [*small, *also]
        ok("sweep", *experiment, "--seeds", "1", *settings, "--out", where / "s", "--quiet")
        (run,) = [p.parent for p in (where / "s").rglob(runs.BEST)]
        ok("train", *experiment, "--seed", "0", *settings, "--quiet", "--out", where / "t")
        assert tree(run) == tree(where / "t"), experiment


def test_a_new_user_sweeps_both_room_sets_by_the_option_name(tmp_path):
    # issue 22: `--grid set=...` was refused ("unknown train setting 'set'")
    res = ok("sweep", "--case", "2", "--seeds", "2", "--grid", "set=structured,paper",
             "--generations", "1", *options(**TINY_GA, steps=40, test_trials=1), "--quiet",
             "--out", tmp_path)  # fmt: skip
    with (tmp_path / sweep.SUMMARY_CSV).open() as fh:
        rows = list(csv.DictReader(fh))
    rooms = {(r["set"], r["room"]) for r in rows}
    assert {("structured", f"Room {n} (structured)") for n in range(1, 7)} <= rooms
    assert {("paper", f"Room {n}") for n in range(1, 7)} <= rooms  # the default set's labels
    assert "Grid: set = structured, paper." in res.stdout
    for room_set in ("structured", "paper"):
        config = runs.read_run_config(tmp_path / room_set / "case2-s1")
        assert config.schedule[0].room == f"{room_set}:1" and config.generations == 3
