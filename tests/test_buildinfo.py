"""The build profile: plain `maturin develop` builds at release speed, a debug build says so."""

import os
import tomllib
from pathlib import Path

import pytest

from aemrs import _core
from aemrs.sim import buildinfo
from clirun import TINY, TINY_GA, ok, options

ROOT = Path(__file__).resolve().parent.parent


def test_the_build_profile_is_exposed():
    assert isinstance(_core.DEBUG_BUILD, bool)
    if os.environ.get("CI", "").lower() == "true":
        assert _core.DEBUG_BUILD is False  # CI installs as a user does: `pip install -e .`


def test_plain_maturin_develop_and_editable_installs_build_at_release_speed():
    tool = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["maturin"]
    # maturin's `profile` is the default of `maturin develop`, and of `pip install -e .`
    # unless `editable-profile` says otherwise
    assert tool["profile"] == "release"
    assert tool.get("editable-profile", "release") == "release"


STUDY = ["study", "--seeds", "1", "--confirm-seeds", "2",
         *options(**TINY_GA, generations=1, steps=40, test_trials=1),
         "--cma-episodes", "96", "--cma-popsize", "8", "--ceiling-episodes", "24",
         "--ceiling-seeds", "1", "--set", "structured"]  # fmt: skip
LONG_RUNS = {
    "train": ["train", "--case", "2", *TINY],
    "reproduce": ["reproduce", "--seeds", "1", "--fitness", "centre", *TINY],
    "sweep": ["sweep", "--case", "2", "--seeds", "2", *TINY],
    "study": STUDY,
}


def _out(command, where):
    if command[0] == "study":
        return ["--out", where / "runs", "--doc", where / "f.md", "--figure", where / "f.png"]
    return ["--out", where]


@pytest.fixture
def build(monkeypatch):
    """Pretend the core is a debug build (or not) in a process that has not warned yet."""

    def as_(debug):
        monkeypatch.setattr(_core, "DEBUG_BUILD", debug)
        monkeypatch.setattr(buildinfo, "_warned", False)

    return as_


@pytest.mark.parametrize("name", list(LONG_RUNS))
def test_a_debug_build_says_so_once_on_stderr_when_a_long_run_starts(build, tmp_path, name):
    build(True)
    command = LONG_RUNS[name]
    res = ok(*command, "--quiet", *_out(command, tmp_path / "a"))
    said = [ln for ln in res.stderr.splitlines() if "debug build" in ln]
    assert said == [buildinfo.debug_build_warning()]
    assert f"over {buildinfo.DEBUG_SLOWDOWN} times slower" in said[0]
    assert said[0].endswith("rebuild it with: maturin develop --release")
    assert "debug build" not in res.stdout
    # once per process: the next long run says nothing
    again = ok(*command, "--quiet", *_out(command, tmp_path / "b"))
    assert "debug build" not in again.stderr


def test_a_release_build_says_nothing(build, tmp_path):
    build(False)
    assert buildinfo.debug_build_warning() is None
    res = ok(*LONG_RUNS["train"], "--out", tmp_path)
    assert "debug build" not in res.stderr


FEATURES = ("sse4.2", "avx", "avx2", "fma", "bmi2", "avx512f")


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    line = next((ln for ln in text.splitlines() if ln.startswith("flags")), "")
    return set(line.partition(":")[2].split())


def test_the_cpu_target_names_the_features_the_core_was_built_for(monkeypatch):
    assert set(_core.CPU_FEATURES) <= set(FEATURES)
    assert list(_core.CPU_FEATURES) == [f for f in FEATURES if f in _core.CPU_FEATURES]
    monkeypatch.setattr(_core, "CPU_FEATURES", ())
    assert buildinfo.cpu_target() == "portable"
    monkeypatch.setattr(_core, "CPU_FEATURES", ("avx", "avx2"))
    assert buildinfo.cpu_target() == "avx, avx2"


def test_make_builds_the_core_for_this_machines_cpu():
    # under `make test` (RUSTFLAGS exported by the Makefile) the core `make install` built
    # uses the machine's AVX2, where it has one
    if os.environ.get("RUSTFLAGS") != "-C target-cpu=native":
        pytest.skip("not run by make with its default RUSTFLAGS")
    if "avx2" not in _cpu_flags():
        pytest.skip("this CPU has no AVX2")
    assert "avx2" in _core.CPU_FEATURES
