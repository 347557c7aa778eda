"""The training loop: determinism, callbacks, run-dir files, resume, the result's tests."""

import csv
import json

import numpy as np
import pytest

import aemrs
from aemrs import runs
from aemrs.evolve import ga
from aemrs.evolve.options import build_config
from aemrs.scoring import trials
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room
from aemrs.training.loop import TrainInterrupted, train
from clirun import SMALL_GA
from seams import fake_simulator

GA = SMALL_GA


def small(**kw):
    kw.setdefault("schedule", "1:3,2:2")
    kw.setdefault("ga", GA)
    kw.setdefault("steps", 150)
    kw.setdefault("test_rooms", "1,3")
    kw.setdefault("test_trials", 3)
    return build_config(**kw)


def strip(history):
    return [{k: v for k, v in row.items() if k != "seconds"} for row in history]


class Log:
    def __init__(self):
        self.events = []
        self.records = []

    def on_start(self, config, *, resumed_from):
        self.events.append(("start", resumed_from))

    def on_room(self, stage, room, room_label, first_generation):
        self.events.append(("room", stage, room_label, first_generation))

    def on_generation(self, record):
        self.events.append(("gen", record.generation))
        self.records.append(record)

    def on_finish(self, result):
        self.events.append(("finish",))


class StopAt(Log):
    def __init__(self, generation):
        super().__init__()
        self.generation = generation

    def on_generation(self, record):
        super().on_generation(record)
        if record.generation == self.generation:
            raise KeyboardInterrupt


class StartStop(Log):
    def on_start(self, config, *, resumed_from):
        raise KeyboardInterrupt


def test_same_seed_same_run_and_thread_independent():
    cfg = small(seed=7)
    a = train(cfg, threads=1)
    b = train(cfg, threads=2)
    assert strip(a.history) == strip(b.history)
    np.testing.assert_array_equal(a.best_genome, b.best_genome)
    assert [t.fitness.tolist() for t in a.tests] == [t.fitness.tolist() for t in b.tests]
    c = train(small(seed=8), threads=2)
    assert strip(c.history) != strip(a.history)


def test_callbacks_order_and_records():
    cfg = small(seed=1)
    log = Log()
    result = train(cfg, callbacks=[log])
    assert log.events == [
        ("start", 0),
        ("room", 0, "Room 1", 0),
        ("gen", 0),
        ("gen", 1),
        ("gen", 2),
        ("room", 1, "Room 2", 3),
        ("gen", 3),
        ("gen", 4),
        ("finish",),
    ]
    for rec, row in zip(log.records, result.history, strict=True):
        assert (rec.best, rec.mean, rec.worst, rec.best_so_far) == (
            row["best"], row["mean"], row["worst"], row["best_so_far"],
        )  # fmt: skip
        assert rec.eval_seeds == (seeding.derive(1, seeding.EVAL, rec.generation, 0),)
        # the record replays the path that earned its fitness
        ep = aemrs.rollout(
            rec.best_genome, rec.room, seed=rec.eval_seeds[0], index=rec.best_index, steps=150,
            fitness=rec.fitness, noise_model=rec.noise_model,
        )  # fmt: skip
        assert ep.fitness == rec.best
        assert rec.worst <= rec.mean <= rec.best <= rec.best_so_far
    assert result.history[-1]["best"] == result.best_fitness  # select="last"
    assert result.best_generation == 4


def test_trials_average_and_best_ever_selection():
    cfg = small(seed=2, trials=2, select="best-ever")
    log = Log()
    result = train(cfg, callbacks=[log])
    rec = log.records[0]
    assert len(rec.eval_seeds) == 2
    fits = [
        aemrs.rollout(
            rec.best_genome, rec.room, seed=s, index=rec.best_index, **cfg.episode_kwargs
        ).fitness
        for s in rec.eval_seeds
    ]
    assert rec.best == pytest.approx(np.mean(fits), abs=1e-12)
    last_stage = [r for r in result.history if r["generation"] >= cfg.stage_start(1)]
    best = max(last_stage, key=lambda r: r["best"])
    assert result.best_fitness == best["best"] == result.history[-1]["best_so_far"]
    assert result.best_generation == best["generation"]


def tiny(**kw):
    """Two stages of three generations, small and quick."""
    kw.setdefault("schedule", "1:3,2:3")
    kw.setdefault("ga", {"population": 20, "elites": 2, "partners": 3})
    kw.setdefault("steps", 100)
    kw.setdefault("test_rooms", "1")
    kw.setdefault("test_trials", 2)
    return build_config(**kw)


def stage_running_max(config, history):
    """The best so far within each stage, recomputed from the history's ``best``."""
    out, top = [], -np.inf
    for row in history:
        g = row["generation"]
        if g == config.stage_start(config.stage_of(g)):
            top = -np.inf
        top = max(top, row["best"])
        out.append(top)
    return out


def test_best_so_far_restarts_at_each_stage():
    cfg = tiny(seed=4, schedule="1:3,2:3,3:2")
    log = Log()
    result = train(cfg, callbacks=[log])
    history = result.history
    assert [r["best_so_far"] for r in history] == stage_running_max(cfg, history)
    for stage in range(3):
        first = history[cfg.stage_start(stage)]
        assert first["best_so_far"] == first["best"]  # restarts: earlier rooms do not count
    assert [rec.best_so_far for rec in log.records] == [r["best_so_far"] for r in history]
    assert [rec.stage for rec in log.records] == [0, 0, 0, 1, 1, 1, 2, 2]


def test_best_ever_is_the_best_of_the_last_stage():
    cfg = tiny(seed=6, select="best-ever")
    log = Log()
    result = train(cfg, callbacks=[log])
    start = cfg.stage_start(len(cfg.schedule) - 1)
    last_stage = result.history[start:]
    best = max(last_stage, key=lambda r: r["best"])  # max() keeps the first of equals
    assert start <= result.best_generation < cfg.generations
    assert result.best_fitness == best["best"] == result.history[-1]["best_so_far"]
    assert result.best_generation == best["generation"]
    # the genome handed on is that generation's best, which scored that fitness in room 2
    rec = log.records[result.best_generation]
    np.testing.assert_array_equal(result.best_genome, rec.best_genome)
    assert rec.replay().fitness == result.best_fitness


def easy_room_1(monkeypatch):
    """Replace the simulator by a fitness of the genome alone, higher in room 1 than else."""
    room1 = aemrs.Room.bundled(1).name

    def fitness(population, room):  # in 0.5..1 in room 1, in 0..0.5 elsewhere
        score = 0.5 * (1 + np.tanh(population[:, :5].sum(axis=1))) / 2
        return score + (0.5 if room.name == room1 else 0.0)

    fake_simulator(monkeypatch, fitness)


def test_best_ever_ignores_a_fitter_earlier_stage(monkeypatch):
    """Stage 1 is made easier than stage 2: best-ever still hands on stage 2's best."""
    easy_room_1(monkeypatch)
    cfg = tiny(seed=3, select="best-ever")
    result = train(cfg)
    history = result.history
    assert min(r["best"] for r in history[:3]) > max(r["best"] for r in history[3:])
    assert [r["best_so_far"] for r in history] == stage_running_max(cfg, history)
    best = max(history[3:], key=lambda r: r["best"])
    assert result.best_generation == best["generation"] >= 3
    assert result.best_fitness == best["best"] < 0.5
    score = 0.5 * (1 + np.tanh(result.best_genome[:5].sum())) / 2
    assert score == result.best_fitness
    last = train(cfg.replace(select="last"))
    assert last.best_generation == 5 and last.best_fitness == history[-1]["best"]


def test_tests_follow_the_seeding_contract():
    cfg = small(seed=5)
    result = train(cfg)
    assert [t.label for t in result.tests] == ["Room 1", "Room 3"]
    for t in result.tests:
        assert t.test_seed == seeding.derive(5, seeding.TEST, *seeding.room_key(t.room))
        assert t.fitness.shape == (3,)
        for j in range(3):
            ep = aemrs.rollout(
                result.best_genome, t.room, seed=t.test_seed, index=j, **cfg.episode_kwargs
            )
            assert ep.fitness == t.fitness[j]
        assert t.mean == pytest.approx(t.fitness.mean()) and t.paper is None
    paper = train(small(seed=5, schedule=None, case=2, generations=2))
    assert [t.paper for t in paper.tests] == [71.0, 66.0]


def test_run_dir_files(tmp_path):
    out = tmp_path / "run"
    result = train(small(seed=3), out_dir=out)
    assert result.out_dir == out
    names = {p.name for p in out.iterdir()}  # no temp files left behind
    assert names == {runs.CONFIG, runs.HISTORY, runs.BEST, runs.TABLE_CSV, runs.TABLE_MD,
                     runs.CHECKPOINT}  # fmt: skip
    header = (out / "history.csv").read_text().splitlines()[0]
    assert header == "generation,room,best,elite_mean,mean,worst,best_so_far,seconds"
    assert runs.read_history(out / "history.csv") == result.history
    doc = json.loads((out / "config.json").read_text())
    assert doc["seed"] == 3 and doc["aemrs_version"] == aemrs.__version__
    assert aemrs.TrainConfig.from_dict(doc["config"]) == result.config
    genome, best = runs.load_genome(out / "best.json")
    np.testing.assert_array_equal(genome, result.best_genome)
    assert best["format"] == "aemrs-genome" and best["genome_size"] == 57
    assert best["layout"].startswith("W1 (5x8, row-major: hidden, input)")
    assert (best["fitness"], best["generation"], best["seed"]) == (result.best_fitness, 4, 3)
    rows = list(csv.DictReader((out / "table.csv").open()))
    assert [float(r["mean_pct"]) for r in rows] == [t.mean_pct for t in result.tests]
    assert "| Room 3 |" in (out / "table.md").read_text()
    # the saved genome re-tested with the run's seed gives the same table
    again = trials.test_genome(genome, result.config.test_rooms, trials=3, seed=3, steps=150)
    assert [t.fitness.tolist() for t in again] == [t.fitness.tolist() for t in result.tests]
    with pytest.raises(ConfigError, match="already holds a run"):
        train(small(seed=3), out_dir=out)
    with pytest.raises(ConfigError, match="differs"):
        train(small(seed=4), out_dir=out, resume=True)


def test_interrupt_then_resume_is_bit_identical(tmp_path):
    cfg = small(seed=11)
    full = train(cfg, out_dir=tmp_path / "full")
    out = tmp_path / "cut"
    with pytest.raises(TrainInterrupted) as info:
        train(cfg, out_dir=out, callbacks=[StopAt(2)])
    assert info.value.completed == 3 and info.value.out_dir == out
    assert len(runs.read_history(out / "history.csv")) == 3
    log = Log()
    resumed = train(None, out_dir=out, resume=True, callbacks=[log])
    assert log.events[:2] == [("start", 3), ("room", 1, "Room 2", 3)]
    assert resumed.resumed_from == 3
    assert strip(resumed.history) == strip(full.history)
    np.testing.assert_array_equal(resumed.best_genome, full.best_genome)
    assert (out / "best.json").read_text().replace("cut", "") == (
        (tmp_path / "full" / "best.json").read_text().replace("full", "")
    )
    # resuming a finished run only re-tests it
    again = train(None, out_dir=out, resume=True)
    assert strip(again.history) == strip(full.history)


def test_resume_without_checkpoint_starts_fresh(tmp_path):
    cfg = small(seed=12)
    out = tmp_path / "r"
    with pytest.raises(TrainInterrupted) as info:
        train(cfg, out_dir=out, callbacks=[StartStop()])
    assert info.value.completed == 0
    resumed = train(None, out_dir=out, resume=True)
    assert strip(resumed.history) == strip(train(cfg).history)


def test_resume_errors(tmp_path):
    with pytest.raises(ConfigError, match="not an aemrs run directory"):
        train(None, out_dir=tmp_path, resume=True)
    with pytest.raises(ConfigError, match="out_dir"):
        train(small(), resume=True)
    out = tmp_path / "bad"
    with pytest.raises(TrainInterrupted):
        train(small(), out_dir=out, callbacks=[StopAt(0)])
    (out / "checkpoint.npz").write_bytes(b"garbage")
    with pytest.raises(ConfigError, match="checkpoint"):
        train(None, out_dir=out, resume=True)


def test_training_beats_random_genomes():
    """A short real run: the chosen controller explores more than random genomes."""
    cfg = build_config(
        room="1", generations=8, ga={"population": 40, "elites": 4, "partners": 5},
        steps=300, test_rooms="1", test_trials=5, seed=0,
    )  # fmt: skip
    result = train(cfg)
    rng = np.random.default_rng(123)
    randoms = aemrs.evaluate(rng.uniform(-1, 1, (200, 57)), aemrs.Room.bundled(1), steps=300)
    assert result.tests[0].mean > np.mean(randoms) + 0.05
    assert result.tests[0].mean > np.quantile(randoms, 0.9)
    assert result.history[-1]["mean"] > result.history[0]["mean"]


def test_a_checkpoint_of_another_version_is_refused(tmp_path):
    cfg = tiny(seed=3)
    out = tmp_path / "old"
    with pytest.raises(TrainInterrupted):
        train(cfg, out_dir=out, callbacks=[StopAt(4)])
    state, arrays = runs.load_checkpoint(out / runs.CHECKPOINT)
    state["history"] = runs.read_history(out / runs.HISTORY)  # as version 1 held it
    del state["checkpoint_version"]
    runs.save_checkpoint(out / runs.CHECKPOINT, state | {"checkpoint_version": 1}, arrays)
    with pytest.raises(ConfigError, match="checkpoint_version: expected 2, got 1: re-run it"):
        train(None, out_dir=out, resume=True)


def test_a_checkpoint_with_best_so_far_across_stages_is_refused(monkeypatch, tmp_path):
    """A history whose best so far spans stages cannot continue this run exactly."""
    easy_room_1(monkeypatch)
    cfg = tiny(seed=3, select="best-ever")
    out = tmp_path / "old"
    with pytest.raises(TrainInterrupted):
        train(cfg, out_dir=out, callbacks=[StopAt(4)])
    state, arrays = runs.load_checkpoint(out / runs.CHECKPOINT)
    history = runs.read_history(out / runs.HISTORY)
    top, where = -np.inf, -1
    for row in history:
        if row["best"] > top:
            top, where = row["best"], row["generation"]
        row["best_so_far"] = top
    assert where < 3  # room 1's best beats room 2's
    runs.write_history(out / runs.HISTORY, history)
    state["best_ever"] = [top, where]
    runs.save_checkpoint(out / runs.CHECKPOINT, state, arrays)
    with pytest.raises(ConfigError, match="not the best of its stage"):
        train(None, out_dir=out, resume=True)


def test_a_rooms_test_stream_depends_on_the_room_not_its_position():
    """Scoring a subset of the test rooms, in any order, gives the same rows (exact eval)."""
    cfg = small(seed=5)
    result = train(cfg)
    full = {t.label: t for t in result.tests}
    (only,) = trials.test_genome(result.best_genome, ["3"], trials=3, seed=5, steps=150)
    assert only.test_seed == full["Room 3"].test_seed
    np.testing.assert_array_equal(only.fitness, full["Room 3"].fitness)
    # the key is the room's content: a copy of bundled room 3 in a file is the same room
    assert seeding.room_key(aemrs.Room.bundled(3)) == seeding.room_key(
        aemrs.Room.from_toml(aemrs.Room.bundled(3).to_toml(), source="copy")
    )
    assert seeding.room_key(aemrs.Room.bundled(3)) != seeding.room_key(aemrs.Room.bundled(4))


@pytest.mark.parametrize("failing", ["append_history", "save_checkpoint"])
def test_a_checkpoint_that_cannot_be_written_fails_the_run(tmp_path, monkeypatch, failing):
    # checkpoints are written on a helper thread: its error still ends the run, and the
    # files on disk are the last whole checkpoint's (the first stage's here)
    real = getattr(runs, failing)
    calls = []

    def second_fails(*args):
        calls.append(args)
        if len(calls) == 2:
            raise OSError("disk full")
        return real(*args)

    monkeypatch.setattr(runs.files, failing, second_fails)
    with pytest.raises(OSError, match="disk full"):
        train(tiny(), out_dir=tmp_path / "run")
    state, _ = runs.load_checkpoint(tmp_path / "run" / runs.CHECKPOINT)
    assert state["next_generation"] == 3
    assert len(runs.read_history(tmp_path / "run" / runs.HISTORY)) >= 3
    assert not (tmp_path / "run" / runs.BEST).exists()


@pytest.mark.parametrize(("threads", "trials"), [(1, 1), (2, 1), (2, 2), (3, 2)])
def test_the_loop_equals_one_evaluate_and_one_ga_step_per_generation(threads, trials):
    # train begins each generation's random individuals during the previous step and
    # evaluates the rest after it: the run must be the plain loop of the spec, bit for bit
    cfg = small(seed=4, trials=trials)
    result = train(cfg, threads=threads)
    ga_cfg, kw = cfg.ga, cfg.episode_kwargs
    pop = ga.random_population(seeding.generator(4, seeding.INIT), ga_cfg.population)
    for g, row in enumerate(result.history):
        room = load_room(cfg.schedule[cfg.stage_of(g)].room)
        fit = np.zeros(ga_cfg.population)
        for t in range(trials):
            fit += aemrs.evaluate(pop, room, seed=seeding.derive(4, seeding.EVAL, g, t), **kw)
        fit /= trials
        assert (row["best"], row["mean"], row["worst"]) == (fit.max(), fit.mean(), fit.min())
        if g + 1 < cfg.generations:
            pop = ga.next_generation(pop, fit, seeding.generator(4, seeding.GA, g), ga_cfg)
    assert np.array_equal(result.best_genome, pop[int(np.argmax(fit))])
