"""The strategies behind one interface (aemrs.evolve.strategy): pinned results, ask / tell."""

import hashlib
import json

import numpy as np
import pytest

import aemrs
from aemrs import runs
from aemrs.evolve.cma import CmaES
from aemrs.evolve.config import GAConfig
from aemrs.evolve.ga import GA, next_generation, random_population
from aemrs.sim import seeding
from aemrs.training import cmaes
from aemrs.training.loop import TrainInterrupted
from clirun import invoke
from stops import StopAt

pytest.importorskip("cma")

PINNED = [
    (
        cmaes.CmaConfig(
            seed=3,
            episodes=2 * 8 * 6,
            popsize=8,
            steps=40,
            test_trials=2,
            rooms=("structured:1", "structured:4"),
            test_rooms=("structured:2", "structured:4"),
        ),
        "a79a8aea919dc71bac6e9951dc2de7f5b78d9eb51849346ad14711c3efc139ed",
        0.7195121951219512,
        5,
        "6a4d28c4dffe5bc707e364c39bc6a6bb9ef8e60708ad238fdb17d89d928e3288",
        {"structured:2": 68.29268292682927, "structured:4": 40.243902439024396},
    ),
    (
        cmaes.CmaConfig(
            seed=1,
            episodes=2 * 6 * 2 * 3 + 7,
            popsize=6,
            steps=30,
            test_trials=2,
            rooms=("paper:1", "structured:3"),
            test_rooms=("structured:2",),
            trials=2,
        ),
        "92f9594ff35203e073d7181309538fcaa28e8072716fafa4b40a361db99aee54",
        0.935483870967742,
        2,
        "4ded8de345e87e01e36203f1755a015a2bed189d2aae16041adfd70c015898ed",
        {"structured:2": 87.09677419354838},
    ),
]


def _history_key(out):
    rows = runs.read_history(out / runs.HISTORY)
    fields = ("best", "elite_mean", "mean", "worst", "best_so_far")
    return hashlib.sha256(repr([tuple(r[f] for f in fields) for r in rows]).encode()).hexdigest()


@pytest.mark.parametrize(("config", "genome", "fitness", "generation", "history", "scores"), PINNED)
def test_a_small_cmaes_run_gives_the_pinned_numbers(
    tmp_path, config, genome, fitness, generation, history, scores
):
    """Pinned before CMA-ES moved behind the strategy interface: the same numbers since."""
    got = cmaes.run(config, out_dir=tmp_path / "r")
    assert hashlib.sha256(got.genome.tobytes()).hexdigest() == genome
    assert (got.fitness, got.generation, got.scores) == (fitness, generation, scores)
    assert _history_key(tmp_path / "r") == history


def _files(out):
    """A run folder's files, the history's times left out, the checkpoint as its arrays."""
    got = {}
    for path in sorted(out.iterdir()):
        if path.name == runs.HISTORY:
            rows = runs.read_history(path)
            got[path.name] = [{k: v for k, v in r.items() if k != "seconds"} for r in rows]
        elif path.name == runs.CHECKPOINT:
            state, arrays = runs.load_checkpoint(path)
            got[path.name] = (state, {k: v.tolist() for k, v in arrays.items()})
        else:
            got[path.name] = path.read_bytes()
    return got


@pytest.mark.parametrize("stop", [0, 2, 4])
def test_an_interrupted_cmaes_run_resumes_to_the_same_files(tmp_path, stop):
    """Ctrl-C after generation ``stop``, resumed (by cmaes.run, then train --resume)."""
    config = PINNED[0][0]
    full = cmaes.run(config, out_dir=tmp_path / "full")
    out = tmp_path / "cut"
    with pytest.raises(TrainInterrupted) as info:
        cmaes.run(config, out_dir=out, callbacks=[StopAt(stop)])
    assert info.value.completed == stop + 1
    state, arrays = runs.load_checkpoint(out / runs.CHECKPOINT)
    assert state["next_generation"] == stop + 1 and arrays["told"].shape == (stop + 1, 8)
    assert json.loads((out / runs.CONFIG).read_text())["strategy"] == "cma-es"
    if stop < 4:  # once more, then the CLI resumes it as it resumes a GA run
        with pytest.raises(TrainInterrupted):
            cmaes.run(config, out_dir=out, callbacks=[StopAt(stop + 1)])
        res = invoke("train", "--resume", out, "--quiet")
        assert res.exit_code == 0, res.output
        again = cmaes.run(config, out_dir=out)
        assert not again.trained
    else:
        again = cmaes.run(config, out_dir=out)
        assert again.trained
    assert (again.fitness, again.generation, again.scores) == (
        full.fitness,
        full.generation,
        full.scores,
    )
    np.testing.assert_array_equal(again.genome, full.genome)
    assert _files(out) == _files(tmp_path / "full")


def test_a_cmaes_run_folder_of_the_old_format_is_refused_with_its_version(tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    (out / "cmaes.json").write_text('{"format": "aemrs-cmaes", "version": 1}')
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(aemrs.ConfigError, match=r"format version 1 \(cmaes\.json\).*re-run it"):
        cmaes.run(PINNED[0][0], out_dir=out)
    assert sorted(p.name for p in out.iterdir()) == before


def test_the_ga_strategy_is_the_ga_step():
    config = GAConfig(population=30, elites=3, partners=4)
    strategy = GA(config)
    state = strategy.init(5)
    population, state = strategy.ask(state)
    np.testing.assert_array_equal(
        population,
        random_population(seeding.generator(5, seeding.INIT), 30, init_range=config.init_range),
    )
    fitness = np.random.default_rng(1).random(30)
    state, early = strategy.prepare(state, seeding.generator(5, seeding.GA, 0))
    told = strategy.tell(state, fitness)
    want = next_generation(population, fitness, seeding.generator(5, seeding.GA, 0), config)
    np.testing.assert_array_equal(told.population, want)
    np.testing.assert_array_equal(want[-len(early) :], early)  # the random rows, known early
    assert strategy.load(5, strategy.save(told)).population is told.population
    with pytest.raises(ValueError, match="prepare first"):
        strategy.tell(told, fitness)


def test_cmaes_replay_rebuilds_the_state_from_the_told_fitness():
    strategy = CmaES(popsize=6, sigma0=0.5, init_range=1.0)
    rng = np.random.default_rng(0)
    state = strategy.init(2)
    for _ in range(3):
        _, state = strategy.ask(state)
        state = strategy.tell(state, rng.random(6))
    replayed = strategy.load(2, strategy.save(state))
    a, _ = strategy.ask(state)
    b, _ = strategy.ask(replayed)
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="told fitness shape"):
        strategy.load(2, {"told": np.zeros((3, 5))})


def test_cma_runs_at_once_share_one_blas_limit():
    """Two CMA-ES runs in threads (a sweep's local executor): the first out leaves the limit
    on for the other; the last out restores it."""
    import threadpoolctl

    from aemrs.evolve.cma import one_blas_thread

    def blas() -> list[int]:
        return [
            i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"
        ]

    before = blas()
    first, second = one_blas_thread(), one_blas_thread()
    first.__enter__()
    second.__enter__()
    first.__exit__(None, None, None)
    assert all(n == 1 for n in blas())  # the second run is still under way
    second.__exit__(None, None, None)
    assert blas() == before
