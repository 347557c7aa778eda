"""The model options (``aemrs.sim.model.MODEL_OPTIONS``, docs/model.md "Model options").

Each changes one thing from the default model, in a hand-computed case; each is
deterministic (the same seed gives the same bits on one or two threads); a bad value is an
``ArgumentError`` from the core and one ``Error:`` line from the CLI; and each is a run
setting (a ``train`` option, a sweep grid key, a config.json key) that the run's own test and
``aemrs eval`` of its genome use.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import aemrs
from aemrs import _core, runs
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.options import config_from_settings, settings_by_key
from aemrs.scoring.table import format_table
from aemrs.sim.model import MODEL_DEFAULTS, MODEL_OPTIONS, episode_kwargs
from clirun import TINY_GA, fails, ok, options

R = aemrs.ROBOT_RADIUS
EMPTY = aemrs.Room.from_toml('schema = 1\nname = "empty"\n')
EVOLVED = Path(__file__).resolve().parents[1] / "bench/data/centre-additive-all"
POPULATION = np.vstack([
    np.random.default_rng(3).uniform(-1, 1, (4, aemrs.GENOME_SIZE)),
    np.load(EVOLVED / "case2_seed0_population.npy"),
])  # fmt: skip
"""Random robots and evolved ones (the last population of a default case-2 run): an option
that matters rarely (``sensor_range``: 1 to 3 of these 200 episodes of 1000 steps per room)
still changes some of them."""

OTHER = {"contacts": "slide", "sensor_range": 100.0, "start_heading": "random",
         "actuator_noise": 0.05}  # fmt: skip
"""A value other than the default of each option."""
BAD = {
    "contacts": ("bounce", "bounce", "bounce"),
    "sensor_range": (0, "sensor_range", "--sensor-range: expected a number in (0, 1000]"),
    "start_heading": ("north", "north", "north"),
    "actuator_noise": (1.5, "actuator_noise", "'--actuator-noise': 1.5 is not in the range"),
}
"""A bad value of each option, and what the core's error and the CLI's name."""


def test_every_option_has_a_default_another_value_and_a_bad_one():
    assert set(OTHER) == set(BAD) == set(MODEL_OPTIONS) == set(MODEL_DEFAULTS)
    assert MODEL_DEFAULTS["contacts"] == "stop" == aemrs.sim.model.CONTACTS[0]
    assert MODEL_DEFAULTS["sensor_range"] == 50.0 == _core.SENSOR_RANGE
    assert MODEL_DEFAULTS["start_heading"] == "fixed" == _core.START_HEADINGS[0]
    assert MODEL_DEFAULTS["actuator_noise"] == 0.0 and _core.MAX_ACTUATOR_NOISE == 1.0


def test_a_move_at_30_degrees_into_a_wall_slides_along_it():
    # heading -30 deg from 10 mm above contact with the bottom wall: 20 mm to the wall, then
    # the other 35 mm along it (+x); under stop the move ends at the contact
    start = (1000.0, R + 10.0, -math.pi / 6)
    contact = 1000.0 + 20.0 * math.cos(math.pi / 6)
    slid = aemrs.rollout_actions([0], EMPTY, start=start, contacts="slide").poses[1]
    stopped = aemrs.rollout_actions([0], EMPTY, start=start).poses[1]
    assert slid[:2] == pytest.approx([contact + 35.0, R], abs=1e-9)
    assert stopped[:2] == pytest.approx([contact, R], abs=1e-9)


def test_a_wall_55_mm_away_is_seen_by_100_mm_rays_and_not_by_50_mm_ones():
    # the left sensor (at 9.5, 23 mm, facing 90 deg) of a robot facing west, 55 mm above the
    # floor: the centre ray hits at 55 mm, the side rays (+-15 deg) at 55 / cos 15 deg
    def r(d):
        return math.exp(-0.178 * (d - 21.2))

    v = (2 * r(55.0) + 2 * r(55.0 / math.cos(math.radians(15)))) / 4
    start = (1375.0, 55.0 + 23.0, math.pi)
    seen = aemrs.rollout_actions([1], EMPTY, start=start, sensor_range=100.0).sensors[0]
    unseen = aemrs.rollout_actions([1], EMPTY, start=start, sensor_range=50.0).sensors[0]
    assert seen[0] == round(1023 * v) / 1023 == 2 / 1023
    assert unseen[0] == 0.0 == aemrs.rollout_actions([1], EMPTY, start=start).sensors[0][0]


def test_a_random_start_heading_is_drawn_per_episode_and_its_lattice_follows():
    room = aemrs.Room.bundled(1)
    x, y, h = room.start
    fixed = aemrs.rollout(POPULATION[0], room, steps=5, seed=2, index=1).poses[0]
    assert fixed.tolist() == [x, y, h]
    starts = {}
    for index in range(4):
        ep = aemrs.rollout(POPULATION[0], room, steps=5, seed=2, index=index,
                           start_heading="random")  # fmt: skip
        again = aemrs.rollout(POPULATION[0], room, steps=5, seed=2, index=index,
                              start_heading="random")  # fmt: skip
        assert ep.poses.tobytes() == again.poses.tobytes()
        assert ep.poses[0][:2].tolist() == [x, y] and ep.poses[0][2] != h
        # each heading differs from the first by a multiple of 30 degrees
        k = (ep.poses[:, 2] - ep.poses[0, 2]) / (math.pi / 6)
        assert np.allclose(k, np.round(k), atol=1e-9), k
        starts[index] = ep.poses[0][2]
    assert len(set(starts.values())) == 4, starts


def test_a_perturbed_step_moves_by_its_draw_and_stays_in_the_room():
    # in the empty room's centre, facing +x: the step is 55 (1 + u) mm along x, |u| < 0.05
    start = (1375.0, 1375.0, 0.0)
    ep = aemrs.rollout(POPULATION[0], EMPTY, steps=1, seed=1, actuator_noise=0.05)
    moved = aemrs.rollout_actions([0], EMPTY, start=start, actuator_noise=0.05).poses[1]
    assert moved[1] == 1375.0 and moved[0] != 1375.0 + 55.0
    assert abs(moved[0] - 1375.0 - 55.0) < 0.05 * 55.0
    assert ep.poses.shape == (2, 3)
    # a turn leaves the 30-degree lattice; a forward step of a noisy turn goes along it
    turned = aemrs.rollout_actions([1, 0], EMPTY, start=start, actuator_noise=0.05).poses
    h = turned[1][2]
    assert h != pytest.approx(math.pi / 6) and abs(h - math.pi / 6) < 0.05 * math.pi / 6
    d = turned[2][:2] - turned[1][:2]
    assert math.atan2(d[1], d[0]) == pytest.approx(h, abs=1e-12)


@pytest.mark.parametrize("name", MODEL_OPTIONS)
def test_an_option_is_deterministic_and_changes_evolved_episodes(name):
    kw = {"seed": 3, name: OTHER[name]}
    changed = []
    for n in (2, 5):
        room = aemrs.Room.bundled(n, "structured")  # where 100 mm rays change an episode
        one = aemrs.evaluate(POPULATION, room, threads=1, **kw)
        two = aemrs.evaluate(POPULATION, room, threads=2, **kw)
        assert one.tobytes() == two.tobytes()
        default = aemrs.evaluate(POPULATION, room, seed=3, threads=2)
        given = aemrs.evaluate(POPULATION, room, seed=3, threads=2, **{name: MODEL_DEFAULTS[name]})
        assert given.tobytes() == default.tobytes(), "the default given is the default"
        differ = np.flatnonzero(one != default)
        changed += list(differ)
        for i in [*range(8), *differ[:4]]:
            ep = aemrs.rollout(POPULATION[i], room, index=int(i), **kw)
            assert ep.fitness == one[i], i
    assert changed, "the option changes some episode"


@pytest.mark.parametrize("name", MODEL_OPTIONS)
def test_a_bad_value_is_an_argument_error_and_a_cli_error(name, tmp_path):
    value, message, typed = BAD[name]
    room = aemrs.Room.bundled(1)
    for call in (
        lambda: aemrs.evaluate(POPULATION, room, steps=10, **{name: value}),
        lambda: aemrs.rollout(POPULATION[0], room, steps=10, **{name: value}),
        lambda: _core.Evaluation(POPULATION, room, seeds=[0], steps=10, **{name: value}).join(),
    ):
        with pytest.raises(aemrs.ArgumentError, match=message):
            call()
    flag = settings_by_key()[name.replace("_", "-")].flag
    fails("train", flag, value, "--out", tmp_path / "x", message=typed)


@pytest.mark.parametrize("name", MODEL_OPTIONS)
def test_an_option_is_a_config_field_a_grid_key_and_an_episode_setting(name):
    key = name.replace("_", "-")
    assert key in settings_by_key()
    config = config_from_settings({name: OTHER[name]})
    assert getattr(config, name) == OTHER[name]
    assert episode_kwargs(config)[name] == OTHER[name]
    back = TrainConfig.from_dict(json.loads(json.dumps(config.to_dict())))
    assert back == config
    # a config.json written before the option existed reads as the default
    old = config.to_dict()
    del old[name]
    assert getattr(TrainConfig.from_dict(old), name) == MODEL_DEFAULTS[name]


@pytest.mark.parametrize("name", MODEL_OPTIONS)
def test_a_run_under_an_option_is_tested_and_evaluated_under_it(name, tmp_path):
    out = tmp_path / "run"
    small = options(**TINY_GA, generations=2, steps=60, test_trials=2)
    flag = settings_by_key()[name.replace("_", "-")].flag
    res = ok("train", "--case", "2", flag, OTHER[name], "--test-rooms", "1,2", "--out", out,
             *small)  # fmt: skip
    cfg = json.loads((out / runs.CONFIG).read_text())["config"]
    assert cfg[name] == OTHER[name]
    genome, _ = runs.load_genome(out / runs.BEST)
    config = TrainConfig.from_dict(cfg)
    mine = aemrs.test_genome(genome, config.test_rooms, trials=2, seed=config.seed, case=2,
                             **episode_kwargs(config))  # fmt: skip
    assert res.stdout == format_table(mine, case=2) == (out / runs.TABLE_MD).read_text()
    again = ok("eval", out / runs.BEST, "--out", tmp_path / "e")
    assert again.stdout == res.stdout
    assert json.loads((tmp_path / "e" / "eval.json").read_text())[name] == OTHER[name]


SWEEP_MODEL = ["--contacts", "slide", "--sensor-range", "100", "--start-heading", "random",
               "--actuator-noise", "0.05"]  # fmt: skip
"""Every model option given to ``aemrs sweep`` as a fixed setting, at its other value."""


def test_a_sweep_fixes_the_model_options_of_its_runs(tmp_path):
    small = options(**TINY_GA, generations=1, steps=40, test_trials=1, test_rooms=1)
    ok("sweep", "--case", "2", *SWEEP_MODEL, *small, "--quiet", "--out", tmp_path)
    (run,) = [p.parent for p in tmp_path.rglob(runs.CONFIG)]
    config = runs.read_run_config(run)
    assert {name: getattr(config, name) for name in MODEL_OPTIONS} == OTHER
