"""Gymnasium environments of aemrs: drive the robot with any controller.

Importing this module registers ``aemrs/Explore-v0`` (needs ``pip install 'aemrs[gym]'``)::

    import gymnasium
    import aemrs.envs

    env = gymnasium.make("aemrs/Explore-v0", room=3, fitness="footprint", max_steps=1000)
    envs = gymnasium.make_vec("aemrs/Explore-v0", num_envs=256,
                              vectorization_mode="vector_entry_point")

Both run on the batched core (``aemrs._core.Batch``): a single environment is a batch of
one, a vector environment steps all its robots in one call into Rust with the GIL
released. An episode is exactly the simulator's: its observations are the readings a
rollout's controller sees, the same actions give ``rollout_actions``' poses and zones, and
the rewards (zones first counted in a step over Z_max; the first step also counts the start
pose's zones) add up to the episode's fitness. See docs/gym.md.

Seeding follows Gymnasium: ``reset(seed=s)`` starts the stream ``seeding.generator(s, GYM)``
and each episode runs on its next draw (``seeding.draw_seed``); ``reset()`` goes on with the
stream. ``reset(options={"sim_seed": s, "index": i})`` runs the episode on the simulator
streams ``(s, i)`` themselves, as ``rollout(genome, room, seed=s, index=i)`` does.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any, SupportsFloat

import numpy as np
import numpy.typing as npt

try:
    import gymnasium as gym
except ImportError as e:  # pragma: no cover - depends on the installed extras
    raise ImportError("aemrs.envs needs gymnasium: pip install 'aemrs[gym]'") from e
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from aemrs._core import MAX_STEPS, SENSOR_LAYOUT, ArgumentError, Batch, Room
from aemrs.envs.frame import render_frame
from aemrs.sim import seeding
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL
from aemrs.sim.rooms import bundled_ref

__all__ = ["ENV_ID", "ExploreEnv", "ExploreVectorEnv", "render_frame", "resolve_room"]

ENV_ID = "aemrs/Explore-v0"

RoomLike = int | str | os.PathLike[str] | Room


def _observation_space() -> spaces.Space[npt.NDArray[np.float32]]:
    """The eight readings' space: a new ``Box`` per environment (each seeds its own)."""
    return spaces.Box(0.0, 1.0, (len(SENSOR_LAYOUT),), np.float32)


_METADATA: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}
_VECTOR_METADATA: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}


def resolve_room(room: RoomLike) -> Room:
    """A ``Room`` from a bundled room (``3`` or ``"paper:3"``), a room file path or a ``Room``."""
    if isinstance(room, Room):
        return room
    if isinstance(room, bool):
        raise ArgumentError(f"room must be a bundled number, a path or a Room, got {room!r}")
    if isinstance(room, (int, np.integer)):
        return Room.bundled(int(room))
    if isinstance(room, str) and (ref := bundled_ref(room)) is not None:
        return Room.bundled(ref[1], ref[0])
    if isinstance(room, (str, os.PathLike)):
        return Room.load(room)
    raise ArgumentError(f"room must be a bundled number, a path or a Room, got {room!r}")


def _check_max_steps(max_steps: object) -> None:
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)):
        raise ArgumentError(f"max_steps must be an integer 1..{MAX_STEPS}, got {max_steps!r}")
    if not 1 <= max_steps <= MAX_STEPS:
        raise ArgumentError(f"max_steps must be an integer 1..{MAX_STEPS}, got {max_steps}")


def _terminated(
    terminated: npt.NDArray[np.bool_], truncated: npt.NDArray[np.bool_]
) -> npt.NDArray[np.bool_]:
    """Gymnasium's ``terminated`` from the core's flags.

    The core's (all Z_max zones visited), unless the step budget ended the episode in that
    step: that is a time limit, so ``truncated`` alone, as ``TimeLimit`` has it.
    """
    return terminated & ~truncated


def _fresh_seed() -> int:
    """A random 64-bit seed from the operating system, for an environment never seeded."""
    return int(np.random.SeedSequence().generate_state(1, np.uint64)[0])


def _episode_key(rng: np.random.Generator, options: dict[str, Any] | None) -> tuple[int, int]:
    """The simulator ``(seed, index)`` of the next episode: ``options`` or a draw."""
    if options and "sim_seed" in options:
        seed = seeding.check_seed(options["sim_seed"], name="options['sim_seed']")
        index = seeding.check_seed(options.get("index", 0), name="options['index']")
        return seed, index
    return seeding.draw_seed(rng), 0


class ExploreEnv(gym.Env[npt.NDArray[np.float32], np.int64]):
    """One Khepera robot exploring a room (``aemrs/Explore-v0``).

    Observation: the eight IR readings, ``Box(0, 1, (8,), float32)`` (the core's readings
    are multiples of 1/1023; ``np.round(obs * 1023) / 1023`` gives them back exactly in
    float64). Action: ``Discrete(4)``, the AEM actions (0 forward 55 mm, 1 left 30°, 2 right
    30°, 3 turn 180°). Reward: zones first visited in the step over Z_max (the first step
    also counts the start pose's zones), so an episode's return is its fitness. Truncated
    after ``max_steps`` steps, with ``terminated`` false (a time limit, as ``TimeLimit``
    has it); terminated once all Z_max zones are visited before that. ``info``: ``pose``
    (x, y mm, heading rad), ``visited`` (Z_v), ``max_zones`` (Z_max), ``fitness``, and the
    episode's simulator streams ``sim_seed`` and ``index`` as ``numpy.uint64`` (exact, and
    batched by Gymnasium's vector envs into uint64 arrays).

    Args:
        room: a bundled room (a number 1 to ``BUNDLED_ROOMS`` of the default set, or
            ``"SET:N"``), a room file path or a ``Room``.
        fitness: ``"centre"`` (default) or ``"footprint"`` (see ``aemrs.FITNESS_RULES``).
        max_steps: episode length, steps.
        noise: whether the sensors are noisy.
        noise_model: ``"additive-all"`` (default), ``"multiplicative"`` or ``"additive"``.
        render_mode: ``None`` or ``"rgb_array"`` (room, zones, path and robot).
    """

    metadata = _METADATA

    def __init__(
        self,
        room: RoomLike = 1,
        fitness: str = DEFAULT_FITNESS,
        max_steps: int = 1000,
        noise: bool = True,
        noise_model: str = DEFAULT_NOISE_MODEL,
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ArgumentError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        _check_max_steps(max_steps)
        self.room = resolve_room(room)
        self.fitness = fitness
        self.max_steps = max_steps
        self.render_mode = render_mode
        self._batch = Batch(
            [self.room],
            [0],
            steps=max_steps,
            noise=noise,
            noise_model=noise_model,
            fitness=fitness,
        )
        self.max_zones = int(self._batch.max_zones[0])
        self.observation_space = _observation_space()
        self.action_space = spaces.Discrete(4)
        self._key = (0, 0)
        self._path: list[npt.NDArray[np.float64]] = []

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        """Start an episode (see the module doc for seeding and ``options``).

        Gymnasium's ``Env.reset(seed=...)`` runs first; the environment's generator is then
        aemrs' stream ``seeding.generator(seed, GYM)`` (``np_random_seed`` is ``seed``).
        """
        if seed is not None:
            seed = seeding.check_seed(seed)
        super().reset(seed=seed)
        if seed is not None:
            self._np_random = seeding.generator(seed, seeding.GYM)
            self._np_random_seed = seed
        elif self._np_random is None:
            fresh = _fresh_seed()
            self._np_random = seeding.generator(fresh, seeding.GYM)
            self._np_random_seed = fresh
        self._key = _episode_key(self.np_random, options)
        r = self._batch.reset([(0, *self._key)])
        self._path = [r.poses[0]] if self.render_mode else []
        return r.observations[0], self._info(r.poses[0], int(r.visited[0]))

    def step(
        self, action: Any
    ) -> tuple[npt.NDArray[np.float32], SupportsFloat, bool, bool, dict[str, Any]]:
        """Perform one action (an integer 0-3, or a whole float); else ``ArgumentError``."""
        a = np.asarray(action)
        if a.shape not in ((), (1,)) or a.dtype.kind not in "iuf" or a.item() not in (0, 1, 2, 3):
            raise ArgumentError(f"action must be one integer 0 to 3, got {action!r}")
        r = self._batch.step(a.reshape(1))
        if self.render_mode:
            self._path.append(r.poses[0])
        info = self._info(r.poses[0], int(r.visited[0]))
        return (
            r.observations[0],
            float(r.rewards[0]),
            bool(_terminated(r.terminated, r.truncated)[0]),
            bool(r.truncated[0]),
            info,
        )

    def _info(self, pose: npt.NDArray[np.float64], visited: int) -> dict[str, Any]:
        return {
            "pose": pose,
            "visited": visited,
            "max_zones": self.max_zones,
            "fitness": visited / max(self.max_zones, 1),
            "sim_seed": np.uint64(self._key[0]),
            "index": np.uint64(self._key[1]),
        }

    def zone_map(self) -> npt.NDArray[np.int8]:
        """(zones, zones) map of the current episode: -1 unreachable, 0 unvisited, 1 visited."""
        return self._batch.zone_map(0)

    def render(self) -> npt.NDArray[np.uint8] | None:
        """An RGB frame (``render_mode="rgb_array"``) of room, visited zones, path and robot."""
        if self.render_mode is None:
            return None
        if not self._path:
            raise gym.error.ResetNeeded("call reset() before render()")
        return render_frame(self.room, self.zone_map(), np.array(self._path))


class ExploreVectorEnv(VectorEnv[npt.NDArray[np.float32], npt.NDArray[np.int64], Any]):
    """``num_envs`` robots stepped together in one call into the core (``make_vec``).

    Sub-environment ``i`` is exactly an ``ExploreEnv`` with the same arguments reset with
    ``seed + i`` (Gymnasium's convention; a list gives each its own); autoreset is next-step
    (``metadata["autoreset_mode"]``): the step after an episode ends resets that robot,
    ignores its action and returns its first observation with reward 0 and both flags
    false. ``info`` holds what a single environment's does, batched: ``pose`` (N, 3),
    ``visited``, ``max_zones``, ``fitness``, ``sim_seed`` and ``index`` (N,), each with
    Gymnasium's ``_key`` mask. ``reset(options={"reset_mask": mask})`` resets only the
    masked robots. ``threads``: ``None`` steps on all cores, else on that many threads.
    """

    metadata = _VECTOR_METADATA

    def __init__(
        self,
        num_envs: int = 1,
        room: RoomLike = 1,
        fitness: str = DEFAULT_FITNESS,
        max_steps: int = 1000,
        noise: bool = True,
        noise_model: str = DEFAULT_NOISE_MODEL,
        render_mode: str | None = None,
        threads: int | None = None,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ArgumentError(f"num_envs must be a positive integer, got {num_envs!r}")
        if render_mode is not None:
            raise ArgumentError("the vector environment does not render; use ExploreEnv")
        _check_max_steps(max_steps)
        self.room = resolve_room(room)
        self.num_envs = num_envs
        self.max_steps = max_steps
        self.render_mode = None
        self._batch = Batch(
            [self.room],
            [0] * num_envs,
            steps=max_steps,
            noise=noise,
            noise_model=noise_model,
            fitness=fitness,
            threads=threads,
        )
        self._max_zones = self._batch.max_zones
        self.single_observation_space = _observation_space()
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs
        self._autoreset = np.zeros(num_envs, dtype=np.bool_)
        self._all = np.ones(num_envs, dtype=np.bool_)
        self._keys = np.zeros((num_envs, 2), dtype=np.uint64)

    def _key(self, i: int, seed: int | None) -> tuple[int, int, int]:
        rng = self._rngs[i]
        if seed is not None or rng is None:
            base = _fresh_seed() if seed is None else seeding.check_seed(seed)
            rng = self._rngs[i] = seeding.generator(base, seeding.GYM)
        return i, seeding.draw_seed(rng), 0

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        """Reset every robot (or those of ``options["reset_mask"]``); see the class doc."""
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [seeding.check_seed(seed) + i for i in range(n)]
        else:
            seeds = list(seed)  # type: ignore[arg-type]
            if len(seeds) != n:
                raise ArgumentError(f"seed must be one int or {n} seeds, got {len(seeds)}")
        mask = self._all
        if options and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.dtype != np.bool_ or mask.shape != (n,):
                raise ArgumentError(f"options['reset_mask'] must be a ({n},) bool array")
        resets = [self._key(i, seeds[i]) for i in np.flatnonzero(mask).tolist()]
        r = self._batch.reset(resets)
        self._note(resets)
        self._autoreset[mask] = False
        return r.observations, self._info(r.poses, r.visited)

    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, Any],
    ]:
        """Step every robot with ``actions`` (N integers 0-3), autoresetting ended ones."""
        resets = None
        if self._autoreset.any():
            resets = [self._key(i, None) for i in np.flatnonzero(self._autoreset).tolist()]
        r = self._batch.step(actions, resets)
        self._note(resets or [])
        self._autoreset = r.terminated | r.truncated
        terminated = _terminated(r.terminated, r.truncated)
        return r.observations, r.rewards, terminated, r.truncated, self._info(r.poses, r.visited)

    def _note(self, resets: list[tuple[int, int, int]]) -> None:
        """Records the simulator streams of the episodes just (re)started."""
        for i, seed, index in resets:
            self._keys[i] = (seed, index)

    def _info(
        self, poses: npt.NDArray[np.float64], visited: npt.NDArray[np.int64]
    ) -> dict[str, Any]:
        info: dict[str, Any] = {
            "pose": poses,
            "visited": visited,
            "max_zones": self._max_zones.copy(),
            "fitness": visited / np.maximum(self._max_zones, 1),
            "sim_seed": self._keys[:, 0].copy(),
            "index": self._keys[:, 1].copy(),
        }
        for key in list(info):
            info[f"_{key}"] = self._all.copy()
        return info

    def zone_map(self, env: int) -> npt.NDArray[np.int8]:
        """(zones, zones) map of robot ``env``'s current episode."""
        return self._batch.zone_map(env)


if ENV_ID not in gym.registry:
    gym.register(
        id=ENV_ID,
        entry_point="aemrs.envs.explore:ExploreEnv",
        vector_entry_point="aemrs.envs.explore:ExploreVectorEnv",
    )
