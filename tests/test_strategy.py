"""The strategies behind one interface (aemrs.evolve.strategy): pinned results, ask / tell."""

import hashlib

import pytest

from aemrs import runs
from aemrs.training import cmaes

pytest.importorskip("cma")

PINNED = [
    (
        cmaes.CmaConfig(seed=3, episodes=2 * 8 * 6, popsize=8, steps=40, test_trials=2,
                        rooms=("structured:1", "structured:4"),
                        test_rooms=("structured:2", "structured:4")),  # fmt: skip
        "a79a8aea919dc71bac6e9951dc2de7f5b78d9eb51849346ad14711c3efc139ed",
        0.7195121951219512,
        5,
        "6a4d28c4dffe5bc707e364c39bc6a6bb9ef8e60708ad238fdb17d89d928e3288",
        {"structured:2": 68.29268292682927, "structured:4": 40.243902439024396},
    ),
    (
        cmaes.CmaConfig(seed=1, episodes=2 * 6 * 2 * 3 + 7, popsize=6, steps=30, test_trials=2,
                        rooms=("paper:1", "structured:3"), test_rooms=("structured:2",),
                        trials=2),  # fmt: skip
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
