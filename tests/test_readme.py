"""The README's Python example runs as written (pydantic-core style: docs are executed)."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has a Python example"
    for code in blocks:
        exec(compile(code, str(README), "exec"), {"__name__": "readme"})


def test_the_first_claims_figure_is_the_speed_tables():
    """The intro's case-1 time is the generated Speed table's, not a figure written by hand."""
    text = README.read_text()
    claim = re.search(
        r"runs in\s+<!-- train-case-1 -->([\d.]+)<!-- /train-case-1 --> s here "
        r"\(`aemrs train --case 1` under the\s+run defaults, the median",
        text,
    )
    table = re.search(r"\| `aemrs train --case 1`, wall \(median of \d+\) \| ([\d.]+) ", text)
    assert claim and table, "the intro claim and the Speed table's train row"
    assert claim.group(1) == table.group(1)


def _results_benches() -> list[str]:
    """The bench command lines ``make results`` runs (its ``$(PY) $(BENCH_...)`` lines)."""
    make = (README.parent / "Makefile").read_text()
    recipe = make[make.index("\nresults:") :].split("\n\n")[0]
    variables = dict(re.findall(r"^(BENCH_\w+) = (.+)$", make, flags=re.M))
    return [variables[v] for v in re.findall(r"\$\(PY\) \$\((BENCH_\w+)\)", recipe)]


def test_make_results_writes_every_speed_figure_of_the_readme_and_speed_md():
    """The README's Speed table and each section of docs/speed.md are written by a bench
    script ``make results`` runs, with the command line the section and the README state."""
    benches = _results_benches()
    text = README.read_text()
    evaluate = next(b for b in benches if b.startswith("bench/bench_evaluate.py "))
    assert "--markdown README.md" in evaluate and "--end-to-end" in evaluate
    assert f"`python {evaluate}`" in " ".join(text[text.index("## Speed") :].split())
    assert re.findall(r"<!-- begin (\S+) -->", text) == ["bench_evaluate.py"]
    speed = (README.parent / "docs" / "speed.md").read_text()
    for doc in (text, speed):
        for name, body in re.findall(r"<!-- begin (\S+) -->\n(.*?)<!-- end \1 -->", doc, re.S):
            made = [b for b in benches if b.startswith(f"bench/{name} ")]
            assert made and "--markdown docs/speed.md" in made[0], name
            assert f"`python {made[0]}`" in body, f"{name}: regenerate it with make results"


def test_the_readme_says_which_run_files_are_atomic_and_which_are_appended(tmp_path, monkeypatch):
    """Every run file the README calls atomic goes through atomic_write_bytes; the appended
    ones are exactly those it names after "except"."""
    from aemrs import runs
    from aemrs.evolve.options import build_config
    from aemrs.training.loop import train

    atomic, appended = set(), set()
    write, append = runs.atomic_write_bytes, runs.append_history

    def spy_write(path, data):
        atomic.add(Path(path).name)
        write(path, data)

    def spy_append(path, rows):
        appended.add(Path(path).name)
        append(path, rows)

    monkeypatch.setattr(runs.files, "atomic_write_bytes", spy_write)
    monkeypatch.setattr(runs.files, "append_history", spy_append)
    config = build_config(room="1", generations=3, ga={"population": 12, "elites": 2,
                          "partners": 3}, steps=50, test_rooms="1", test_trials=1)  # fmt: skip
    train(config, out_dir=tmp_path / "run", checkpoint_seconds=0)
    files = {p.name for p in (tmp_path / "run").iterdir()}
    text = README.read_text()
    para = text[text.index("Each run directory holds") :]
    para = para[: para.index("\n\n")]
    said_appended = set(re.findall(r"except\s+`([^`]+)`", para))
    assert appended == said_appended == {runs.HISTORY}
    assert files - appended <= atomic and files == {
        runs.CONFIG, runs.HISTORY, runs.BEST, runs.TABLE_CSV, runs.TABLE_MD, runs.CHECKPOINT,
    }  # fmt: skip
