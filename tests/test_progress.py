"""The progress bar: tqdm on a terminal, a handful of plain lines anywhere else."""

import io

import pytest

from aemrs.evolve.options import build_config
from aemrs.training.loop import TrainInterrupted, train
from aemrs.viz.progress import ProgressBar
from clirun import SMALL_GA, ok, options

SMALL = options(**SMALL_GA, steps=80, test_rooms="1", test_trials=2)


def tiny(**kw):
    return build_config(ga=SMALL_GA, steps=60, test_rooms="1", test_trials=1, **kw)


def test_train_to_a_non_terminal_writes_a_handful_of_lines(tmp_path):
    res = ok("train", "--case", "2", "--generations", "5", "--out", tmp_path / "r", *SMALL)
    lines = res.stderr.splitlines()
    assert len(lines) <= 5, lines  # label, stage start, last generation, "Saved in"
    assert "\r" not in res.stderr and "\x1b" not in res.stderr
    assert any("gen 5/5 Room 1" in ln and "done in" in ln for ln in lines), lines


def test_one_line_per_stage_and_at_the_end():
    buf = io.StringIO()
    train(tiny(schedule="1:3,2:4,3:3"), callbacks=[ProgressBar(buf, prefix="run")])
    lines = buf.getvalue().splitlines()
    assert lines == [
        "run: gen 1/10: training in Room 1",
        "run: gen 4/10: training in Room 2",
        "run: gen 8/10: training in Room 3",
        lines[-1],
    ]
    assert lines[-1].startswith("run: gen 10/10 Room 3 best ") and "done in" in lines[-1]


def test_periodic_lines_off_a_terminal_are_rate_limited():
    buf = io.StringIO()
    train(tiny(room="1", generations=6), callbacks=[ProgressBar(buf, interval=0.0)])
    lines = buf.getvalue().splitlines()
    # interval 0: a line after every generation (the last one as the final line)
    assert [ln.split()[1] for ln in lines] == ["1/6:", "1/6", "2/6", "3/6", "4/6", "5/6", "6/6"]
    quiet = io.StringIO()
    train(tiny(room="1", generations=6), callbacks=[ProgressBar(quiet, interval=3600)])
    assert len(quiet.getvalue().splitlines()) == 2


def test_on_a_terminal_tqdm_draws_one_line():
    buf = io.StringIO()
    bar = ProgressBar(buf, prefix="case 2 seed 0", tty=True)
    train(tiny(room="1", generations=5), callbacks=[bar])
    out = buf.getvalue()
    assert out.count("\n") == 1 and out.endswith("\n")  # redrawn with \r, one line left
    last = out.rstrip("\n").split("\r")[-1]
    assert last.startswith("case 2 seed 0: 100%") and "5/5" in last and "Room 1 best" in last
    bar.close()  # closing again (as after Ctrl-C) is harmless
    assert buf.getvalue() == out


def test_resume_line_off_a_terminal(tmp_path):
    class Stop:
        def on_start(self, config, *, resumed_from):
            pass

        def on_room(self, *a):
            pass

        def on_generation(self, record):
            if record.generation == 1:
                raise KeyboardInterrupt

        def on_finish(self, result):
            pass

    config = tiny(room="1", generations=4)
    with pytest.raises(TrainInterrupted):
        train(config, out_dir=tmp_path / "r", callbacks=[Stop()])
    buf = io.StringIO()
    train(None, out_dir=tmp_path / "r", resume=True, callbacks=[ProgressBar(buf)])
    lines = buf.getvalue().splitlines()
    assert lines[0] == "resuming at generation 2/4" and len(lines) == 3, lines
