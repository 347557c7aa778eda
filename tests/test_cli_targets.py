"""Every place a command writes is checked before anything runs, as a user meets it.

Each case runs ``aemrs`` in a subprocess in a folder of its own and asserts the exit status
(2), that stderr is one ``Error:`` line (no traceback, none of rerun's WARN / ERROR lines)
and that the folder's listing (names, sizes, modification times) is the same afterwards: no
run folder made, none touched.
"""

import os
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from clirun import TINY_GA, ok, options

PROC = pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A finished tiny run (its folder and best.json), made once."""
    root = tmp_path_factory.mktemp("made")
    ok("train", "--room", "1", "--generations", "2", *options(**TINY_GA, steps=60),
       "--test-rooms", "1", "--test-trials", "1", "--quiet", "--out", root / "run")  # fmt: skip
    return root / "run"


def listing(root: Path) -> list[tuple[str, int, int]]:
    """Every file and folder under ``root``: (relative path, size, mtime in ns)."""
    out = []
    for path in sorted(root.rglob("*")):
        st = path.stat()
        out.append((str(path.relative_to(root)), st.st_size if path.is_file() else 0,
                    st.st_mtime_ns))  # fmt: skip
    return out


def refused(cwd: Path, *args: object, message: str) -> tuple[str, float]:
    """Run ``aemrs ARGS`` in ``cwd``: exit 2, one stderr line with ``message``, cwd unchanged."""
    before = listing(cwd)
    start = time.monotonic()
    run = subprocess.run(
        [sys.executable, "-m", "aemrs.cli", *map(str, args)],
        cwd=cwd, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    seconds = time.monotonic() - start
    assert run.returncode == 2, run.stderr
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), run.stderr
    assert message in lines[0], lines[0]
    assert run.stdout == "", run.stdout  # nothing evaluated, no table printed
    assert listing(cwd) == before
    return lines[0], seconds


@pytest.fixture
def cwd(tmp_path, made):
    """An empty working folder beside a copy of the run (its copy kept with its times)."""
    work = tmp_path / "cwd"
    work.mkdir()
    shutil.copytree(made, work / "run")
    return work


TRAIN = ["train", "--case", "2", "--generations", "2"]


@PROC
@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([*TRAIN, "--rerun", "/proc/x.rrd"], "--rerun /proc/x.rrd: cannot write the file"),
        ([*TRAIN, "--rerun", "nodir/x.rrd"], "--rerun nodir/x.rrd: folder nodir does not exist"),
        ([*TRAIN, "--out", "/proc/x"], "--out /proc/x: cannot write there"),
        (["train", "--resume", "run", "--rerun", "/proc/x.rrd"], "--rerun /proc/x.rrd"),
        (["eval", "run/best.json", "--out", "/proc/x"], "--out /proc/x: cannot write there"),
        (["eval", "run/best.json", "--out", "run/best.json"], "'--out'"),
        (["replay", "run/best.json", "--rerun", "/proc/x.rrd"], "--rerun /proc/x.rrd"),
        (["figures", "--gallery", "/proc/x.png"], "--gallery /proc/x.png: cannot write"),
        (["figures", "run", "--out", "/proc/x"], "--out /proc/x: cannot write there"),
        (["figures", "run", "run", "--out", "/proc/x"], "run: named twice"),
        (["reproduce", "--out", "/proc/x"], "--out /proc/x: cannot write there"),
        (["sweep", "--out", "/proc/x"], "--out /proc/x: cannot write there"),
        (["ceiling", "--out", "/proc/x"], "--out /proc/x: cannot write there"),
        (["results", "run", "--doc", "/proc/x.md"], "--doc /proc/x.md: cannot write the file"),
    ],
    ids=lambda v: " ".join(v[:1] + v[-2:]) if isinstance(v, list) else None,
)
def test_an_output_that_cannot_be_written_is_refused_before_anything_runs(cwd, args, message):
    refused(cwd, *args, message=message)


@pytest.mark.parametrize("command", [TRAIN, ["replay", "run/best.json"]], ids=["train", "replay"])
def test_a_bad_viewer_address_is_refused(cwd, command):
    refused(cwd, *command, "--rerun-connect", "foo",
            message="--rerun-connect foo: expected a URL like rerun+http://")  # fmt: skip
    refused(cwd, *command, "--rerun-connect", "rerun+http://127.0.0.1:9876/other",
            message="path /proxy")  # fmt: skip


@pytest.mark.parametrize("command", [TRAIN, ["replay", "run/best.json"]], ids=["train", "replay"])
def test_no_viewer_at_the_address_is_refused_at_once_without_rerun_log_lines(cwd, command):
    port = _free_port()
    line, seconds = refused(
        cwd, *command, "--rerun-connect", f"rerun+http://127.0.0.1:{port}/proxy",
        message=f"no rerun viewer at 127.0.0.1:{port} within 2 s (Connection refused)",
    )  # fmt: skip
    assert "WARN" not in line and seconds < 30


class _Silent:
    """A TCP server that accepts connections and never answers (a hung or firewalled host)."""

    def __init__(self) -> None:
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.held: list[socket.socket] = []
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.held.append(conn)

    def close(self) -> None:
        self.sock.close()
        for conn in self.held:
            conn.close()


def test_a_viewer_that_never_answers_is_refused_after_the_stated_timeout(cwd):
    silent = _Silent()
    try:
        _, seconds = refused(
            cwd, *TRAIN, "--rerun-connect", f"rerun+http://127.0.0.1:{silent.port}/proxy",
            message=f"no rerun viewer at 127.0.0.1:{silent.port} within 2 s (no answer)",
        )  # fmt: skip
    finally:
        silent.close()
    assert 2.0 <= seconds < 30


def test_a_server_that_is_not_a_rerun_viewer_is_refused(cwd):
    """An HTTP server (here python's own) answers, but not as rerun's gRPC service."""
    port = _free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1"],
        cwd=cwd.parent, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert time.monotonic() < deadline
                time.sleep(0.05)
        url = f"rerun+http://127.0.0.1:{port}/proxy"
        message = f"127.0.0.1:{port} answers, but not as a rerun viewer (HTTP 501)"
        refused(cwd, *TRAIN, "--rerun-connect", url, message=message)
    finally:
        server.terminate()
        server.wait(timeout=30)


def test_a_running_viewer_passes_the_check_and_the_run_streams_to_it(cwd, viewer_url):
    run = subprocess.run(
        [sys.executable, "-m", "aemrs.cli", "replay", "run/best.json", "--rerun-connect",
         viewer_url],
        cwd=cwd, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "% explored" in run.stdout and run.stderr == ""


@pytest.mark.slow  # rerun retries the absent viewer for about 11 s
def test_rerun_own_log_lines_are_silenced_when_a_stream_fails(tmp_path):
    """The suppression itself: a stream to nowhere, opened as aemrs opens rerun."""
    code = (
        "from aemrs.viz.recording._rerun import import_rerun\n"
        "rr, _ = import_rerun()\n"
        "rec = rr.RecordingStream('x')\n"
        f"rec.set_sinks(rr.GrpcSink('rerun+http://127.0.0.1:{_free_port()}/proxy'))\n"
        "rec.log('p', rr.Points2D([[0, 0]]))\n"
        "try:\n    rec.flush(timeout_sec=1)\nexcept RuntimeError:\n    pass\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "RUST_LOG"}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         timeout=120)  # fmt: skip
    assert "WARN" not in run.stderr and "ERROR" not in run.stderr, run.stderr
