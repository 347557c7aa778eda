"""``aemrs study`` (tiny settings) and the CMA-ES reference, as a user runs them."""

import csv
import dataclasses
import datetime
import json
import re

import numpy as np
import pytest
from scipy import stats

import aemrs
from aemrs import runs
from aemrs.sim.model import MODEL_OPTIONS
from aemrs.training import cmaes
from clirun import TINY as TINY_RUN
from clirun import fails, invoke

TINY = [
    "--seeds", "2", "--confirm-seeds", "3", *TINY_RUN,
    "--cma-episodes", "144", "--cma-popsize", "8", "--ceiling-episodes", "24",
    "--ceiling-seeds", "1", "--quiet",
]  # fmt: skip
SETS = ("paper", "structured")  # ROOM_SETS order: the default first


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    paths = {"out": root / "runs", "doc": root / "docs" / "fidelity.md",
             "figure": root / "docs" / "img" / "fidelity.png"}  # fmt: skip
    args = ["study", *TINY, "--threads", "2",
            *(x for k, p in paths.items() for x in (f"--{k}", p))]  # fmt: skip
    res = invoke(*args)
    assert res.exit_code == 0, res.output
    return paths, args, res


def _row(doc, title, n=0):
    """The cells of the ``n``-th table row titled ``title`` (one per set: the default first)."""
    lines = [ln for ln in doc.splitlines() if ln.startswith(f"| {title} ")]
    return [c.strip() for c in lines[n].strip("|").split("|")]


def _bases(doc):
    pattern = r"### The (\w+) set\n\nEvery row at .*?; base reading \*\*(\w+)\*\*"
    return dict(re.findall(pattern, doc))


def _table_means(run_dir, rooms=range(1, 7)):
    with (run_dir / runs.TABLE_CSV).open() as fh:
        # "Room 3" (structured) or "Room 3 (paper)"
        by_room = {int(r["room"].split()[1]): float(r["mean_pct"]) for r in csv.DictReader(fh)}
    return float(np.mean([by_room[n] for n in rooms]))


def _ci(values):
    mean, half = np.mean(values), stats.t.ppf(0.975, len(values) - 1) * stats.sem(values)
    return f"{mean:.1f} ± {half:.1f}"


def test_study_writes_the_doc_and_the_figures(made):
    paths, _, res = made
    doc = paths["doc"].read_text()
    bases = _bases(doc)
    assert list(bases) == list(SETS) and set(bases.values()) <= set(aemrs.FITNESS_RULES)
    for title in ("fitness footprint", "fitness centre", "noise multiplicative", "noise additive",
                  "crossover one-point",
                  "scheme literal", "trials 3", "select best-ever",
                  "CMA-ES generalist (reference)", "paper (one run per case)"):  # fmt: skip
        assert doc.count(f"| {title}") == 2, title  # one table per set
    for room_set, base in bases.items():
        assert (f"### The {room_set} set: case 1 against case 2, {base} reading, fresh seeds "
                "100-102") in doc  # fmt: skip
        assert f"### The {room_set} set ({base} reading)\n\n| trained on |" in doc  # ceiling
        assert f"(img/fidelity-{room_set}.png)" in doc
    assert "| cause | change from the base | paper set | structured set |" in doc
    assert "| rooms | the other room set (its base row; case 1 only) |" in doc
    assert (
        "the reading and the noise model were chosen on the `structured` set against both"
        in doc.lower()
    )
    assert "Seeds 100-102 are the confirmation's alone" in doc
    assert doc.count("Seeds whose six-room average reaches the paper's: case 1 ") == 2
    assert "76.5" in doc and "61.7" in doc and "(img/fidelity.png)" in doc
    assert "## Conclusion" in doc and res.stdout and res.stdout.strip() in doc
    assert f"aemrs {aemrs.__version__}" in doc and "aemrs study --seeds 2" in doc
    assert "of wall time" in doc and "{{" not in doc and "{%" not in doc
    assert "From an empty runs directory the study's runs take " in doc
    assert "[`fidelity-manifest.json`](fidelity-manifest.json)" in doc
    import matplotlib.image

    figure = paths["figure"]
    for png in (figure, *(figure.with_name(f"fidelity-{s}.png") for s in SETS)):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
        image = matplotlib.image.imread(png)
        assert image.shape[0] > 400 and image.shape[1] > 700 and image.std() > 0.05, png


def _configs(root, strategy):
    """The ``config.json`` files below ``root`` of the runs of ``strategy`` (ga, cma-es)."""
    found = sorted(root.rglob(runs.CONFIG))
    return [p for p in found if json.loads(p.read_text())["strategy"] == strategy]


PAPER = {1: (77.0, 82.5, 81.4, 75.0, 74.0, 69.0), 2: (71.0, 65.0, 66.0, 71.0, 68.0, 29.0)}
"""The paper's Table 1, rooms 1-6 (written out here: the tests' own copy)."""
ROW_SLUGS = {"fitness footprint": "footprint", "fitness centre": "centre"}


def _row_dir(out, title, base):
    """A row's runs: ``OUT/<reading>`` for the reading rows, ``OUT/<slug>/<base>`` else."""
    if title in ROW_SLUGS:
        return out / ROW_SLUGS[title]
    return out / title.replace(" ", "-") / base


def _episodes(run_dir):
    """Room number -> the run's test episodes (%), its best genome tested again (public API)."""
    settings = json.loads((run_dir / runs.CONFIG).read_text())
    cfg = settings["config"]
    genome, _ = runs.load_genome(run_dir / runs.BEST)
    tests = aemrs.test_genome(genome, cfg["test_rooms"], trials=cfg["test_trials"],
                              seed=settings["seed"], steps=cfg["steps"],
                              noise_model=cfg["noise_model"], fitness=cfg["fitness"],
                              **{k: cfg[k] for k in MODEL_OPTIONS})  # fmt: skip
    return {int(t.spec.split(":")[1]): 100 * np.asarray(t.fitness) for t in tests}


def _two_sided(a, b):
    d = np.subtract(a, b)
    if np.all(d == d[0]):  # scipy gives NaN; the doc's convention: p = 1 for no difference
        return 1.0 if d[0] == 0 else 0.0
    return float(stats.ttest_rel(a, b).pvalue)


def _diff_text(a, b):
    d = np.subtract(a, b)
    mean, half = d.mean(), stats.t.ppf(0.975, d.size - 1) * stats.sem(d)
    half = 0.0 if np.all(d == d[0]) else half
    return f"{mean:+.1f} [{mean - half:+.1f}, {mean + half:+.1f}]"


def _holm(ps):
    """Holm by its definition: the k-th smallest, max over j <= k of (m - j) p_(j), capped."""
    m, order = len(ps), sorted(range(len(ps)), key=lambda i: ps[i])
    return {i: min(1.0, max((m - j) * ps[order[j]] for j in range(k + 1)))
            for k, i in enumerate(order)}  # fmt: skip


def _bh(ps):
    """BH by its definition: the k-th smallest, min over j >= k of m p_(j) / (j + 1), capped."""
    m, order = len(ps), sorted(range(len(ps)), key=lambda i: ps[i])
    return {i: min(1.0, min(m * ps[order[j]] / (j + 1) for j in range(k, m)))
            for k, i in enumerate(order)}  # fmt: skip


def _pct(values, x):
    got = stats.percentileofscore(np.ravel(values), x, kind="mean")
    return "<1" if 0 < got < 1 else ">99" if 99 < got < 100 else f"{got:.0f}"


def _case_numbers(root, case, seeds, rooms=range(1, 7)):
    """Per-seed average over ``rooms``, |mean - paper| per room, single-episode averages."""
    per_seed = [_table_means(root / f"case{case}-s{s}", rooms) for s in seeds]
    eps = [_episodes(root / f"case{case}-s{s}") for s in seeds]
    per_trial = [np.mean([e[k] for k in rooms], axis=0) for e in eps]
    return per_seed, eps, per_trial


def test_doc_numbers_are_the_run_dirs_tables(made):
    paths, _, _ = made
    doc = paths["doc"].read_text()
    cells, ps = {}, []
    for n, (room_set, base) in enumerate(_bases(doc).items()):
        out = paths["out"] / room_set
        for title in ("fitness footprint", "fitness centre", "noise multiplicative",
                      "noise additive", "crossover one-point", "scheme literal", "trials 3",
                      "select best-ever", "select best-of-run", "select retest",
                      "random search", "contacts slide", "sensor range 100",
                      "start heading random", "actuator noise"):  # fmt: skip
            root, row = _row_dir(out, title, base), _row(doc, title, n)
            six = {c: _case_numbers(root, c, (0, 1)) for c in (1, 2)}
            unseen = {c: [_table_means(root / f"case{c}-s{s}", (4, 5, 6)) for s in (0, 1)]
                      for c in (1, 2)}  # fmt: skip
            assert row[2] == _ci(six[1][0]) and row[3] == _ci(six[2][0]), title
            for c in (1, 2):
                by_room = [np.mean([_table_means(root / f"case{c}-s{s}", (k,)) for s in (0, 1)])
                           for k in range(1, 7)]  # fmt: skip
                distance = np.mean(np.abs(np.subtract(by_room, PAPER[c])))
                pct = _pct(six[c][2], np.mean(PAPER[c]))
                assert row[3 + c] == f"{distance:.1f} ({pct})", (title, c)
            for col, (a, b) in ((6, (six[1][0], six[2][0])), (7, (unseen[1], unseen[2]))):
                cells[len(ps)] = (row[col], _diff_text(a, b))
                ps.append(_two_sided(a, b))
            assert row[8] == "2"
        # the CMA-ES row: trained on case 1's rooms, its six-room average over the seeds
        cma = [_table_means(out / "cmaes-rooms-1-3" / base / f"s{s}") for s in (0, 1)]
        assert _row(doc, "CMA-ES generalist (reference)", n)[2] == _ci(cma)
        for config in _configs(out / "cmaes-rooms-1-3", "cma-es"):
            cfg = json.loads(config.read_text())["config"]
            assert cfg["rooms"] == [f"{room_set}:{k}" for k in (1, 2, 3)]
            assert cfg["test_rooms"] == [f"{room_set}:{k}" for k in range(1, 7)]
        # the ceiling: one specialist per room, trained and tested in the set's rooms
        settings = _configs(out / "ceiling", "cma-es")
        assert len(settings) == 6
        trained = {json.loads(p.read_text())["config"]["rooms"][0] for p in settings}
        assert trained == {f"{room_set}:{k}" for k in range(1, 7)}
        for config in _configs(out, "ga"):
            cfg = json.loads(config.read_text())["config"]
            assert cfg["test_rooms"] == [f"{room_set}:{k}" for k in range(1, 7)], config
    # the row-level tests: two per row and set, Benjamini-Hochberg over all of them
    assert len(ps) == 60  # 2 sets x 15 rows x (six rooms, rooms 4-6)
    q = _bh(ps)
    for i, (cell, diff) in cells.items():
        assert cell == f"{diff}, q = {aemrs.experiments.stats.fmt_p(q[i])}", (i, cell)


def test_the_confirmation_is_fresh_seeds_paired_holm_and_percentiles(made):
    paths, _, _ = made
    doc = paths["doc"].read_text()
    fmt_p = aemrs.experiments.stats.fmt_p
    for room_set, base in _bases(doc).items():
        root, seeds = paths["out"] / room_set / base, (100, 101, 102)
        numbers = {c: _case_numbers(root, c, seeds) for c in (1, 2)}
        per_room = {c: {k: [_table_means(root / f"case{c}-s{s}", (k,)) for s in seeds]
                        for k in range(1, 7)} for c in (1, 2)}  # fmt: skip
        p = [_two_sided(per_room[1][k], per_room[2][k]) for k in range(1, 7)]
        holm = _holm(p)
        suffix = "" if room_set == aemrs.DEFAULT_ROOM_SET else f" ({room_set})"
        for k in range(1, 7):
            row = _row(doc, f"Room {k}{suffix}")
            assert row[1] == _ci(per_room[1][k]) and row[2] == _ci(per_room[2][k])
            for c in (1, 2):
                distance = abs(np.mean(per_room[c][k]) - PAPER[c][k - 1])
                pct = _pct([e[k] for e in numbers[c][1]], PAPER[c][k - 1])
                assert row[4 + c] == f"{distance:.1f} ({pct})", (room_set, k, c)
            assert row[7] == _diff_text(per_room[1][k], per_room[2][k])
            assert row[8] == fmt_p(p[k - 1]) and row[9] == fmt_p(holm[k - 1]), (room_set, k)
        six = _diff_text(numbers[1][0], numbers[2][0])
        assert f"- Case 1 - case 2 on the six-room average: {six} points (two-sided p = " \
            f"{fmt_p(_two_sided(numbers[1][0], numbers[2][0]))}), against the paper's +14.8:" \
            in doc  # fmt: skip
        d = np.subtract(numbers[1][0], numbers[2][0])
        lo, hi = d.mean() - stats.t.ppf(0.975, 2) * stats.sem(d), \
            d.mean() + stats.t.ppf(0.975, 2) * stats.sem(d)  # fmt: skip
        says = (f"the CI {'includes' if lo <= 14.8167 <= hi else 'excludes'} the paper's effect "
                f"and {'includes' if lo <= 0 <= hi else 'excludes'} zero")  # fmt: skip
        assert f"{six} points (two-sided p" in doc and says in doc
        unseen = {c: [_table_means(root / f"case{c}-s{s}", (4, 5, 6)) for s in seeds]
                  for c in (1, 2)}  # fmt: skip
        assert f"- Case 1 - case 2 on rooms 4-6: {_diff_text(unseen[1], unseen[2])} points" in doc
        # no row of the study ran a confirmation seed
        rows = {json.loads(p.read_text())["seed"] for p in paths["out"].rglob(runs.CONFIG)
                if "case" in json.loads(p.read_text())["config"]} - set(seeds)  # fmt: skip
        assert rows == {0, 1}


def test_the_manifest_lists_every_run_with_its_settings_and_times(made):
    paths, _, _ = made
    manifest = json.loads(paths["doc"].with_name("fidelity-manifest.json").read_text())
    assert manifest["format"] == "aemrs-study-manifest" and manifest["sets"] == list(SETS)
    assert manifest["seeds"] == {"rows": [0, 1], "confirmation": [100, 101, 102],
                                 "ceiling": [0]}  # fmt: skip
    listed = {r["run"]: r for r in manifest["runs"]}
    on_disk = {p.parent.relative_to(paths["out"]).as_posix() for p in
               paths["out"].rglob(runs.CONFIG)}  # fmt: skip
    assert set(listed) == on_disk and len(listed) == len(manifest["runs"])
    for name, entry in listed.items():
        run = paths["out"] / name
        settings = json.loads((run / runs.CONFIG).read_text())
        group = manifest["settings"][entry["settings"]]
        assert group["config"] | {"seed": entry["seed"]} == settings["config"] | {
            "seed": settings["seed"]
        }
        assert group["rooms"] == settings["rooms"] and group["strategy"] == settings["strategy"]
        start = datetime.datetime.fromisoformat(entry["start"])
        end = datetime.datetime.fromisoformat(entry["end"])
        assert start <= end and abs(start.timestamp() - (run / runs.CONFIG).stat().st_mtime) < 1
        assert abs(end.timestamp() - (run / runs.TABLE_CSV).stat().st_mtime) < 1
    assert {p for r in manifest["runs"] for p in r["parts"]} == {
        "footprint",
        "centre",
        "noise-multiplicative",
        "noise-additive",
        "crossover-one-point",
        "scheme-literal",
        "trials-3",
        "select-best-ever",
        "select-best-of-run",
        "select-retest",
        "random-search",
        "contacts-slide",
        "sensor-range-100",
        "start-heading-random",
        "actuator-noise",
        "cmaes",
        "ceiling",
        "confirmation",
    }


def test_the_causes_table_is_the_rows_distances(made):
    paths, _, _ = made
    doc = paths["doc"].read_text()
    bases = _bases(doc)

    def distance(n, title, case):
        return float(_row(doc, title, n)[3 + case].split()[0])

    def both(n, title):  # mean of a row's two distance columns
        return (distance(n, title, 1) + distance(n, title, 2)) / 2

    for n, base in enumerate(bases.values()):
        other = next(f for f in aemrs.FITNESS_RULES if f != base)
        col = 2 + n
        reading = _row(doc, "reading")[col]
        assert float(reading) == pytest.approx(
            both(n, f"fitness {other}") - both(n, f"fitness {base} (base)"), abs=0.151
        )  # each printed value is rounded to 0.1: 0.05 each side of the difference, 0.05 on it
        noise = _row(doc, "noise", 0)[col]
        assert float(noise) == pytest.approx(
            both(n, "noise multiplicative") - both(n, f"fitness {base} (base)"), abs=0.151
        )
        left = _row(doc, "left")[col]
        assert float(left) == pytest.approx(both(n, f"fitness {base} (base)"), abs=0.06)
        optimiser = _row(doc, "optimiser")[col]  # case 1 alone
        cma = distance(n, "CMA-ES generalist (reference)", 1)
        assert float(optimiser) == pytest.approx(cma - distance(n, f"fitness {base} (base)", 1),
                                                 abs=0.151)  # fmt: skip
    rooms = [float(v) for v in _row(doc, "rooms")[2:]]
    assert rooms[0] == pytest.approx(-rooms[1], abs=0.01)
    names = list(bases)  # case 1 alone: the first set's value is the other's d1 - its own
    d1 = {name: distance(n, f"fitness {bases[name]} (base)", 1) for n, name in enumerate(names)}
    assert rooms[0] == pytest.approx(d1[names[1]] - d1[names[0]], abs=0.101)


def test_rerunning_the_study_trains_nothing(made):
    paths, args, _ = made
    files = sorted(paths["out"].rglob(runs.HISTORY)) + sorted(paths["out"].rglob(runs.BEST))
    # per set: 15 rows x 4 runs, 6 confirmation runs, 2 CMA-ES generalists, 6 specialists
    assert len(files) == 2 * 2 * (15 * 4 + 6 + 2 + 6)
    before = {p: p.stat().st_mtime_ns for p in files}
    old = paths["doc"].read_text()
    before_manifest = json.loads(paths["doc"].with_name("fidelity-manifest.json").read_text())
    old_ended = before_manifest["ended"]
    res = invoke(*args)
    assert res.exit_code == 0, res.output
    assert {p: p.stat().st_mtime_ns for p in files} == before
    new = paths["doc"].read_text()
    for room_set in SETS:
        assert f"in the {room_set} set it trained 0 of the 66 GA runs and 0 of the 8 CMA" in new
    strip = re.compile(r"This invocation took .*")  # the wall time and the work done differ
    assert strip.sub("", new) == strip.sub("", old)
    manifest = json.loads(paths["doc"].with_name("fidelity-manifest.json").read_text())
    assert manifest["runs"] == before_manifest["runs"] and manifest["ended"] >= old_ended


def test_study_bad_options_exit_2(tmp_path):
    out = ["--out", tmp_path / "r", "--doc", tmp_path / "f.md", "--figure", tmp_path / "f.png"]
    fails("study", *out, "--confirm-first-seed", "15", message="must be fresh")
    fails("study", *out, "--seeds", "120", message="seed 100 is a row's or a design's")
    fails("study", *out, "--rows", "trials-3,nope", message="'nope'")
    (tmp_path / "f-manifest.json").mkdir()
    fails("study", *out, message="manifest")
    (tmp_path / "f-manifest.json").rmdir()
    fails("study", *TINY, "--out", tmp_path / "r", "--doc", tmp_path / "f.md",
          "--figure", tmp_path / "f.jpg", message=".png")  # fmt: skip
    fails("study", *out, "--population", "1", message="population")
    fails("study", *out, "--mutation-rate", "2", message="'--mutation-rate'")
    fails("study", *out, "--cma-episodes", "10", message="cma episodes")
    fails("study", *out[:2], *out[4:], "--doc", tmp_path, message="directory")
    fails("study", *out, "--seeds", "0", message="--seeds")
    fails("study", *out, "--ceiling-episodes", "10", message="cma episodes")
    fails("study", *out, "--ceiling-seeds", "0", message="--ceiling-seeds")
    fails("study", *out, "--set", "nope", message="--set")
    assert not (tmp_path / "r").exists()  # nothing ran


# --------------------------------------------------------------------------- CMA-ES


def test_cmaes_budget_seeding_and_replay(tmp_path):
    config = cmaes.CmaConfig(seed=3, episodes=6 * 8 * 3 + 5, popsize=8, steps=60, test_trials=2)
    assert config.generations == 3 and config.episodes_used == 144
    np.random.seed(1)
    first = cmaes.run(config, out_dir=tmp_path / "a")
    np.random.seed(2)  # numpy's global RNG plays no part
    np.random.rand(50)
    second = cmaes.run(config)
    assert np.array_equal(first.genome, second.genome) and first.scores == second.scores
    assert first.trained and first.generation == 2
    history = runs.read_history(tmp_path / "a" / runs.HISTORY)
    assert [r["generation"] for r in history] == [0, 1, 2]
    assert history[-1]["best"] == first.fitness
    # the saved genome is tested like a trained individual, and eval reproduces the table
    genome, doc = runs.load_genome(tmp_path / "a" / runs.BEST)
    tests = aemrs.test_genome(genome, [str(n) for n in range(1, 7)], trials=2, seed=3,
                              steps=60, fitness=config.fitness,
                              noise_model=config.noise_model)  # fmt: skip
    assert [t.mean_pct for t in tests] == list(first.scores.values())
    assert doc["config"]["optimizer"] == "cma-es"
    res = invoke("eval", tmp_path / "a" / runs.BEST, "--trials", "2", "--out", tmp_path / "e")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "e" / runs.TABLE_CSV).read_text() == (
        tmp_path / "a" / runs.TABLE_CSV
    ).read_text()
    # reused when finished; refused when the settings differ
    mtime = (tmp_path / "a" / runs.HISTORY).stat().st_mtime_ns
    again = cmaes.run(config, out_dir=tmp_path / "a")
    assert not again.trained and again.scores == first.scores
    assert (tmp_path / "a" / runs.HISTORY).stat().st_mtime_ns == mtime
    settings = json.loads((tmp_path / "a" / runs.CONFIG).read_text())
    assert cmaes.CmaConfig.from_dict(settings["config"]) == config
    with pytest.raises(aemrs.ConfigError, match="other settings"):
        cmaes.run(dataclasses.replace(config, rooms=("1",)), out_dir=tmp_path / "a")
    # and refused when another model version made it (its scores would be another world's)
    settings["model_version"] = aemrs._core.MODEL_VERSION - 1
    (tmp_path / "a" / runs.CONFIG).write_text(json.dumps(settings))
    with pytest.raises(aemrs.ConfigError, match="model version"):
        cmaes.run(config, out_dir=tmp_path / "a")


def test_cmaes_candidates_are_scored_with_one_evaluate_per_room(monkeypatch):
    calls = []
    real = aemrs._core.evaluate

    def spy(genomes, room, **kw):
        calls.append(np.asarray(genomes).shape)
        return real(genomes, room, **kw)

    monkeypatch.setattr(aemrs._core, "evaluate", spy)
    cmaes.run(cmaes.CmaConfig(episodes=6 * 8 * 2, popsize=8, steps=30, test_trials=2))
    assert calls[:12] == [(8, aemrs.GENOME_SIZE)] * 12  # 2 generations x 6 rooms
    assert (8, aemrs.GENOME_SIZE) not in calls[12:]  # then the test of the handed-on genome


def test_cmaes_trials_average_streams_and_trial_0_is_the_one_trial_stream(monkeypatch):
    seeds = []
    real = aemrs._core.evaluate

    def spy(genomes, room, **kw):
        seeds.append(kw["seed"])
        return real(genomes, room, **kw)

    monkeypatch.setattr(aemrs._core, "evaluate", spy)
    two = cmaes.CmaConfig(episodes=2 * 8 * 2 * 2, popsize=8, steps=30, trials=2,
                          rooms=("structured:1", "structured:2"))  # fmt: skip
    assert two.generations == 2 and two.episodes_used == 64
    cmaes.run(two)
    derive = aemrs.sim.seeding.derive
    assert seeds[:8] == [derive(0, aemrs.sim.seeding.CMAES, 2, g, r, *([t] if t else []))
                     for g in range(2) for r in range(2) for t in range(2)]  # fmt: skip
    assert len(set(seeds[:8])) == 8
    seeds.clear()
    one = dataclasses.replace(two, trials=1, episodes=2 * 8 * 2)
    cmaes.run(one)
    assert seeds[:4] == [
        derive(0, aemrs.sim.seeding.CMAES, 2, g, r) for g in range(2) for r in range(2)
    ]
    # a saved config from before trials existed reads as one trial
    saved = one.to_dict()
    del saved["trials"]
    assert cmaes.CmaConfig.from_dict(saved) == one
    with pytest.raises(aemrs.ConfigError, match="2 rooms x 2 trials = 32 episodes"):
        dataclasses.replace(two, episodes=31)


@pytest.mark.parametrize(
    ("command", "target"),
    [
        ("study", "aemrs.experiments.study.study"),
        ("reproduce", "aemrs.experiments.reproduce.reproduce"),
    ],
)
def test_ctrl_c_exits_130(command, target, monkeypatch, tmp_path):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(target, interrupted)
    res = invoke(command, "--out", tmp_path / "r", "--quiet")
    assert res.exit_code == 130, res.output
    assert "Run the same command to continue" in res.stderr


@pytest.mark.parametrize("role", ["rooms", "test_rooms"])
def test_a_finished_cmaes_run_whose_room_changed_is_refused(tmp_path, role):
    """config.json records each training and test room's content key; a changed one is named."""
    room = tmp_path / "x.toml"
    room.write_text(aemrs.Room.bundled(1).to_toml())
    rooms = {"rooms": ("2",), "test_rooms": ("3",), role: (str(room),)}
    config = cmaes.CmaConfig(episodes=16, popsize=8, steps=60, test_trials=2, **rooms)
    out = tmp_path / "cma"
    first = cmaes.run(config, out_dir=out)
    settings = json.loads((out / runs.CONFIG).read_text())
    from aemrs.sim.rooms import room_id

    kind = "train" if role == "rooms" else "test"
    assert settings["rooms"][kind] == {str(room): room_id(aemrs.Room.bundled(1))}
    assert not cmaes.run(config, out_dir=out).trained  # unchanged: reused
    room.write_text(aemrs.Room.bundled(2).to_toml())  # same file, another room
    mtime = (out / runs.TABLE_CSV).stat().st_mtime_ns
    with pytest.raises(aemrs.ConfigError, match=rf"config\.json: .*room {re.escape(str(room))}"):
        cmaes.run(config, out_dir=out)
    assert (out / runs.TABLE_CSV).stat().st_mtime_ns == mtime and first.trained
    del settings["rooms"]  # a config.json that records no rooms: cannot be checked
    (out / runs.CONFIG).write_text(json.dumps(settings))
    with pytest.raises(aemrs.ConfigError, match=r"config\.json: .*rooms"):
        cmaes.run(config, out_dir=out)


def test_the_study_of_one_set_trains_and_tests_there_only(tmp_path):
    paths = {"out": tmp_path / "runs", "doc": tmp_path / "f.md", "figure": tmp_path / "f.png"}
    two = [a if TINY[i - 1] != "--confirm-seeds" else "2" for i, a in enumerate(TINY)]
    res = invoke("study", *two, "--set", "paper",
                 *(x for k, p in paths.items() for x in (f"--{k}", p)))  # fmt: skip
    assert res.exit_code == 0, res.output
    doc = paths["doc"].read_text()
    assert list(_bases(doc)) == ["paper"] and "--set paper" in doc and "aemrs study" in doc
    assert "| cause | change from the base | paper set |" in doc
    assert _row(doc, "rooms")[2] == "—"  # no other set to compare with
    assert [p.name for p in paths["out"].iterdir()] == ["paper"]
    for config in _configs(paths["out"], "ga"):
        cfg = json.loads(config.read_text())["config"]
        assert cfg["schedule"][0]["room"] == "paper:1", config
        assert cfg["test_rooms"] == [f"paper:{n}" for n in range(1, 7)]
    for settings in _configs(paths["out"], "cma-es"):
        assert json.loads(settings.read_text())["config"]["rooms"][0].startswith("paper:")


def test_a_partial_study_runs_only_the_rows_it_names(tmp_path):
    paths = {"out": tmp_path / "runs", "doc": tmp_path / "f.md", "figure": tmp_path / "f.png"}
    res = invoke("study", *TINY, "--set", "paper", "--rows", "trials-3",
                 *(x for k, p in paths.items() for x in (f"--{k}", p)))  # fmt: skip
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (paths["out"] / "paper").iterdir() if p.is_dir()) == [
        "centre",
        "footprint",
        "trials-3",
    ]
    doc = paths["doc"].read_text()
    assert "**A partial study** (`--rows`): `noise-multiplicative`" in doc and "`ceiling`" in doc
    assert "--rows trials-3" in doc and "The confirmation did not run (`--rows`)" in doc
    assert "The ceiling did not run (`--rows`)." in doc
    assert "| trials 3 |" in doc and "| noise additive |" not in doc
    assert "CMA-ES generalist (reference)" not in doc
    for cause in ("noise", "optimiser", "ceiling"):
        assert _row(doc, cause)[2] == "—", cause
    manifest = json.loads((tmp_path / "f-manifest.json").read_text())
    assert len(manifest["runs"]) == 3 * 4 and manifest["seeds"]["confirmation"] == []


def test_episode_scores_are_the_runs_trials_and_refuse_another_world(tmp_path):
    from aemrs.experiments.episodes import episode_scores

    config = cmaes.CmaConfig(episodes=16, popsize=8, steps=60, test_trials=3,
                             rooms=("structured:2",),
                             test_rooms=("structured:1", "structured:4"))  # fmt: skip
    cmaes.run(config, out_dir=tmp_path / "c")
    got = episode_scores(tmp_path / "c")
    with (tmp_path / "c" / runs.TABLE_CSV).open() as fh:
        table = list(csv.DictReader(fh))
    assert list(got) == ["structured:1", "structured:4"]
    assert all(v.shape == (3,) for v in got.values())
    for row in table:  # the trials' mean, sd, min and max are the run's table.csv
        trials = got[row["spec"]]
        assert trials.mean() == pytest.approx(float(row["mean_pct"]), abs=1e-9)
        assert trials.std(ddof=1) == pytest.approx(float(row["std_pct"]), abs=1e-9)
        assert (trials.min(), trials.max()) == pytest.approx(
            (float(row["min_pct"]), float(row["max_pct"])), abs=1e-9
        )
    text = (tmp_path / "c" / runs.TABLE_CSV).read_text()
    (tmp_path / "c" / runs.TABLE_CSV).write_text(text.replace(table[0]["mean_pct"], "12.5", 1))
    with pytest.raises(aemrs.ConfigError, match="another world"):
        episode_scores(tmp_path / "c")
    (tmp_path / "c" / runs.BEST).unlink()
    with pytest.raises(aemrs.ConfigError, match="not finished"):
        episode_scores(tmp_path / "c")


def test_the_open_choices_table_is_the_rows_distances_and_the_rule(made):
    paths, _, _ = made
    doc = paths["doc"].read_text()
    bases = _bases(doc)
    assert "a choice becomes a default only if it brings both cases closer" in doc
    for title in ("select best-of-run", "select retest", "contacts slide", "sensor range 100",
                  "start heading random", "actuator noise"):  # fmt: skip
        (line,) = [ln for ln in doc.splitlines() if ln.startswith(f"| `{title}` | ")]
        cells = [c.strip() for c in line.strip("|").split("|")]
        closer = []
        for n, base in enumerate(bases.values()):
            row, ref = _row(doc, title, n), _row(doc, f"fitness {base} (base)", n)
            want = [float(row[3 + c].split()[0]) - float(ref[3 + c].split()[0]) for c in (1, 2)]
            got = [float(v) for v in cells[1 + n].split(" / ")]
            assert got == pytest.approx(want, abs=0.101), (title, n)
            closer += got
            # whether case 1 > case 2 holds: the row's six-room paired difference and its CI
            diff = row[6].split(", q = ")[0]
            lo, hi = (float(v) for v in diff.split("[")[1].rstrip("]").split(", "))
            says = "holds" if lo > 0 else "reversed" if hi < 0 else "unsettled"
            assert cells[1 + len(bases) + n] == f"{diff}: {says}", (title, n)
        verdict = "yes" if all(v < 0 for v in closer) else "no"
        assert cells[-1].startswith(verdict), (title, cells)
