"""One source for each fact: the package source hard-codes none of them twice."""

import re
from pathlib import Path

import pytest

import aemrs
from aemrs import _core
from aemrs.evolve import config, ga
from aemrs.experiments import readings
from aemrs.scoring import paper
from aemrs.scoring import table as table_module
from aemrs.sim import rooms
from clirun import TINY_GA, ok, options

PACKAGE = Path(aemrs.__file__).resolve().parent
SOURCES = sorted(PACKAGE.rglob("*.py"))


def _hits(pattern, *, allowed=()):
    out = []
    for path in SOURCES:
        rel = path.relative_to(PACKAGE).as_posix()
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if re.search(pattern, line) and (rel, line.strip()) not in allowed:
                out.append(f"{rel}:{n}: {line.strip()}")
    return out


def test_the_sources_are_found():
    names = {p.relative_to(PACKAGE).as_posix() for p in SOURCES}
    assert {
        "sim/rooms.py",
        "cli/main.py",
        "experiments/reproduce.py",
        "viz/recording/generations.py",
    } <= names


@pytest.mark.parametrize(
    ("fact", "pattern"),
    [
        ("the genome size (use _core.GENOME_SIZE)", r"(?<![\w.])57(?![\w.])"),
        ("the bundled room numbers (use rooms.BUNDLED_ROOMS)", r"1\.\.6|1 to 6|\b1-6\b"),
        ("the bundled room range", r"range\(1,\s*7\)"),
        ("the default test rooms (use rooms.default_test_rooms)",
         r"range\(1,\s*BUNDLED_ROOMS\s*\+\s*1\)"),
    ],
)  # fmt: skip
def test_no_module_hard_codes(fact, pattern):
    allowed = set()
    if "default test rooms" in fact:  # its one definition
        allowed = {
            (
                "sim/rooms.py",
                "return tuple(bundled_spec(n, room_set) for n in range(1, BUNDLED_ROOMS + 1))",
            )
        }
    assert _hits(pattern, allowed=allowed) == [], fact


def test_the_single_definitions():
    assert rooms.BUNDLED_ROOMS == _core.BUNDLED_ROOMS
    assert ga.GENOME_SIZE == aemrs.GENOME_SIZE == _core.GENOME_SIZE
    assert rooms.default_test_rooms() == tuple(
        f"{_core.DEFAULT_ROOM_SET}:{n}" for n in range(1, _core.BUNDLED_ROOMS + 1)
    )
    assert config.TrainConfig(schedule=config.preset("case1").schedule).test_rooms == (
        rooms.default_test_rooms()
    )
    from aemrs.training.cmaes import CmaConfig

    assert CmaConfig().rooms == CmaConfig().test_rooms == rooms.default_test_rooms()


def test_test_streams_are_derived_in_seeding_only():
    # the stream keys TEST / BASELINE are used by seeding.test_seed / baseline_seed alone
    hits = _hits(r"\b(seeding\.)?(TEST|BASELINE)\b")
    assert [h for h in hits if not h.startswith("sim/seeding.py:")] == []


def test_one_table_1_renderer():
    builders = _hits(r'"\|" \+ "---\|" \* len')  # a Markdown table's separator row
    assert {h.split(":")[0] for h in builders} <= {"scoring/table.py"}, builders
    # the paper's values come from paper.paper_pct / paper_average in both
    assert paper.paper_pct(2, "6") == paper.PAPER_TABLE[2][6]
    assert paper.paper_pct(None, "6") is None and paper.paper_pct(1, "my.toml") is None
    assert paper.paper_average(1, rooms.default_test_rooms()) == pytest.approx(76.483333)
    assert paper.paper_average(1, ("1", "x.toml")) is None


def test_the_two_tables_show_the_same_things_alike(tmp_path, monkeypatch):
    """Room labels, the paper's columns and the average row read the same in both tables."""
    # a run's table and reproduce's table are both rendered by table.render_table1:
    # a spy in its place (in every module that uses it) sees every table that is written
    real, rendered = table_module.render_table1, []

    def spy(*args, **kwargs):
        rendered.append(real(*args, **kwargs))
        return rendered[-1]

    for module in (table_module, readings):
        monkeypatch.setattr(module, "render_table1", spy)
    out = tmp_path / "rep"
    settings = options(**TINY_GA, generations=1, steps=40, test_trials=1)
    ok("reproduce", "--seeds", "2", "--fitness", "centre", *settings, "--quiet", "--out", out)

    def table(text):
        lines = [ln for ln in text.splitlines() if ln.startswith("| ")]
        head = [c.strip() for c in lines[0].strip("|").split("|")]
        return {ln.split("|")[1].strip(): dict(zip(head, [c.strip() for c in
                ln.strip("|").split("|")], strict=True)) for ln in lines[1:]}  # fmt: skip

    across = table((out / "reproduce.md").read_text())
    for case in (1, 2):
        run = table((out / "centre" / f"case{case}-s0" / "table.md").read_text())
        assert list(run) == [*across][: len(run)]  # Room 1..6, then average
        for label, row in run.items():
            column = f"paper case {case}"
            assert row[column] == across[label][column], (label, column)
        assert (out / "centre" / f"case{case}-s0" / "table.md").read_text() in rendered
    assert any(t.rstrip("\n") in (out / "reproduce.md").read_text() for t in rendered)
