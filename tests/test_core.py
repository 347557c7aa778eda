"""The simulator API of aemrs (the compiled core), as a Python user calls it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import aemrs

ROOMS = Path(__file__).resolve().parents[1] / "rooms"


@pytest.fixture(scope="module")
def population() -> np.ndarray:
    return np.random.default_rng(7).uniform(-1, 1, (24, aemrs.GENOME_SIZE))


def test_constants_describe_the_model():
    assert aemrs.GENOME_SIZE == 57 == 5 * 8 + 5 + 2 * 5 + 2
    assert aemrs.ROBOT_RADIUS == 27.5
    assert aemrs.SENSOR_RANGE == 50.0
    assert aemrs.SENSOR_SPREAD == pytest.approx(math.radians(15))
    assert aemrs.SENSOR_LAYOUT.shape == (8, 3)
    assert aemrs.SENSOR_LAYOUT[2].tolist() == pytest.approx([24.5, 5.5, math.radians(10)])
    with pytest.raises(ValueError):
        aemrs.SENSOR_LAYOUT[0, 0] = 1.0
    assert aemrs.BASELINES == ("random", "bouncer", "wall-follower")


@pytest.mark.parametrize("n", range(1, 7))
def test_bundled_rooms_match_their_files(n: int):
    room = aemrs.Room.bundled(n, "structured")
    same = aemrs.Room.load(ROOMS / f"room{n}.toml")
    assert room.name == same.name and room.name.startswith(f"Room {n}")
    assert room.source == f"structured:{n}"
    assert aemrs.Room.bundled(n).source == f"paper:{n}"  # a plain number: the default set
    assert same.source.endswith(f"room{n}.toml")
    assert room.size == 2750.0 and room.zones == 50
    assert room.start == (55.0, 55.0, 0.0)
    np.testing.assert_array_equal(room.walls, same.walls)
    assert room.walls.shape[1] == 4 and room.obstacles.shape[1] == 3
    assert room.walls[:4].tolist() == [
        [0, 0, 2750, 0],
        [2750, 0, 2750, 2750],
        [2750, 2750, 0, 2750],
        [0, 2750, 0, 0],
    ]
    zmap = room.zone_map("footprint")  # max_zones is the footprint reading's
    assert zmap.shape == (50, 50) and zmap.dtype == np.int8
    assert set(np.unique(zmap)) <= {-1, 0}
    assert room.max_zones == int((zmap == 0).sum())
    assert aemrs.Room.from_toml(room.to_toml()).max_zones == room.max_zones


def test_empty_room_has_2500_zones():
    room = aemrs.Room.from_toml("schema = 1\n")
    assert room.max_zones == 2500
    assert room.walls.shape == (4, 4) and room.obstacles.shape == (0, 3)


def test_room_errors_name_file_and_field(tmp_path: Path):
    bad = tmp_path / "bad.toml"
    bad.write_text('schema = 1\n[[walls]]\nfrom = [0.0, 0.0]\nto = [0.0, "x"]\n')
    with pytest.raises(aemrs.RoomError, match=r"bad\.toml: walls\[0\]\.to: y: expected a number"):
        aemrs.Room.load(bad)
    with pytest.raises(aemrs.RoomError, match="cannot read the file"):
        aemrs.Room.load(tmp_path / "nope.toml")
    with pytest.raises(aemrs.RoomError, match="are numbered 1 to 6, got 7"):
        aemrs.Room.bundled(7)
    # regression: a negative number became room 0 and the error said bundled:0
    with pytest.raises(aemrs.RoomError, match=r"structured:-1: .* got -1"):
        aemrs.Room.bundled(-1, "structured")
    with pytest.raises(aemrs.ArgumentError, match="room set must be one of paper, structured"):
        aemrs.Room.bundled(1, "nope")
    with pytest.raises(aemrs.RoomError) as err:
        aemrs.Room.from_toml("schema = 3\n", source="mine")
    assert str(err.value) == "mine: schema: expected 1, got 3"
    assert isinstance(err.value, aemrs.AemrsError) and isinstance(err.value, ValueError)


def test_sense_reads_a_wall_ahead_and_nothing_in_the_open():
    room = aemrs.Room.from_toml("schema = 1\n")
    assert aemrs.sense(room, (1375, 1375, 0)).tolist() == [0.0] * 8
    s = aemrs.sense(room, (2750 - 27.5 - 20, 1375, 0))
    assert s.shape == (8,) and s.dtype == np.float64
    assert s[2] == s[3] > 0.5 and s[0] == s[5] == s[6] == s[7] == 0
    # ±5 % of the reading: the multiplicative model (the default, additive-all, is tested below)
    kw = {"noise": True, "seed": 3, "noise_model": "multiplicative"}
    noisy = aemrs.sense(room, (2750 - 27.5 - 20, 1375, 0), **kw)
    assert np.all(np.abs(noisy - s) <= 0.05 * s + 1 / 1023)
    assert noisy.tolist() == aemrs.sense(room, (2722.5 - 20, 1375, 0), **kw).tolist()


def test_rollout_episode_shapes_and_consistency(population: np.ndarray):
    room = aemrs.Room.bundled(2)
    ep = aemrs.rollout(population[0], room, steps=300, seed=4, fitness="footprint")
    assert ep.steps == 300
    assert ep.poses.shape == (301, 3) and ep.actions.shape == (300,)
    assert ep.actions.dtype == np.int8 and set(np.unique(ep.actions)) <= {0, 1, 2, 3}
    assert ep.sensors.shape == (300, 8) and ((ep.sensors >= 0) & (ep.sensors <= 1)).all()
    assert ep.poses[0].tolist() == list(room.start)
    zmap = ep.zone_map
    assert zmap.shape == (50, 50)
    assert ep.visited == int((zmap == 1).sum())
    assert ep.max_zones == room.max_zones
    assert ep.fitness == ep.visited / room.max_zones
    assert ((zmap == -1) == (room.zone_map("footprint") == -1)).all()
    first = ep.first_visit
    assert ((first >= 0) == (zmap == 1)).all() and first.max() <= 300
    # the network acts on what it sensed: replaying its actions noise-free may differ,
    # but replaying them is exact for a noise-free rollout
    clean = aemrs.rollout(population[0], room, steps=300, noise=False)
    again = aemrs.rollout_actions(clean.actions, room)
    np.testing.assert_array_equal(again.poses, clean.poses)
    np.testing.assert_array_equal(again.sensors, clean.sensors)
    assert again.fitness == clean.fitness


def test_rollout_actions_straight_run_and_custom_start():
    room = aemrs.Room.from_toml("schema = 1\n")
    ep = aemrs.rollout_actions([0] * 10, room, fitness="footprint")  # two rows swept
    assert ep.visited == 24 and ep.poses[-1].tolist() == [605.0, 55.0, 0.0]
    ep = aemrs.rollout_actions(np.array([1, 1, 1, 0]), room, start=(1000, 1000, 0))
    assert ep.poses[-1] == pytest.approx([1000, 1055, math.pi / 2])
    with pytest.raises(aemrs.GenomeError, match=r"actions\[1\] is 4, expected 0, 1, 2 or 3"):
        aemrs.rollout_actions([0, 4], room)
    with pytest.raises(aemrs.ArgumentError, match=r"start \(10, 10, 0\): .*leaves the room"):
        aemrs.rollout_actions([0], room, start=(10, 10, 0))


def test_evaluate_equals_rollouts_bit_for_bit_whatever_the_threads(population: np.ndarray):
    room = aemrs.Room.bundled(6)
    one = aemrs.evaluate(population, room, steps=500, seed=11, threads=1)
    two = aemrs.evaluate(population, room, steps=500, seed=11, threads=2)
    default = aemrs.evaluate(population, room, steps=500, seed=11)
    assert one.dtype == np.float64 and one.shape == (24,)
    assert one.tobytes() == two.tobytes() == default.tobytes()
    for i in (0, 5, 23):
        ep = aemrs.rollout(population[i], room, steps=500, seed=11, index=i)
        assert ep.fitness == one[i]
    # noise matters: another seed changes some results
    many = np.random.default_rng(8).uniform(-1, 1, (200, aemrs.GENOME_SIZE))
    a, b = (aemrs.evaluate(many, aemrs.Room.bundled(1), seed=s) for s in (11, 12))
    assert a.tobytes() != b.tobytes()
    # lists and float32 are converted: the fitness values of the same numbers as float64
    f32 = many.astype(np.float32)
    as_f64 = aemrs.evaluate(f32.astype(np.float64), aemrs.Room.bundled(1), steps=300, seed=11)
    assert len(set(as_f64)) > 10  # the genomes score differently: a row mix-up would show
    for given in (f32, f32.tolist()):
        got = aemrs.evaluate(given, aemrs.Room.bundled(1), steps=300, seed=11)
        assert got.tobytes() == as_f64.tobytes()
    listed = aemrs.evaluate(population.tolist(), room, steps=500, seed=11, threads=1)
    assert listed.tobytes() == one.tobytes()


@pytest.mark.parametrize(
    ("genomes", "message"),
    [
        (np.zeros((3, 56)), r"shape \(P, 57\)"),
        (np.zeros(57), "2-dimensional"),
        (np.zeros((0, 57)), r"shape \(P, 57\)"),
        (np.full((2, 57), np.nan), r"genomes\[0, 0\] is NaN"),
        (np.array([["a"] * 57]), "real numbers"),
        ([[1, 2], [3]], "array of numbers"),
    ],
)
def test_evaluate_rejects_bad_populations(genomes, message):
    room = aemrs.Room.bundled(1)
    with pytest.raises(aemrs.GenomeError, match=message):
        aemrs.evaluate(genomes, room)


def test_bad_arguments_are_clear_errors():
    room = aemrs.Room.bundled(1)
    g = np.zeros(57)
    g_inf = g.copy()
    g_inf[3] = np.inf
    with pytest.raises(aemrs.GenomeError, match=r"genome\[3\] is inf"):
        aemrs.rollout(g_inf, room)
    with pytest.raises(aemrs.ArgumentError, match="steps must be from 1"):
        aemrs.rollout(g, room, steps=0)
    with pytest.raises(aemrs.ArgumentError, match="steps must be from 1"):
        aemrs.evaluate(g[None], room, steps=10**9)
    for threads in (0, 1025):
        with pytest.raises(
            aemrs.ArgumentError, match=f"threads must be from 1 to 1024, got {threads}"
        ):
            aemrs.evaluate(g[None], room, threads=threads)
    with pytest.raises(aemrs.ArgumentError, match=r"seed must be in \[0, 2\*\*64\)"):
        aemrs.rollout(g, room, seed=-1)
    with pytest.raises(aemrs.ArgumentError, match="unknown baseline"):
        aemrs.rollout_baseline("roomba", room)
    with pytest.raises(aemrs.ArgumentError, match=r"pose must be \(x, y, heading\)"):
        aemrs.sense(room, (1.0, 2.0))
    assert aemrs.rollout(g, room, seed=2**64 - 1).steps == 1000


@pytest.mark.parametrize("name", ["random", "bouncer", "wall-follower"])
def test_baselines_are_seeded_and_explore(name: str):
    room = aemrs.Room.bundled(1)
    # under additive-all noise the bouncer reads noise as obstacles and turns on the spot
    kw = {"seed": 5, "noise_model": "multiplicative", "fitness": "footprint"}
    a = aemrs.rollout_baseline(name, room, **kw)
    b = aemrs.rollout_baseline(name, room, **kw)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert a.fitness > 0.03


def test_rollout_sensors_are_the_readings_at_each_pose():
    # regression guard for the per-pose reading cache: every step's readings equal a fresh
    # read at that pose (up to one quantisation step where the lattice rotation and the
    # wrapped heading differ in the last bit)
    room = aemrs.Room.bundled(4)
    actions = np.random.default_rng(3).choice(4, size=800, p=[0.6, 0.15, 0.15, 0.1])
    ep = aemrs.rollout_actions(actions, room)
    fresh = np.array([aemrs.sense(room, p) for p in ep.poses[:-1]])
    assert (ep.sensors > 0).any(axis=1).mean() > 0.2  # the walk meets walls
    assert np.abs(fresh - ep.sensors).max() <= 1 / 1023 + 1e-12
    assert (fresh == ep.sensors).mean() > 0.99


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of every thread of process ``pid`` so far (Linux /proc)."""
    import os

    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_ctrl_c_stops_a_long_evaluate_once_it_is_running(tmp_path: Path):
    # A minute's work; Ctrl-C must end it within a few seconds with KeyboardInterrupt. The
    # signal is sent only once the child has spent a second of CPU after 'ready': nothing but
    # `evaluate` runs then, so the interrupt is proven to reach a running evaluate (no sleep).
    import signal
    import subprocess
    import sys
    import time

    code = (
        "import numpy as np, aemrs\n"
        "g = np.random.default_rng(0).uniform(-1, 1, (2000, aemrs.GENOME_SIZE))\n"
        "print('ready', flush=True)\n"
        "aemrs.evaluate(g, aemrs.Room.bundled(1), steps=300_000)\n"
        "print('finished', flush=True)\n"
    )
    script = tmp_path / "long_evaluate.py"  # a file: the traceback then quotes its lines
    script.write_text(code)
    proc = subprocess.Popen(
        [sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        ready = _cpu_seconds(proc.pid)
        deadline = time.monotonic() + 120
        while _cpu_seconds(proc.pid) < ready + 1.0:
            assert proc.poll() is None, "the child ended before it was interrupted"
            assert time.monotonic() < deadline, "evaluate never used a second of CPU"
            time.sleep(0.01)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert time.monotonic() - sent < 5
    assert "finished" not in out
    assert "KeyboardInterrupt" in err and "aemrs.evaluate(" in err, err


def test_boustrophedon_covers_two_rows_per_lane():
    # lanes 110 mm apart along zone boundaries: each lane is 48 forward steps (x from 55 to
    # 2695) + 3 turns + 2 steps up + 3 turns = 56 steps and covers 2 rows x 50 zones; in 1000
    # steps, 17 full lanes (952 steps) and the 48 forward steps of the 18th: 1800 zones
    room = aemrs.Room.from_toml("schema = 1\n")
    actions: list[int] = []
    lane = 0
    while len(actions) < 1000:
        turn = 1 if lane % 2 == 0 else 2
        actions += [0] * 48 + [turn] * 3 + [0, 0] + [turn] * 3
        lane += 1
    ep = aemrs.rollout_actions(actions[:1000], room, fitness="footprint")
    assert ep.visited == 1800 and ep.fitness == 0.72
    assert (ep.zone_map[:36] == 1).all() and (ep.zone_map[36:] == 0).all()


def test_centre_reading_counts_the_centres_zone_per_step():
    room = aemrs.Room.bundled(1)
    # from the start (55, 55) facing +x, ten steps along the row: one new zone each
    ep = aemrs.rollout_actions(np.zeros(10), room, fitness="centre")
    assert ep.fitness_rule == "centre"
    assert ep.visited == 11 and ep.max_zones == 11 and ep.fitness == 1.0
    xs = ep.poses[:, 0]
    np.testing.assert_allclose(xs, 55.0 + 55.0 * np.arange(11))
    assert ep.zone_map[1, 1:12].tolist() == [1] * 11  # (55, 55) belongs to zone (1, 1)
    assert ep.first_visit[1, 1:12].tolist() == list(range(11))
    # the same moves under the footprint rule sweep two rows
    fp = aemrs.rollout_actions(np.zeros(10), room, fitness="footprint")
    assert fp.fitness_rule == "footprint" and fp.visited == 2 * 12
    assert fp.max_zones == room.max_zones
    # turning in place adds nothing
    assert aemrs.rollout_actions([1, 2, 3, 1], room, fitness="centre").visited == 1


def test_room_exposes_both_z_max():
    room = aemrs.Room.bundled(6)
    assert room.max_zones_for("footprint") == room.max_zones
    assert room.max_zones == int((room.zone_map("footprint") == 0).sum())
    assert room.max_zones_for() == room.max_zones_for(aemrs.DEFAULT_FITNESS, 1000)
    centre = room.zone_map(fitness="centre")
    assert room.centre_zones == int((centre == 0).sum())
    assert room.max_zones_for("centre", 1000) == min(1001, room.centre_zones)
    assert room.max_zones_for("centre", 5000) == room.centre_zones
    with pytest.raises(aemrs.ArgumentError, match="'footprint' or 'centre'"):
        room.max_zones_for("area")


def test_fitness_and_noise_model_options_through_evaluate(population: np.ndarray):
    room = aemrs.Room.bundled(2)
    for fitness in aemrs.FITNESS_RULES:
        for noise_model in aemrs.NOISE_MODELS:
            fit = aemrs.evaluate(
                population[:6], room, seed=3, steps=300, fitness=fitness, noise_model=noise_model
            )
            for i in range(6):
                ep = aemrs.rollout(
                    population[i], room, seed=3, index=i, steps=300, fitness=fitness,
                    noise_model=noise_model,
                )  # fmt: skip
                assert ep.fitness == fit[i] and ep.fitness_rule == fitness
    # additive noise changes readings near walls: the sensors of the same episode differ
    g = population[0]
    a = aemrs.rollout(g, room, seed=3, steps=300, noise_model="additive").sensors
    m = aemrs.rollout(g, room, seed=3, steps=300, noise_model="multiplicative").sensors
    assert not np.array_equal(a, m)
    with pytest.raises(aemrs.ArgumentError, match="noise_model must be"):
        aemrs.evaluate(population[:2], room, noise_model="gaussian")
    with pytest.raises(aemrs.ArgumentError, match="fitness must be"):
        aemrs.rollout_actions([0], room, fitness="")


def test_additive_all_noise_reaches_the_readings_that_see_nothing(population: np.ndarray):
    room = aemrs.Room.bundled(1)
    g = population[0]
    clean = aemrs.rollout(g, room, seed=3, steps=200, noise=False).sensors
    one = aemrs.rollout(g, room, seed=3, steps=200, noise_model="additive").sensors
    every = aemrs.rollout(g, room, seed=3, steps=200, noise_model="additive-all").sensors
    # additive spares the zeros; additive-all reads q(clip(u, 0, 1)) <= q(0.05) there
    assert np.all(one[clean == 0] == 0)
    zeros = every[clean == 0]
    assert zeros.size > 0 and zeros.max() <= round(0.05 * 1023) / 1023
    assert 0.3 < np.mean(zeros > 0) < 0.7
    # and the same seed gives the same episode
    again = aemrs.rollout(g, room, seed=3, steps=200, noise_model="additive-all")
    assert np.array_equal(again.sensors, every)


def test_argument_errors_are_their_own_class_and_name_the_argument():
    room = aemrs.Room.bundled(1)
    g = np.zeros(aemrs.GENOME_SIZE)
    assert issubclass(aemrs.ArgumentError, aemrs.AemrsError)
    assert issubclass(aemrs.ArgumentError, ValueError)
    assert not issubclass(aemrs.ArgumentError, aemrs.GenomeError)
    # conversion failures: wrong types and negative integers, named with their value
    cases = [
        (lambda: aemrs.rollout(g, room, steps="10"), r"steps must be an integer, got '10'"),
        (lambda: aemrs.rollout(g, room, steps=-1), r"steps must be in \[0, 2\*\*64\), got -1"),
        (lambda: aemrs.rollout(g, room, seed=1.5), r"seed must be an integer, got 1\.5"),
        (lambda: aemrs.rollout(g, room, index=-3), r"index must be in \[0, 2\*\*64\), got -3"),
        (lambda: aemrs.evaluate(g[None], room, threads=-2), r"threads must be in .*got -2"),
        (lambda: aemrs.evaluate(g[None], room, threads="2"), r"threads must be an integer"),
        (lambda: room.max_zones_for("centre", steps=-5), r"steps must be in .*got -5"),
        (lambda: aemrs.sense(room, "here"), r"pose must hold real numbers"),
        (lambda: aemrs.rollout_actions([0], room, start=(1.0, 2.0)), r"start must be"),
    ]
    for call, message in cases:
        with pytest.raises(aemrs.ArgumentError, match=message):
            call()
    # genome and action-list problems stay GenomeError
    with pytest.raises(aemrs.GenomeError, match="at least one action"):
        aemrs.rollout_actions([], room)
    with pytest.raises(aemrs.GenomeError, match=r"actions\[0\] is 1\.5"):
        aemrs.rollout_actions([1.5], room)


def test_a_pose_outside_the_room_or_inside_a_shape_is_refused_naming_it():
    room = aemrs.Room.bundled(1)
    with pytest.raises(aemrs.ArgumentError, match=r"pose \(-500, 100, 0\): .*leaves the room"):
        aemrs.sense(room, (-500.0, 100.0, 0.0))
    with pytest.raises(aemrs.ArgumentError, match="pose must be finite"):
        aemrs.sense(room, (float("nan"), 100.0, 0.0))
    # inside an obstacle of room 1, and overlapping a wall
    x, y, r = (float(v) for v in room.obstacles[0])
    with pytest.raises(aemrs.ArgumentError, match=r"pose .*overlaps obstacles\[0\]"):
        aemrs.sense(room, (x, y, 0.0))
    with pytest.raises(aemrs.ArgumentError, match=r"start .*touches obstacles\[0\]"):
        aemrs.rollout_actions([0], room, start=(x + r + aemrs.ROBOT_RADIUS, y, 0.0))
    # a robot at exact contact (a pose rollouts reach) can sense
    contact = (x + r + aemrs.ROBOT_RADIUS, y, np.pi)
    assert aemrs.sense(room, contact).max() > 0
    # at a wall: the disc pressed against the left outer wall reads it
    assert aemrs.sense(room, (aemrs.ROBOT_RADIUS, 1000.0, np.pi)).max() > 0


def test_a_started_evaluation_joins_to_evaluates_results():
    # train's jobs: rows r as individuals first_index + r, the mean over the seeds
    room = aemrs.Room.bundled(2)
    g = np.random.default_rng(5).uniform(-1, 1, (30, aemrs.GENOME_SIZE))
    whole = [aemrs.evaluate(g, room, seed=s, steps=80) for s in (3, 4)]
    tail = aemrs._core.Evaluation(g[20:], room, seeds=[3, 4], first_index=20, steps=80)
    head = aemrs._core.Evaluation(g[:20], room, seeds=[3, 4], steps=80, threads=1)
    got = np.concatenate([head.join(), tail.join()])
    assert np.array_equal(got, (np.zeros(30) + whole[0] + whole[1]) / 2)
    with pytest.raises(aemrs.ArgumentError, match="joined already"):
        tail.join()
    with pytest.raises(aemrs.ArgumentError, match="seeds"):
        aemrs._core.Evaluation(g, room, seeds=[])
    with pytest.raises(aemrs.GenomeError, match="shape"):
        aemrs._core.Evaluation(g[:, :5], room, seeds=[1])
