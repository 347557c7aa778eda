"""Resume after ``kill -9`` and after Ctrl-C equals an uninterrupted run, bit for bit."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from aemrs import runs
from aemrs.evolve.options import build_config
from aemrs.training.loop import TrainInterrupted, train
from clirun import SMALL_GA
from stops import StopAt

ARGS = {
    "schedule": "1:6,2:6",
    "ga": SMALL_GA,
    "steps": 100,
    "test_rooms": "1",
    "test_trials": 2,
    "seed": 21,
}

# A child that trains slowly (an observer sleeps; observers never change the run).
CHILD = textwrap.dedent(
    """
    import sys, time
    from aemrs.evolve.options import build_config
    from aemrs.training.loop import train

    class Slow:
        def on_start(self, config, *, resumed_from): pass
        def on_room(self, *a): pass
        def on_generation(self, record): time.sleep(0.04)
        def on_finish(self, result): pass

    args = {args!r}
    resume = sys.argv[2] == "resume"
    config = None if resume else build_config(**args)
    # a checkpoint every generation, so that the kills land at many points of a run
    train(config, out_dir=sys.argv[1], resume=resume, callbacks=[Slow()], checkpoint_seconds=0)
    """
)


def strip(history):
    return [{k: v for k, v in row.items() if k != "seconds"} for row in history]


def _generations_done(out):
    """Generations in the child's history.csv so far: 0 before it exists, else its rows.

    history.csv is created whole (atomically) and then appended to; read_history drops a
    partial last line, so any other error is a real one and fails the test.
    """
    path = out / runs.HISTORY
    try:
        return len(runs.read_history(path))
    except FileNotFoundError:
        return 0
    except (OSError, KeyError, ValueError) as exc:
        raise AssertionError(f"{path}: unreadable history ({exc!r})") from exc


def _start(out, mode, args=ARGS):
    code = CHILD.format(args=args)
    return subprocess.Popen([sys.executable, "-c", code, str(out), mode])


def _kill_after(proc, out, done, delay):
    deadline = time.monotonic() + 60
    while _generations_done(out) < done and proc.poll() is None:
        assert time.monotonic() < deadline, "child made no progress"
        time.sleep(0.005)
    got = _generations_done(out)
    assert got >= done, f"the child exited with status {proc.returncode} after {got} generations"
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait()


def test_the_resume_helper_counts_rows_and_surfaces_a_broken_history(tmp_path):
    """0 before history.csv exists; a malformed or unreadable one is an error, not 0 done."""
    assert _generations_done(tmp_path) == 0
    row = {"generation": 0, "room": "Room 1", "best": 0.5, "elite_mean": 0.4, "mean": 0.25,
           "worst": 0.0, "best_so_far": 0.5, "seconds": 0.01}  # fmt: skip
    runs.write_history(tmp_path / runs.HISTORY, [row])
    assert _generations_done(tmp_path) == 1
    with open(tmp_path / runs.HISTORY, "a") as fh:
        fh.write("1,Room 1,0.5")  # a partial last line (a kill mid-append) is not a row
    assert _generations_done(tmp_path) == 1
    (tmp_path / runs.HISTORY).write_text("generation,best\nnot a number,0.5\n")
    with pytest.raises(AssertionError, match=r"history\.csv: unreadable history"):
        _generations_done(tmp_path)
    (tmp_path / runs.HISTORY).unlink()
    (tmp_path / runs.HISTORY).mkdir()  # unreadable: an OSError other than a missing file
    with pytest.raises(AssertionError, match=r"history\.csv: unreadable history"):
        _generations_done(tmp_path)


@pytest.mark.parametrize(
    ("select", "strategy"),
    [("last", "ga"), ("best-ever", "ga"), ("retest", "ga"), (None, "random")],
)
def test_resume_after_sigkill_equals_uninterrupted(tmp_path, select, strategy):
    args = {**ARGS, "select": select, "strategy": strategy}
    full = train(build_config(**args))
    out = tmp_path / "run"
    rng = np.random.default_rng(0)  # kill moments: at/after generations 2, 5, 8, mid-write
    proc = _start(out, "fresh", args)
    _kill_after(proc, out, 2, float(rng.uniform(0, 0.04)))
    for done in (5, 8):
        proc = _start(out, "resume", args)
        _kill_after(proc, out, done, float(rng.uniform(0, 0.04)))
    assert _generations_done(out) < 12
    resumed = train(None, out_dir=out, resume=True)
    assert strip(resumed.history) == strip(full.history)
    np.testing.assert_array_equal(resumed.best_genome, full.best_genome)
    assert [t.fitness.tolist() for t in resumed.tests] == [t.fitness.tolist() for t in full.tests]
    genome, _ = runs.load_genome(out / runs.BEST)
    np.testing.assert_array_equal(genome, full.best_genome)


def test_best_ever_resume_across_a_stage_boundary_equals_uninterrupted(tmp_path):
    """Checkpoints exactly at the stage boundary (6) and inside stage 2 continue exactly.

    best-ever is per stage: the checkpoint at the boundary still holds stage 1's best, which
    the resumed run must drop when stage 2 starts.
    """
    config = build_config(**{**ARGS, "select": "best-ever"})
    boundary = config.stage_start(1)
    full = train(config, out_dir=tmp_path / "full")
    assert boundary <= full.best_generation < config.generations
    out = tmp_path / "cut"
    with pytest.raises(TrainInterrupted) as info:
        train(config, out_dir=out, callbacks=[StopAt(boundary - 1)])
    assert info.value.completed == boundary
    state, _ = runs.load_checkpoint(out / runs.CHECKPOINT)
    assert state["next_generation"] == boundary
    assert state["best_ever"][1] < boundary  # stage 1's best, dropped when stage 2 starts
    with pytest.raises(TrainInterrupted) as info:  # the boundary generation, then one more
        train(None, out_dir=out, resume=True, callbacks=[StopAt(boundary + 1)])
    assert info.value.completed == boundary + 2
    state, _ = runs.load_checkpoint(out / runs.CHECKPOINT)
    assert boundary <= state["best_ever"][1] <= boundary + 1
    resumed = train(None, out_dir=out, resume=True)
    assert resumed.resumed_from == boundary + 2
    assert strip(resumed.history) == strip(full.history)
    np.testing.assert_array_equal(resumed.best_genome, full.best_genome)
    assert (resumed.best_fitness, resumed.best_generation) == (
        full.best_fitness,
        full.best_generation,
    )
    assert [t.fitness.tolist() for t in resumed.tests] == [t.fitness.tolist() for t in full.tests]
    assert (out / runs.BEST).read_text().replace("cut", "") == (
        (tmp_path / "full" / runs.BEST).read_text().replace("full", "")
    )


@pytest.mark.skipif(os.name != "posix", reason="signals")
def test_ctrl_c_saves_and_exits_130(tmp_path):
    out = tmp_path / "run"
    cmd = [
        sys.executable, "-m", "aemrs.cli", "train", "--room", "1", "--generations", "400",
        "--steps", "1000", "--population", "200", "--test-rooms", "1", "--test-trials", "2",
        "--seed", "3", "--out", str(out), "--quiet",
    ]  # fmt: skip
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while _generations_done(out) < 2:
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert f"Resume with: aemrs train --resume {out}" in err
    done = _generations_done(out)
    assert 2 <= done < 400
    state, arrays = runs.load_checkpoint(out / runs.CHECKPOINT)
    assert state["next_generation"] == done and arrays["population"].shape == (200, 57)


def test_checkpoints_are_written_by_time_and_at_stage_ends(tmp_path, monkeypatch):
    """Checkpoint I/O is bounded: at most one a second within a stage, plus one per stage;
    the history is appended, and the run's files are those of a run that saved every time."""
    saves = []
    real = runs.save_checkpoint
    monkeypatch.setattr(runs.files, "save_checkpoint", lambda *a: (saves.append(a[1]), real(*a)))
    config = build_config(**ARGS)
    t = time.monotonic()
    result = train(config, out_dir=tmp_path / "timed")
    elapsed = time.monotonic() - t
    assert [s["next_generation"] for s in saves][-2:] == [6, 12]  # the two stage ends
    assert len(saves) <= 2 + elapsed / 1.0
    before = len(saves)
    every = train(config, out_dir=tmp_path / "every", checkpoint_seconds=0)
    assert [s["next_generation"] for s in saves[before:]] == list(range(1, 13))
    assert strip(runs.read_history(tmp_path / "timed" / runs.HISTORY)) == strip(every.history)
    assert strip(result.history) == strip(every.history)
    for name in (runs.CHECKPOINT, runs.BEST, runs.TABLE_MD):
        a = (tmp_path / "timed" / name).read_bytes()
        assert a == (tmp_path / "every" / name).read_bytes().replace(b"every", b"timed"), name
