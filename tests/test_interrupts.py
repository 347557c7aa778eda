"""Ctrl-C in every phase of ``reproduce`` and ``study``: exit 130, nothing half-written.

Ctrl-C is simulated by a ``KeyboardInterrupt`` raised inside the phase (what Python, and
the core's ``evaluate``, raise on SIGINT); afterwards every file must be whole, no temp
file may be left, and the same command must finish with the tables of a run never
interrupted.
"""

import csv
import json
import os
import sys
from pathlib import Path

import pytest

from aemrs import _core, runs
from clirun import TINY, TINY_GA, invoke, options
from seams import interrupt_at

REPRODUCE = ["reproduce", "--seeds", "2", "--fitness", "centre", *TINY, "--quiet"]


def interrupted(res):
    assert res.exit_code == 130, res.output
    assert "Traceback" not in res.output and "Interrupted" in res.stderr
    return res


def intact(root):
    """No temp file left, and every JSON, CSV and checkpoint below ``root`` reads whole."""
    files = [p for p in Path(root).rglob("*") if p.is_file()]
    assert not [p for p in files if p.name.endswith(".tmp")]
    for p in files:
        if p.suffix == ".json":
            json.loads(p.read_text())
        elif p.suffix == ".csv":
            rows = list(csv.reader(p.open()))
            assert rows and len({len(r) for r in rows}) == 1, p
        elif p.name == runs.CHECKPOINT:
            runs.load_checkpoint(p)


def fail_on(n):
    """A stand-in that raises KeyboardInterrupt on its n-th call (0 = the first)."""
    calls = []

    def boom(*args, **kwargs):
        calls.append(1)
        if len(calls) > n:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    real = None

    def wrap(original):
        nonlocal real
        real = original
        return boom

    return wrap


def replace_fails_for(name):
    """``os.replace`` raising KeyboardInterrupt when a file called ``name`` is put in place."""
    real = os.replace

    def replace(src, dst, *a, **kw):
        if Path(dst).name == name:
            raise KeyboardInterrupt
        return real(src, dst, *a, **kw)

    return replace


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference")
    res = invoke(*REPRODUCE, "--out", out)
    assert res.exit_code == 0, res.output
    return (out / "reproduce.md").read_text(), (out / "reproduce.csv").read_text()


def _training(m):
    interrupt_at(m, 3)  # in generation 1 or 2 of the first run


def _testing(m):
    train_module = sys.modules["aemrs.training.loop"]
    m.setattr(train_module, "test_genome", fail_on(1)(train_module.test_genome))


def _baselines(m):
    m.setattr(_core, "rollout_baseline", fail_on(5)(_core.rollout_baseline))


def _settings(m):
    m.setattr(os, "replace", replace_fails_for("reproduce.json"))


def _writing_md(m):
    m.setattr(os, "replace", replace_fails_for("reproduce.md"))


def _writing_csv(m):
    m.setattr(os, "replace", replace_fails_for("reproduce.csv"))


@pytest.mark.parametrize(
    "phase", [_settings, _training, _testing, _baselines, _writing_md, _writing_csv],
    ids=lambda f: f.__name__.strip("_"),
)  # fmt: skip
def test_ctrl_c_in_reproduce_exits_130_in_every_phase(tmp_path, reference, phase):
    with pytest.MonkeyPatch.context() as m:
        phase(m)
        interrupted(invoke(*REPRODUCE, "--out", tmp_path))
    intact(tmp_path)
    res = invoke(*REPRODUCE, "--out", tmp_path)  # the same command continues
    assert res.exit_code == 0, res.output
    assert ((tmp_path / "reproduce.md").read_text(), (tmp_path / "reproduce.csv").read_text()) == (
        reference
    )


def test_ctrl_c_outside_any_run_also_exits_130(tmp_path, monkeypatch):
    import aemrs.experiments.reproduce
    import aemrs.experiments.results

    def boom(*a, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(aemrs.experiments.reproduce, "reproduce", boom)
    interrupted(invoke(*REPRODUCE, "--out", tmp_path))
    monkeypatch.setattr(aemrs.experiments.results, "results_document", boom)
    interrupted(invoke("results", tmp_path, "--doc", tmp_path / "r.md"))


# ----------------------------------------------------------------------------------- study

STUDY = [
    "study", "--seeds", "1", "--confirm-seeds", "2",
    *options(**TINY_GA, generations=1, steps=40, test_trials=1),
    "--cma-episodes", "96", "--cma-popsize", "8", "--ceiling-episodes", "48",
    "--ceiling-seeds", "1", "--set", "structured", "--quiet",
]  # fmt: skip


def study_args(root):
    return [*STUDY, "--out", root / "runs", "--doc", root / "f.md", "--figure", root / "f.png"]


def table_lines(doc):
    return [ln for ln in Path(doc).read_text().splitlines() if ln.startswith("| ")]


@pytest.fixture(scope="module")
def study_reference(tmp_path_factory):
    root = tmp_path_factory.mktemp("study-reference")
    res = invoke(*study_args(root))
    assert res.exit_code == 0, res.output
    return table_lines(root / "f.md")


def _study_training(m):
    interrupt_at(m, 0)


def _study_baselines(m):
    m.setattr(_core, "rollout_baseline", fail_on(0)(_core.rollout_baseline))


def _study_cmaes(m):
    import cma

    m.setattr(cma.CMAEvolutionStrategy, "tell", fail_on(1)(cma.CMAEvolutionStrategy.tell))


def _study_ceiling(m):
    import cma

    from aemrs.experiments import study

    real = study.ceiling

    def ceiling(*a, **kw):  # the first CMA generation of the first specialist
        m.setattr(cma.CMAEvolutionStrategy, "tell", fail_on(0)(cma.CMAEvolutionStrategy.tell))
        return real(*a, **kw)

    m.setattr(study, "ceiling", ceiling)


def _study_confirmation(m):
    from aemrs.experiments import study

    real = study.run_reading

    def run_reading(*a, **kw):
        interrupt_at(m, 0)  # its first new run
        return real(*a, **kw)

    m.setattr(study, "run_reading", run_reading)


def _study_figure(m):
    from aemrs.experiments import study

    m.setattr(study, "fidelity_figure", fail_on(0)(study.fidelity_figure))


def _study_doc(m):
    m.setattr(os, "replace", replace_fails_for("f.md"))


@pytest.mark.parametrize(
    "phase",
    [_study_training, _study_baselines, _study_cmaes, _study_ceiling, _study_confirmation,
     _study_figure, _study_doc],
    ids=lambda f: f.__name__.removeprefix("_study_"),
)  # fmt: skip
def test_ctrl_c_in_study_exits_130_in_every_phase(tmp_path, study_reference, phase):
    with pytest.MonkeyPatch.context() as m:
        phase(m)
        interrupted(invoke(*study_args(tmp_path)))
    intact(tmp_path)
    assert not (tmp_path / "f.md").exists()
    res = invoke(*study_args(tmp_path))
    assert res.exit_code == 0, res.output
    assert table_lines(tmp_path / "f.md") == study_reference
