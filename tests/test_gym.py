"""aemrs.envs.explore: Gymnasium's checker, seeding, exactness against rollouts, the vector env
(identical to single envs, next-step autoreset), bad actions, rendering, the docs."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, VectorEnv

import aemrs
import aemrs.envs.explore
import aemrs.envs.frame
from aemrs._core import Batch
from aemrs.sim import seeding
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL

RUN_DEFAULTS = {"fitness": DEFAULT_FITNESS, "noise_model": DEFAULT_NOISE_MODEL}
"""The env's defaults (a run's), which the core's functions do not share."""

ROOT = Path(__file__).resolve().parents[1]
ENV = aemrs.envs.explore.ENV_ID


def make(**kwargs):
    return gymnasium.make(ENV, **kwargs)


def make_vec(n, **kwargs):
    return gymnasium.make_vec(ENV, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def actions(n, seed=0):
    """Forward-heavy random actions, so that robots reach walls and slide along them."""
    return np.random.default_rng(seed).choice(4, size=n, p=[0.6, 0.15, 0.15, 0.1])


@pytest.mark.parametrize("fitness", ["footprint", "centre"])
def test_check_env_passes_without_warnings(fitness):
    env = make(room=3, fitness=fitness, max_steps=50, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    assert env.observation_space == gymnasium.spaces.Box(0, 1, (8,), np.float32)
    assert env.action_space == gymnasium.spaces.Discrete(4)


def test_room_takes_a_number_a_path_or_a_room():
    three = aemrs.Room.bundled(3)
    # a plain number is room 3 of the default set, paper
    for room in (
        3,
        np.int64(3),
        str(ROOT / "rooms" / "paper" / "room3.toml"),
        ROOT / "rooms/paper/room3.toml",
    ):
        env = make(room=room)
        _, info = env.reset(seed=0)
        assert env.unwrapped.room.to_toml() == three.to_toml()
        assert info["max_zones"] == three.max_zones_for(aemrs.sim.model.DEFAULT_FITNESS)
    other = aemrs.Room.bundled(3, "structured").to_toml()
    assert make(room="structured:3").unwrapped.room.to_toml() == other != three.to_toml()
    assert make(room=three).unwrapped.room is three
    with pytest.raises(aemrs.RoomError):
        make(room=7)
    with pytest.raises(aemrs.ArgumentError):
        make(room=3.5)
    centre = make(room=three, fitness="centre", max_steps=200)
    assert centre.reset(seed=0)[1]["max_zones"] == three.max_zones_for("centre", 200) == 201


def run(env, acts, **reset):
    obs, info = env.reset(**reset)
    out = [(obs, 0.0, False, False, info)]
    for a in acts:
        out.append(env.step(a))
        if out[-1][2] or out[-1][3]:
            break
    return out


def same(a, b):
    assert len(a) == len(b)
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(a, b, strict=True):
        assert np.array_equal(o1, o2) and r1 == r2 and te1 == te2 and tr1 == tr2
        assert np.array_equal(i1["pose"], i2["pose"]) and i1["visited"] == i2["visited"]


def test_reset_with_a_seed_is_deterministic_and_the_stream_goes_on():
    env = make(room=6, max_steps=120)
    acts = actions(120)
    first = run(env, acts, seed=5)
    following = run(env, acts)  # the stream's next episode
    same(run(env, acts, seed=5), first)
    same(run(env, acts), following)
    other = make(room=6, max_steps=120)
    same(run(other, acts, seed=5), first)
    assert first[0][4]["sim_seed"] == seeding.draw_seed(seeding.generator(5, seeding.GYM))
    assert following[0][4]["sim_seed"] != first[0][4]["sim_seed"]
    assert run(env, acts, seed=6)[0][4]["sim_seed"] != first[0][4]["sim_seed"]
    # noise-free episodes depend on the actions only
    quiet = make(room=6, max_steps=120, noise=False)
    same(run(quiet, acts, seed=1)[:], run(quiet, acts, seed=2))
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)


@pytest.mark.parametrize(("room", "fitness"), [(1, "footprint"), (6, "centre"), (4, "footprint")])
def test_the_return_is_rollout_actions_fitness_and_the_poses_its_poses(room, fitness):
    r = aemrs.Room.bundled(room)
    acts = actions(400, seed=room)
    episode = aemrs.rollout_actions(acts, r, fitness=fitness)
    env = make(room=r, fitness=fitness, max_steps=400, noise=False)
    out = run(env, acts, seed=0)
    assert len(out) == 401 and out[-1][3] and not out[-1][2]
    poses = np.array([o[4]["pose"] for o in out])
    assert np.array_equal(poses, episode.poses)
    readings = np.array([o[0] for o in out[:-1]], dtype=np.float64)
    assert np.array_equal(np.round(readings * 1023) / 1023, episode.sensors)
    ret = sum(o[1] for o in out)
    assert ret == pytest.approx(episode.fitness, abs=1e-12)
    info = out[-1][4]
    assert (info["visited"], info["max_zones"]) == (episode.visited, episode.max_zones)
    assert info["fitness"] == episode.fitness
    assert np.array_equal(env.unwrapped.zone_map(), episode.zone_map)


def network(genome, readings):
    w1, b1 = genome[:40].reshape(5, 8), genome[40:45]
    w2, b2 = genome[45:55].reshape(2, 5), genome[55:57]
    left, right = w2 @ np.tanh(w1 @ readings + b1) + b2
    return int(left < 0) + 2 * int(right < 0)


def test_a_genome_through_the_env_is_its_rollout():
    room = aemrs.Room.bundled(2)
    genomes = np.random.default_rng(3).uniform(-1, 1, (6, aemrs.GENOME_SIZE))
    for i, g in enumerate(genomes):
        episode = aemrs.rollout(g, room, seed=11, index=i, steps=300, **RUN_DEFAULTS)
        env = make(room=room, max_steps=300)
        obs, info = env.reset(options={"sim_seed": 11, "index": i})
        assert (info["sim_seed"], info["index"]) == (11, i)
        acts, ret, done = [], 0.0, False
        while not done:
            readings = np.round(obs.astype(np.float64) * 1023) / 1023
            acts.append(network(g, readings))
            obs, reward, terminated, truncated, info = env.step(acts[-1])
            ret, done = ret + reward, terminated or truncated
        assert np.array_equal(acts, episode.actions)
        assert info["visited"] == episode.visited
        assert ret == pytest.approx(episode.fitness, abs=1e-12)


def test_the_vector_env_is_n_single_envs_with_next_step_autoreset():
    n, steps, horizon = 5, 25, 70  # two resets per robot, at steps 26 and 52
    envs = make_vec(n, room=6, max_steps=steps)
    assert isinstance(envs, VectorEnv) and isinstance(
        envs.unwrapped, aemrs.envs.explore.ExploreVectorEnv
    )
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert envs.single_observation_space == gymnasium.spaces.Box(0, 1, (8,), np.float32)
    assert envs.action_space == gymnasium.spaces.MultiDiscrete([4] * n)
    singles = [make(room=6, max_steps=steps) for _ in range(n)]
    acts = actions(n * horizon, seed=9).reshape(horizon, n)
    obs, info = envs.reset(seed=40)
    ends = [False] * n
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=40 + i)
        assert np.array_equal(obs[i], o) and np.array_equal(info["pose"][i], inf["pose"])
    resets = 0
    for t in range(horizon):
        obs, reward, terminated, truncated, info = envs.step(acts[t])
        assert info["_pose"].all() and (info["max_zones"] == singles[0].unwrapped.max_zones).all()
        for i, env in enumerate(singles):
            if ends[i]:  # next-step autoreset: reset, the action ignored, reward 0, no flags
                o, inf = env.reset()
                r, te, tr = 0.0, False, False
                resets += 1
            else:
                o, r, te, tr, inf = env.step(acts[t, i])
            ends[i] = te or tr
            assert np.array_equal(obs[i], o) and reward[i] == r, (t, i)
            assert (terminated[i], truncated[i]) == (te, tr), (t, i)
            assert np.array_equal(info["pose"][i], inf["pose"])
            assert info["visited"][i] == inf["visited"]
    assert resets == 2 * n


def test_an_autoreset_step_ignores_the_action_and_starts_the_next_episode():
    envs = make_vec(3, room=1, max_steps=4)
    envs.reset(seed=0)
    for _ in range(4):
        _, _, _, truncated, _ = envs.step(np.zeros(3, dtype=np.int64))
    assert truncated.all()
    first = envs.step(np.zeros(3, dtype=np.int64))
    envs.reset(seed=0)
    for _ in range(4):
        envs.step(np.zeros(3, dtype=np.int64))
    second = envs.step(np.full(3, 3))
    for a, b in zip(first[:4], second[:4], strict=True):
        assert np.array_equal(a, b)
    obs, reward, terminated, truncated, info = first
    assert (reward == 0).all() and not terminated.any() and not truncated.any()
    assert (info["visited"] < 10).all()  # the start pose's zones only
    # the episodes after an autoreset are the streams' next ones, as single envs have them
    single = make(room=1, max_steps=4)
    single.reset(seed=1)
    assert np.array_equal(single.reset()[0], obs[1])
    # reset_mask resets the masked robots only
    envs.step(np.zeros(3, dtype=np.int64))
    poses = envs.step(np.zeros(3, dtype=np.int64))[4]["pose"].copy()
    obs, info = envs.reset(options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(info["pose"][[0, 2]], poses[[0, 2]])
    assert np.array_equal(info["pose"][1], aemrs.Room.bundled(1).start)


def test_one_or_two_threads_give_the_same_steps():
    acts = actions(256 * 30, seed=4).reshape(30, 256)
    outs = []
    for threads in (1, 2):
        envs = make_vec(256, room=5, max_steps=1000, threads=threads)
        envs.reset(seed=3)
        outs.append([envs.step(a)[:4] for a in acts])
    for a, b in zip(*outs, strict=True):
        for x, y in zip(a, b, strict=True):
            assert np.array_equal(x, y)


BAD_SINGLE = [4, -1, 2.5, float("nan"), np.float64("inf"), [1, 2], np.array([[1]]), "a", True]


@pytest.mark.parametrize("bad", BAD_SINGLE, ids=repr)
def test_bad_single_actions_raise_argument_errors_and_change_nothing(bad):
    env = make(room=2, max_steps=20)
    env.reset(seed=0)
    env.step(0)
    with pytest.raises(aemrs.ArgumentError, match=r"^action must be one integer 0 to 3") as e:
        env.step(bad)
    assert isinstance(e.value, aemrs.AemrsError) and isinstance(e.value, ValueError)
    # the episode goes on as if the bad call had not happened
    reference = make(room=2, max_steps=20)
    reference.reset(seed=0)
    reference.step(0)
    same([env.step(1)], [reference.step(1)])


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        (np.array([0, 1, 4]), r"actions\[2\] is 4, expected 0, 1, 2 or 3"),
        (np.array([0, -1, 0]), r"actions\[1\] is -1"),
        (np.array([0.0, np.nan, 0.0]), r"actions\[1\] is NaN"),
        (np.array([0.5, 0, 0]), r"actions\[0\] is 0.5"),
        (np.array([0, 1]), r"one action per environment \(3\), got 2"),
        (np.zeros((3, 1), dtype=np.int64), r"1-dimensional"),
        (np.array(["a", "b", "c"]), r"integers"),
        (np.array([2**63, 0, 0], dtype=np.uint64), r"actions\[0\] is 9223372036854775808"),
    ],
)
def test_bad_vector_actions_raise_argument_errors(bad, message):
    envs = make_vec(3, room=2, max_steps=20)
    envs.reset(seed=0)
    with pytest.raises(aemrs.ArgumentError, match=message):
        envs.step(bad)
    # whole floats and other integer dtypes are actions too
    envs.step(np.array([0.0, 1.0, 2.0]))
    envs.step(np.array([3, 0, 1], dtype=np.uint8))


def test_the_core_batch_refuses_bad_setups():
    room = aemrs.Room.bundled(1)
    with pytest.raises(aemrs.ArgumentError, match="room_index"):
        Batch([room], [0, 1])
    with pytest.raises(aemrs.ArgumentError, match="fitness"):
        Batch([room], [0, 0], fitness=["centre"])
    with pytest.raises(aemrs.ArgumentError, match="steps"):
        Batch([room], [0], steps=0)
    b = Batch([room, aemrs.Room.bundled(2)], [0, 1], fitness=["centre", "footprint"])
    assert len(b) == 2 and list(b.max_zones) == [1001, aemrs.Room.bundled(2).max_zones]
    with pytest.raises(aemrs.ArgumentError, match="has not been reset"):
        b.step([0, 0])
    with pytest.raises(aemrs.ArgumentError, match="cannot reset environment -1"):
        b.reset([(-1, 0, 0)])
    r = b.reset([(0, 1, 0), (1, 1, 0)])
    assert r.observations.shape == (2, 8) and r.observations.dtype == np.float32
    assert (r.rewards == 0).all()


def test_render_draws_room_zones_path_and_robot():
    env = make(room=6, max_steps=200, render_mode="rgb_array")
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.unwrapped.render()
    env.reset(seed=2)
    for a in actions(200, seed=2):
        env.step(a)
    frame = env.render()
    assert frame.shape == (400, 400, 3) and frame.dtype == np.uint8
    colours = {tuple(c) for c in frame.reshape(-1, 3)}
    for colour in (
        aemrs.envs.frame._VISITED,
        aemrs.envs.frame._WALL,
        aemrs.envs.frame._PATH,
        aemrs.envs.frame._ROBOT,
    ):
        assert colour in colours
    # the visited area in the frame matches the zone map's share of visited zones
    visited = (env.unwrapped.zone_map() == 1).mean()
    blue = (frame == aemrs.envs.frame._VISITED).all(axis=2).mean()
    assert 0.5 * visited < blue <= visited
    assert make(room=6).unwrapped.render() is None


def test_docs_gym_examples_run():
    doc = (ROOT / "docs" / "gym.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", doc, flags=re.S)
    assert len(blocks) == 3
    for code in blocks:
        exec(compile(code, "docs/gym.md", "exec"), {"__name__": "docs"})


def test_each_env_has_its_own_observation_space():
    """Seeding one env's observation space leaves every other env's space alone."""
    a, b = make(), make()
    vec = make_vec(2)
    for one, other in ((a, b), (a, vec)):
        space = one.observation_space
        other_space = getattr(other, "single_observation_space", other.observation_space)
        assert space is not other_space and space == other_space
    a.observation_space.seed(0)
    b.observation_space.seed(1)
    vec.single_observation_space.seed(2)
    fresh = gymnasium.spaces.Box(0.0, 1.0, (8,), np.float32, seed=0)
    np.testing.assert_array_equal(a.observation_space.sample(), fresh.sample())


def test_reset_calls_gymnasiums_reset_with_the_seed(monkeypatch):
    """``ExploreEnv.reset`` goes through ``gymnasium.Env.reset(seed=...)``, as Gymnasium asks."""
    seen = []
    real = gymnasium.Env.reset

    def spy(self, *, seed=None, options=None):
        seen.append(seed)
        return real(self, seed=seed, options=options)

    monkeypatch.setattr(gymnasium.Env, "reset", spy)
    env = aemrs.envs.explore.ExploreEnv(room=3, max_steps=20)
    _, info = env.reset(seed=5)
    env.reset()
    assert seen == [5, None]
    assert env.np_random_seed == 5
    # the episode streams are still aemrs' own: generator(seed, GYM), its first draw
    assert info["sim_seed"] == seeding.draw_seed(seeding.generator(5, seeding.GYM))


# -- Gymnasium's own machinery: its vector envs, make_vec in every mode, its wrappers --------

VEC_N, VEC_STEPS, VEC_HORIZON = 4, 9, 40
"""Four robots, episodes of 9 steps, 40 steps: four whole episodes per robot in each mode."""
VEC_SEEDS = range(12)
VEC_ACTS = actions(VEC_N * VEC_HORIZON, seed=21).reshape(VEC_N, VEC_HORIZON)
"""Robot i's k-th action (k counts the actions it performs, not the steps it is called)."""


def single_factory(**kwargs):
    return lambda: gymnasium.make(ENV, room=3, max_steps=VEC_STEPS, **kwargs)


def vectorised(kind, mode=AutoresetMode.NEXT_STEP):
    """The env vectorised by ``kind``: Gymnasium's vector classes or ``make_vec``'s modes."""
    if kind == "SyncVectorEnv":
        return gymnasium.vector.SyncVectorEnv([single_factory()] * VEC_N, autoreset_mode=mode)
    if kind == "AsyncVectorEnv":
        return gymnasium.vector.AsyncVectorEnv([single_factory()] * VEC_N, autoreset_mode=mode)
    kwargs = {} if kind == "vector_entry_point" else {"vector_kwargs": {"autoreset_mode": mode}}
    return gymnasium.make_vec(
        ENV, num_envs=VEC_N, vectorization_mode=kind, room=3, max_steps=VEC_STEPS, **kwargs
    )


def episodes(envs, mode, seed):
    """Each robot's episodes, each a list of (observation, reward, terminated, truncated),
    the first entry the reset's; driven by ``VEC_ACTS`` and read back the same in every
    autoreset mode (like with like):

    - next-step: the step after an episode ends resets the robot, ignores its action and
      returns the next episode's first observation (reward 0, no flags): it is that
      episode's first entry, and the robot's action count does not advance;
    - same-step: the step that ends an episode returns the next one's first observation
      and the last one in ``info["final_obs"]``;
    - disabled: ended robots are reset by ``reset(options={"reset_mask": ...})``, which
      draws their next episodes from their streams as an autoreset does.
    """
    obs, _ = envs.reset(seed=seed)
    eps = [[[(obs[i], 0.0, False, False)]] for i in range(VEC_N)]
    done_count, ended = [0] * VEC_N, [False] * VEC_N
    for _ in range(VEC_HORIZON):
        acts = np.array([VEC_ACTS[i, done_count[i]] for i in range(VEC_N)])
        obs, reward, terminated, truncated, info = envs.step(acts)
        for i in range(VEC_N):
            if mode == AutoresetMode.NEXT_STEP and ended[i]:
                assert (reward[i], terminated[i], truncated[i]) == (0.0, False, False)
                eps[i].append([(obs[i], 0.0, False, False)])
                ended[i] = False
                continue
            done_count[i] += 1
            ended[i] = bool(terminated[i] or truncated[i])
            last = info["final_obs"][i] if mode == AutoresetMode.SAME_STEP and ended[i] else obs[i]
            eps[i][-1].append((last, reward[i], terminated[i], truncated[i]))
            if mode == AutoresetMode.SAME_STEP and ended[i]:
                eps[i].append([(obs[i], 0.0, False, False)])
                ended[i] = False
        if mode == AutoresetMode.DISABLED and any(ended):
            obs, _ = envs.reset(options={"reset_mask": np.array(ended)})
            for i in np.flatnonzero(ended):
                eps[i].append([(obs[i], 0.0, False, False)])
            ended = [False] * VEC_N
    return [[e for e in robot if len(e) == VEC_STEPS + 1] for robot in eps]


def same_episodes(got, want):
    assert [len(robot) for robot in got] == [len(robot) for robot in want] == [4] * VEC_N
    for robot_got, robot_want in zip(got, want, strict=True):
        for e_got, e_want in zip(robot_got, robot_want, strict=True):
            for (o1, r1, te1, tr1), (o2, r2, te2, tr2) in zip(e_got, e_want, strict=True):
                assert np.array_equal(o1, o2) and r1 == r2 and (te1, tr1) == (te2, tr2)
            assert [s[3] for s in e_got] == [False] * VEC_STEPS + [True]  # the budget
            assert not any(s[2] for s in e_got)


VEC_KINDS = ["SyncVectorEnv", "AsyncVectorEnv", "sync", "async"]
"""Gymnasium's vector envs and ``make_vec``'s modes that wrap single envs."""


@pytest.fixture(scope="module")
def reference():
    """``vector_entry_point``'s episodes (next-step autoreset), per seed, and its step infos."""
    envs = vectorised("vector_entry_point")
    return {seed: episodes(envs, AutoresetMode.NEXT_STEP, seed) for seed in VEC_SEEDS}


@pytest.mark.parametrize("kind", VEC_KINDS)
@pytest.mark.parametrize(
    "mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED], ids=str
)
def test_gymnasiums_vector_envs_give_the_vector_entry_points_episodes(kind, mode, reference):
    envs = vectorised(kind, mode)
    try:
        assert envs.metadata["autoreset_mode"] == mode
        for seed in VEC_SEEDS:
            same_episodes(episodes(envs, mode, seed), reference[seed])
    finally:
        envs.close(terminate=True)  # a plain close waits for a failed call: for ever


@pytest.mark.parametrize("kind", VEC_KINDS)
def test_next_step_vector_envs_equal_the_vector_entry_point_step_by_step(kind):
    # next-step autoreset in both: the same steps, flags and infos, the batched uint64 seeds
    # included (a seed of 2**63 or more overflowed Gymnasium's int64 info arrays)
    ours, theirs = vectorised("vector_entry_point"), vectorised(kind)
    big = 0
    try:
        for seed in VEC_SEEDS:
            a, ia = ours.reset(seed=seed)
            b, ib = theirs.reset(seed=seed)
            outs = [((a, ia), (b, ib))]
            for t in range(VEC_HORIZON):
                outs.append((ours.step(VEC_ACTS[:, t]), theirs.step(VEC_ACTS[:, t])))
            for x, y in outs:
                for u, v in zip(x[:-1], y[:-1], strict=True):
                    assert np.array_equal(u, v)
                ix, iy = x[-1], y[-1]
                assert set(iy) == set(ix)
                for key in ("pose", "visited", "max_zones", "fitness", "sim_seed", "index"):
                    assert iy[key].dtype == ix[key].dtype, key
                    assert np.array_equal(iy[key], ix[key]) and iy[f"_{key}"].all(), key
                assert ix["sim_seed"].dtype == np.uint64
                big += int((ix["sim_seed"] >= 2**63).sum())
    finally:
        theirs.close(terminate=True)
    assert big > 0  # seeds above int64's range were met, about half of them


def test_record_episode_statistics_returns_are_the_fitness():
    # the single-env wrapper inside a Gymnasium vector env, and the vector wrapper around the
    # vector entry point, report the same episodes: length the budget, return the fitness
    wrapped = gymnasium.vector.SyncVectorEnv(
        [lambda: gymnasium.wrappers.RecordEpisodeStatistics(single_factory()())] * VEC_N
    )
    vec = gymnasium.wrappers.vector.RecordEpisodeStatistics(vectorised("vector_entry_point"))
    seen = 0
    for seed in VEC_SEEDS:
        wrapped.reset(seed=seed)
        vec.reset(seed=seed)
        for t in range(VEC_HORIZON):
            *_, truncated, wi = wrapped.step(VEC_ACTS[:, t])
            *_, vi = vec.step(VEC_ACTS[:, t])
            assert ("episode" in wi) == ("episode" in vi) == truncated.any()
            if not truncated.any():
                continue
            ends = vi["_episode"]
            assert np.array_equal(wi["_episode"], ends)
            assert (wi["episode"]["l"][ends] == VEC_STEPS).all()
            assert (vi["episode"]["l"][ends] == VEC_STEPS).all()
            np.testing.assert_allclose(wi["episode"]["r"][ends], vi["fitness"][ends], atol=1e-12)
            np.testing.assert_allclose(vi["episode"]["r"][ends], vi["fitness"][ends], atol=1e-12)
            seen += int(ends.sum())
    assert seen == 4 * VEC_N * len(VEC_SEEDS)


@pytest.mark.parametrize("steps", [1, 2, 5, 120])
def test_the_step_budget_truncates_and_never_terminates(steps):
    # going straight in room 3 visits a new centre zone every step, so in 1, 2 or 5 steps it
    # visits all of Z_max (steps + 1) on the last step: the budget still ends the episode,
    # truncated, not terminated (Gymnasium's time limit); the return is the fitness
    env = make(room=3, max_steps=steps)
    out = run(env, [0] * steps, seed=0)
    assert [o[3] for o in out] == [False] * steps + [True]
    assert not any(o[2] for o in out)
    info = out[-1][4]
    assert (info["visited"] == info["max_zones"]) == (steps <= 5)
    assert sum(o[1] for o in out) == pytest.approx(info["fitness"], abs=1e-12)
    envs = make_vec(2, room=3, max_steps=steps)
    envs.reset(seed=0)
    for _ in range(steps):
        _, _, terminated, truncated, _ = envs.step(np.zeros(2, dtype=np.int64))
    assert truncated.all() and not terminated.any()


def test_visiting_all_of_z_max_before_the_budget_terminates():
    # a 275 mm room of 3 x 3 zones: this forward-heavy walk visits all nine in 141 steps;
    # that step is terminated, not truncated, and the fitness is 1
    tiny = aemrs.Room.from_toml("schema = 1\nsize = 275.0\nzones = 3\n")
    env = make(room=tiny, max_steps=400)
    out = run(env, actions(400, seed=0), seed=0)
    assert len(out) == 142 and out[-1][2] and not out[-1][3]
    assert not any(o[2] or o[3] for o in out[:-1])
    assert out[-1][4]["fitness"] == 1.0
    assert sum(o[1] for o in out) == pytest.approx(1.0, abs=1e-12)


def test_the_info_seeds_are_uint64_and_replay_their_episode():
    env = make(room=3, max_steps=30)
    firsts = [env.reset(seed=s) for s in range(8)]
    big = [(obs, info) for obs, info in firsts if info["sim_seed"] >= 2**63]
    assert big, "no seed of 2**63 or more among eight draws"
    for obs, info in firsts:
        assert type(info["sim_seed"]) is np.uint64 and type(info["index"]) is np.uint64
        again, same = env.reset(options={"sim_seed": info["sim_seed"], "index": info["index"]})
        assert np.array_equal(again, obs) and same["sim_seed"] == info["sim_seed"]
