"""The bounding ceiling (issue 23 item 5): BIPOP restarts, warm starts, the re-test, the report.

Every number here is on the ``structured`` set, named explicitly (the default set may change).
"""

import csv
import json

import numpy as np
import pytest

import aemrs
from aemrs import _core
from aemrs.evolve.bipop import Restarts
from aemrs.evolve.cma import RETEST_POOL, CmaConfig
from aemrs.evolve.options import build_config
from aemrs.experiments import ceiling as ceil
from aemrs.experiments import warm
from aemrs.runs import load_genome
from aemrs.scoring.scores import read_scores
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room
from aemrs.training import cmaes
from aemrs.training.handon import cma_retest_seed
from aemrs.training.loop import TrainInterrupted
from aemrs.training.plan import plan_of
from clirun import fails, invoke
from stops import StopAt

pytest.importorskip("cma")

ROOM = ("structured:1",)


def _config(**kw):
    base = {"rooms": ROOM, "test_rooms": ROOM, "episodes": 24 * 30, "steps": 8,
            "test_trials": 2}  # fmt: skip
    return CmaConfig(**(base | kw))


def _restart_log(config, generations):
    """Replay ``generations`` flat generations; the BIPOP bookkeeping and each asked size."""
    strategy = plan_of(config).strategy
    state = strategy.init(config.seed)
    sizes = []
    for _ in range(generations):
        asked, state = strategy.ask(state)
        sizes.append(len(state.run.pending))
        state = strategy.tell(state, np.zeros(len(asked)))  # flat: cma stops at once
    return state, sizes


def test_restarts_happen_follow_bipop_and_are_deterministic():
    config = _config(restarts=3)
    state, sizes = _restart_log(config, 40)
    again, sizes2 = _restart_log(config, 40)
    r = state.run.restarts
    assert r.index >= 2 and r.large_evals > 0 and r.small_runs >= 1  # both regimes ran
    assert sizes == sizes2 and np.array_equal(state.es.mean, again.es.mean)
    assert {s % 24 for s in sizes} == {0} and max(sizes) >= 48  # a large population asked
    # the first large run doubles the population, as fmin's IPOP does
    first_large = next(s for s in sizes if s != 24)
    assert first_large == 48
    # no restarts: the run is one CMA-ES run of 24 a generation, stops ignored
    _, plain = _restart_log(_config(), 40)
    assert set(plain) == {24}


def test_the_regime_rule_by_hand():
    r = Restarts(restarts=2, popsize=24, sigma0=0.5)
    mean = np.zeros(_core.GENOME_SIZE)
    one = r.next_run(7, 100, mean)  # run 0 is small: 100 small evals, 0 large -> large
    assert (one.index, one.small, one.popsize, one.sigma) == (1, False, 48, 0.5)
    two = r.next_run(7, 480, mean)  # 100 small < 480 large -> small
    u1, u2 = seeding.generator(7, seeding.CMAES, 3, 2).uniform(size=2)
    assert two.small and two.popsize == 24 * max(1, int(2.0 ** (u2**2)))
    assert two.sigma == pytest.approx(0.5 * 0.01**u1)
    assert two.maxiter == pytest.approx(0.5 * 480 / two.popsize)
    three = r.next_run(7, 10, mean)  # 110 small < 480 large -> small again (not counted)
    assert three.small and r.small_runs == 2
    four = r.next_run(7, 1000, mean)  # 1110 small >= 480 large -> the 2nd large run
    assert not four.small and four.popsize == 24 * 4
    assert r.next_run(7, 1, mean) is None  # 2 large restarts used: none left
    assert len(r.ends) == 4


def test_warm_start_is_the_start_mean():
    x0 = tuple(np.linspace(-0.5, 0.5, _core.GENOME_SIZE))
    strategy = plan_of(_config(x0=x0)).strategy
    state = strategy.init(0)
    assert np.array_equal(state.es.mean, np.array(x0))
    plain = plan_of(_config()).strategy.init(0)
    r = 1.0
    want = seeding.generator(0, seeding.CMAES, 0).uniform(-r, r, _core.GENOME_SIZE)
    assert np.array_equal(plain.es.mean, want)
    with pytest.raises(ConfigError, match="cma x0"):
        _config(x0=(1.0, 2.0))
    assert CmaConfig.from_dict(_config(x0=x0).to_dict()) == _config(x0=x0)


def test_the_retest_hands_on_the_best_mean_over_its_episodes(tmp_path):
    config = _config(retest_episodes=50, restarts=1, trials=3, episodes=24 * 3 * 6, steps=40)
    result = aemrs.train(config, out_dir=tmp_path / "run")
    # the pool, rebuilt independently: every candidate of every generation, re-scored
    history = result.history
    assert len(history) == 6
    room = load_room("structured:1")
    doc = json.loads((tmp_path / "run" / "best.json").read_text())
    genome = np.array(doc["genome"])
    assert np.array_equal(genome, result.best_genome)

    def mean50(g):
        return np.mean([
            _core.evaluate(g[None, :], room, seed=cma_retest_seed(0, 0, t), steps=40)[0]
            for t in range(50)
        ])  # fmt: skip

    assert result.best_fitness == pytest.approx(mean50(genome), abs=1e-12)
    # no candidate the run kept re-tests better
    plan = plan_of(config)
    strategy = plan.strategy
    state = strategy.load(0, dict(np.load(tmp_path / "run" / "checkpoint.npz")))
    pool = strategy.candidates(state)
    assert len([c for c in pool if not np.isnan(c[0])]) == RETEST_POOL
    assert all(mean50(c[2]) <= result.best_fitness + 1e-12 for c in pool)


def test_resume_equals_uninterrupted_with_restarts_and_retest(tmp_path):
    config = _config(restarts=2, retest_episodes=5, episodes=24 * 20)
    whole = aemrs.train(config, out_dir=tmp_path / "whole")
    _, sizes = _restart_log(config, 20)
    assert max(sizes) > 24  # some cut below falls inside a CMA generation of several
    for cut in (4, 9, 13):
        out = tmp_path / f"cut{cut}"
        with pytest.raises(TrainInterrupted):
            aemrs.train(config, out_dir=out, callbacks=[StopAt(cut)], checkpoint_seconds=0)
        resumed = aemrs.train(None, out_dir=out, resume=True)
        assert resumed.resumed_from == cut + 1
        assert np.array_equal(resumed.best_genome, whole.best_genome)
        assert resumed.best_fitness == whole.best_fitness
        assert [h["best"] for h in resumed.history] == [h["best"] for h in whole.history]
        assert (out / "table.csv").read_text() == (tmp_path / "whole" / "table.csv").read_text()


@pytest.fixture(scope="module")
def ga_runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("ga")
    dirs = []
    for seed in (0, 1):
        config = build_config(room="structured:1", generations=2, room_set="structured",
                              ga={"population": 12, "elites": 2, "partners": 3},
                              seed=seed, steps=40, test_trials=2,
                              test_rooms="structured:1,structured:4")  # fmt: skip
        aemrs.train(config, out_dir=out / f"s{seed}")
        dirs.append(out / f"s{seed}")
    return dirs


def test_warm_start_ranks_the_ga_robots_per_room(ga_runs, tmp_path):
    robots = warm.robots(ga_runs)
    scores = {
        str(d): {r["room"]: float(r["mean_pct"]) for r in csv.DictReader(
            (d / "table.csv").open(encoding="utf-8"))}
        for d in ga_runs
    }  # fmt: skip
    assert len(scores) == 2
    best = warm.ranked(robots, ("structured:4",))
    mine = [float(np.mean([s.mean_pct for s in read_scores(d).scores
                           if s.spec == "structured:4"])) for d in ga_runs]  # fmt: skip
    assert best[0][0] == ga_runs[int(np.argmax(mine))] or mine[0] == mine[1]
    genome, _ = load_genome(best[1][0] / "best.json")
    assert warm.warm_start(robots, ("structured:4",), 1) == tuple(genome)
    assert warm.warm_start(robots, ("structured:4",), 2) == best[0][2]
    with pytest.raises(ConfigError, match="not tested in structured:6"):
        warm.ranked(robots, ("structured:6",))
    result = ceil.ceiling(("structured:4",), seeds=2, episodes=48, steps=20, test_trials=2,
                          warm_start=ga_runs, out_dir=tmp_path / "c")  # fmt: skip
    for seed, run in enumerate(result.rows[0].runs):
        assert run.config.x0 == best[seed][2]
    assert all("-w" in str(run.out_dir) for run in result.rows[0].runs)


def test_the_report_gives_every_seed_median_max_and_the_unreached(tmp_path):
    rooms = ("structured:1", "structured:4")
    result = ceil.ceiling(rooms, seeds=3, episodes=48, steps=200, test_trials=2,
                          out_dir=tmp_path)  # fmt: skip
    doc = (tmp_path / ceil.CEILING_MD).read_text(encoding="utf-8")
    assert "±" not in result.table
    one, four = result.labels  # "Room 1" or "Room 1 (structured)", as the default set is
    own = result.rows[1].scores[four]
    row = next(
        ln for ln in doc.splitlines() if ln.startswith(f"| {four} | ") and ln.count("|") == 8
    )
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1:4] == [f"{v:.1f}" for v in own]
    assert cells[4:6] == [f"{np.median(own):.1f}", f"{max(own):.1f}"]
    assert cells[6] == "75 / 71"
    cell = result.table.splitlines()[3].split(" | ")[2].removesuffix(" |")
    assert cell == f"**{np.median(own):.1f} [max {max(own):.1f}]**"
    # the paper values no controller reaches: recomputed from the per-seed scores
    paper = {one: (77, 71), four: (75, 71)}
    for case in (1, 2):
        missed = [(lb, paper[lb][case - 1], max(v for r in result.rows for v in r.scores[lb]))
                  for lb in (one, four)]  # fmt: skip
        missed = [m for m in missed if m[2] < m[1]]
        if missed:
            named = ", ".join(f"{lb} ({p}; the best found {b:.1f})" for lb, p, b in missed)
            assert f"Case {case}: no controller found here (any row, any seed, tested in " \
                f"the room) reaches the paper's value in {named}.\n" in doc  # fmt: skip
        else:
            assert f"Case {case}: some controller found here reaches" in doc
    assert "The optimiser: CMA-ES (population 24" in doc
    with (tmp_path / ceil.CEILING_CSV).open(encoding="utf-8", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["kind"] == "specialist"]
    assert float(rows[3]["max_pct"]) == max(own)
    assert float(rows[3]["median_pct"]) == pytest.approx(np.median(own))


def test_cli_preset_bounding_and_the_new_options(tmp_path, ga_runs):
    args = ("ceiling", "--rooms", "structured:1", "--episodes", 24 * 3, "--steps", 10,
            "--test-trials", 2, "--quiet")  # fmt: skip
    res = invoke(*args, "--preset", "bounding", "--seeds", 1, "--retest-episodes", 3,
                 "--out", tmp_path / "p")  # fmt: skip
    assert res.exit_code == 0, res.output
    (found,) = (tmp_path / "p").rglob("config.json")
    config = json.loads(found.read_text())["config"]
    assert (config["trials"], config["restarts"], config["retest_episodes"]) == (3, 9, 3)
    assert config["restart_generations"] == 150
    plain = invoke(*args, "--seeds", 1, "--restarts", 1, "--restart-generations", 2,
                   "--warm-start", ga_runs[0],
                   "--out", tmp_path / "w")  # fmt: skip
    assert plain.exit_code == 0, plain.output
    (found,) = (tmp_path / "w").rglob("config.json")
    config = json.loads(found.read_text())["config"]
    assert (config["trials"], config["restarts"], len(config["x0"])) == (1, 1, _core.GENOME_SIZE)
    assert config["restart_generations"] == 2 and "-r1g2-w" in str(found)
    fails("ceiling", "--growth", "1", "--warm-start", ga_runs[0], "--out", tmp_path / "g",
          message="drop --warm-start")  # fmt: skip


def test_a_bounding_run_is_the_same_run_in_memory_and_on_disk(tmp_path):
    config = _config(restarts=2, retest_episodes=3, trials=3, episodes=24 * 3 * 4)
    on_disk = cmaes.run(config, out_dir=tmp_path / "r")
    in_memory = cmaes.run(config)
    assert np.array_equal(on_disk.genome, in_memory.genome)
    assert on_disk.scores == in_memory.scores


def test_a_sweep_plans_bounding_cma_runs(tmp_path):
    res = invoke("sweep", "--strategy", "cma-es", "--rooms", "structured:1", "--episodes", 16,
                 "--popsize", 8, "--steps", 20, "--test-trials", 1, "--test-rooms",
                 "structured:2", "--restarts", 1, "--retest-episodes", 2, "--trials", 2,
                 "--quiet", "--out", tmp_path)  # fmt: skip
    assert res.exit_code == 0, res.output
    (found,) = tmp_path.rglob("config.json")
    config = json.loads(found.read_text())["config"]
    assert (config["restarts"], config["retest_episodes"], config["trials"]) == (1, 2, 2)


def test_study_ceiling_preset_reaches_the_ceiling(monkeypatch, tmp_path):
    """``study --ceiling-preset bounding``: the preset's seeds unless given, its search."""
    from aemrs.experiments import study as study_module
    from aemrs.experiments.study_plan import ceiling_search

    got = {}

    def fake(**kw):
        got.update(kw)
        raise KeyboardInterrupt

    monkeypatch.setattr(study_module, "study", fake)
    out = ("--out", tmp_path / "o", "--doc", tmp_path / "f.md", "--figure", tmp_path / "f.png")
    invoke("study", *out, "--ceiling-preset", "bounding", "--quiet")
    assert (got["ceiling_preset"], got["ceiling_seeds"]) == ("bounding", 10)
    invoke("study", *out, "--ceiling-preset", "bounding", "--ceiling-seeds", 3, "--quiet")
    assert got["ceiling_seeds"] == 3
    invoke("study", *out, "--quiet")
    assert (got["ceiling_preset"], got["ceiling_seeds"]) == (None, 2)
    assert ceiling_search("bounding") == {"trials": 3, "restarts": 9, "restart_generations": 150,
                                         "retest_episodes": 50}  # fmt: skip
    assert ceiling_search(None) == {}
    with pytest.raises(ConfigError, match="ceiling preset"):
        ceiling_search("loose")


def test_an_older_cma_config_without_the_search_keys_is_the_same_run():
    """Ceiling runs made before restarts, re-tests and warm starts are reused as they are."""
    d = _config().to_dict()
    for key in ("restarts", "retest_episodes", "x0"):
        del d[key]
    assert CmaConfig.from_dict(d) == _config()
    assert ceil.run_dir("o", _config()).parent.name == "e720-centre-additive-all-8steps-2trials"


def test_a_restart_cap_restarts_a_noisy_run_deterministically(tmp_path):
    """Under noise cma's criteria do not fire in a short run; the cap does, the same each time."""
    config = _config(restarts=2, restart_generations=3, steps=40, episodes=24 * 20)
    got = []
    for name in ("a", "b"):
        aemrs.train(config, out_dir=tmp_path / name)
        strategy = plan_of(config).strategy
        state = strategy.load(0, dict(np.load(tmp_path / name / "checkpoint.npz")))
        got.append(state)
    a, b = (s.run.restarts for s in got)
    assert a.index >= 2 and (a.index, a.small_runs, a.small_evals, a.large_evals) == (
        b.index, b.small_runs, b.small_evals, b.large_evals)  # fmt: skip
    assert a.large_evals > 0  # a large run happened: run 0 stopped at its cap of 3
    assert [len(e) for e in a.ends] == [len(e) for e in b.ends]
    assert all(np.array_equal(x, y) for x, y in zip(a.ends, b.ends, strict=True))
    uncapped = _config(restarts=2, steps=40, episodes=24 * 20)
    aemrs.train(uncapped, out_dir=tmp_path / "u")
    state = plan_of(uncapped).strategy.load(0, dict(np.load(tmp_path / "u" / "checkpoint.npz")))
    assert state.run.restarts.index == 0
    assert (tmp_path / "a" / "table.csv").read_text() == (tmp_path / "b" / "table.csv").read_text()
