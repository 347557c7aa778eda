"""The commands aemrs prints for the user to run are shell-quoted: they run as printed."""

import os
import shlex
import signal
import subprocess
import sys
import time

import pytest

from aemrs import runs

ODD = 'my run\'s "best" $HOME'
"""A folder name with a space, both quotes and a dollar: every shell-special kind."""


def _rows(out):
    try:
        return len(runs.read_history(out / runs.HISTORY))
    except FileNotFoundError:
        return 0


def _aemrs(words: list[str]) -> list[str]:
    """A printed ``aemrs ...`` command as this test runs it (the module, this Python)."""
    assert words[0] == "aemrs", words
    return [sys.executable, "-m", "aemrs.cli", *words[1:]]


@pytest.mark.skipif(os.name != "posix", reason="signals")
def test_the_resume_hint_after_ctrl_c_runs_as_printed(tmp_path):
    out = tmp_path / ODD / "run"
    # long enough (about 3 s quiet) that the run cannot finish before the signal arrives:
    # 200 generations took 0.6 s and could end first on a loaded machine
    cmd = _aemrs(["aemrs", "train", "--room", "1", "--generations", "1000", "--steps", "300",
                  "--test-rooms", "1", "--test-trials", "2", "--out", str(out)])  # fmt: skip
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    deadline = time.monotonic() + 60
    while _rows(out) < 2:
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    (hint,) = [ln for ln in err.splitlines() if "Resume with: " in ln]
    words = shlex.split(hint.split("Resume with: ", 1)[1])
    assert words == ["aemrs", "train", "--resume", str(out)]
    done = subprocess.run(_aemrs(words), cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert _rows(out) == 1000


def test_the_hint_of_a_folder_holding_a_run_runs_as_printed(tmp_path):
    out = tmp_path / ODD
    out.mkdir()
    (out / runs.CONFIG).write_text("{}")
    run = subprocess.run(
        _aemrs(["aemrs", "train", "--out", str(out)]), capture_output=True, text=True
    )
    assert run.returncode == 2
    hint = run.stderr.split("(aemrs train --resume ", 1)[1].rsplit(") or choose", 1)[0]
    assert shlex.split(hint) == [str(out)]
