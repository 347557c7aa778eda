"""Type stubs of the compiled simulator core ``aemrs._core`` (Rust: crates/aem-core)."""

from collections.abc import Sequence
from os import PathLike
from typing import final

import numpy as np
import numpy.typing as npt

__all__ = [
    "BASELINES",
    "BUNDLED_ROOMS",
    "CONTACTS",
    "CONTACT_TOLERANCE",
    "CPU_FEATURES",
    "DEBUG_BUILD",
    "DEFAULT_FITNESS",
    "DEFAULT_NOISE_MODEL",
    "DEFAULT_ROOM_SET",
    "FITNESS_RULES",
    "GENOME_SIZE",
    "MAX_ACTUATOR_NOISE",
    "MAX_ENVS",
    "MAX_POPULATION",
    "MAX_SENSOR_RANGE",
    "MAX_STEPS",
    "MAX_TEST_TRIALS",
    "MAX_THREADS",
    "MAX_TRIALS",
    "MODEL_VERSION",
    "NOISE_MODELS",
    "ROBOT_RADIUS",
    "ROOM_SETS",
    "SENSOR_LAYOUT",
    "SENSOR_RANGE",
    "SENSOR_SPREAD",
    "START_HEADINGS",
    "AemrsError",
    "ArgumentError",
    "Batch",
    "BatchStep",
    "Episode",
    "Evaluation",
    "GenomeError",
    "Room",
    "RoomError",
    "__version__",
    "evaluate",
    "rollout",
    "rollout_actions",
    "rollout_baseline",
    "sense",
]

__version__: str
GENOME_SIZE: int
"""57: W1 (5 x 8, row-major), b1 (5), W2 (2 x 5, row-major), b2 (2)."""
MODEL_VERSION: int
"""Version of the simulated model, raised whenever the same seed would give other results."""
MAX_STEPS: int
"""The longest episode accepted, steps (1 000 000)."""
MAX_ACTUATOR_NOISE: float
"""The largest ``actuator_noise=`` (1.0: each step and turn off by up to ±100 %)."""
MAX_THREADS: int
"""Most threads an ``evaluate``, ``Evaluation`` or ``Batch`` may run on (1024)."""
MAX_POPULATION: int
"""Most rows (individuals) of one ``evaluate`` / ``Evaluation`` (100 000)."""
MAX_TRIALS: int
"""Most seeds (trials per individual) of one ``Evaluation`` (1000)."""
MAX_TEST_TRIALS: int
"""Most test trials per room: they are the rows of one ``evaluate`` (= MAX_POPULATION)."""
MAX_ENVS: int
"""Most environments of one ``Batch`` (100 000)."""
BUNDLED_ROOMS: int
"""Rooms per bundled set, numbered 1 to BUNDLED_ROOMS (6)."""
ROOM_SETS: tuple[str, ...]
"""The bundled room sets, the default first: "structured" and "paper"."""
DEFAULT_ROOM_SET: str
"""The set a plain room number refers to."""
CPU_FEATURES: tuple[str, ...]
"""The CPU features beyond x86-64's baseline the core was compiled for, of ``sse4.2``, ``avx``,
``avx2``, ``fma``, ``bmi2``, ``avx512f`` (empty for a portable build; ``make install`` builds
for the machine's own CPU). The results are the same bit for bit either way."""
DEBUG_BUILD: bool
"""True when this extension was compiled without optimisation (a debug build, e.g.
``maturin develop --profile dev``): the simulator then runs about 100 times slower."""
ROBOT_RADIUS: float
"""Robot disc radius, mm (27.5)."""
CONTACT_TOLERANCE: float
"""The one contact tolerance, mm (1e-6): a move is blocked only if it would overlap a shape
by more, a zone is visited only if the swept disc overlaps it by more."""
SENSOR_RANGE: float
"""Length of each sensor ray, mm (50): the default of every ``sensor_range=``."""
MAX_SENSOR_RANGE: float
"""The longest sensor ray an episode may ask for (``sensor_range=``), mm (1000)."""
SENSOR_SPREAD: float
"""Angle of the side rays from the sensor's axis, radians (15 degrees)."""
SENSOR_LAYOUT: npt.NDArray[np.float64]
"""(8, 3): sensor x, y (mm, robot frame: x forward, y left) and direction (rad, CCW)."""
BASELINES: tuple[str, ...]
"""Names of the scripted baseline controllers: "random", "bouncer", "wall-follower"."""
FITNESS_RULES: tuple[str, ...]
"""The fitness readings: "footprint" (zones the swept body overlaps; Z_max = zones the body
can reach) and "centre" (the centre's zone after each step; Z_max = min(steps + 1, zones
holding a reachable centre position)); the default is DEFAULT_FITNESS."""
NOISE_MODELS: tuple[str, ...]
"""How sensor noise u ~ U[-0.05, 0.05) enters a reading v, clipped to [0, 1]:
"multiplicative" (v * (1 + u), non-zero readings only), "additive" (v + u, non-zero
readings only) and "additive-all" (v + u on every reading, zero included); the default is
DEFAULT_NOISE_MODEL."""
DEFAULT_FITNESS: str
"""The fitness reading every function, ``Batch``, a run and the gym env use unless given
one: "centre" (the core's ``aem_core::DEFAULT_FITNESS``, the one place it is set)."""
DEFAULT_NOISE_MODEL: str
"""The noise model every function, ``Batch``, a run and the gym env use unless given one:
"additive-all" (the core's ``aem_core::DEFAULT_NOISE_MODEL``)."""
CONTACTS: tuple[str, ...]
"""What a blocked forward move does (``contacts=``): "stop" (the default: it stops at the
contact) or "slide" (it goes on along the contact tangent for the rest of its 55 mm,
stopping at the slide's own contact; docs/model.md). ``sensor_range=`` (mm, in
(0, MAX_SENSOR_RANGE]; ``None``: the room's, SENSOR_RANGE) is the length of every sensor
ray, the response curve the same."""
START_HEADINGS: tuple[str, ...]
"""The start heading of an episode (``start_heading=``): "fixed" (the default: the start
pose's) or "random" (uniform, the first draw of the episode's own (seed, index) stream,
replacing the start pose's heading; docs/model.md). ``actuator_noise=`` F in
[0, MAX_ACTUATOR_NOISE] (default 0): each forward step is 55 (1 + u) mm and each turn
theta (1 + v), u and v uniform in [-F, F) from the episode's own streams."""

class AemrsError(Exception):
    """Base of every error aemrs raises for bad input."""

class RoomError(AemrsError, ValueError):
    """A room file or room description is invalid."""

class GenomeError(AemrsError, ValueError):
    """A genome, population or action list is invalid."""

class ArgumentError(AemrsError, ValueError):
    """A rollout or evaluate argument is invalid: steps, threads, seed, pose, option name."""

@final
class Room:
    """A square room: four outer walls, inner wall segments and circular obstacles (mm)."""

    @staticmethod
    def load(path: str | PathLike[str]) -> Room:
        """Load and validate a room TOML file; raises ``RoomError`` naming file and field."""
    @staticmethod
    def from_toml(text: str, *, source: str = "<string>") -> Room:
        """Parse and validate room TOML text; ``source`` names it in errors."""
    @staticmethod
    def bundled(n: int, set: str | None = None) -> Room:
        """Bundled room n = 1..6 of the set ``set`` (default: DEFAULT_ROOM_SET)."""
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str:
        """Where the room came from: a file path, ``SET:N`` or the given source."""
    @property
    def size(self) -> float:
        """Side of the square room, mm."""
    @property
    def zones(self) -> int:
        """Zones per side (the map is zones x zones)."""
    @property
    def walls(self) -> npt.NDArray[np.float64]:
        """(W, 4): x0, y0, x1, y1 of every wall segment, the four outer walls first."""
    @property
    def obstacles(self) -> npt.NDArray[np.float64]:
        """(M, 3): x, y, radius of every circular obstacle."""
    @property
    def start(self) -> tuple[float, float, float]:
        """Start pose: x, y (mm), heading (rad, CCW from +x)."""
    @property
    def max_zones(self) -> int:
        """Z_max of the footprint rule: zones the body can reach (the default: max_zones_for())."""
    @property
    def centre_zones(self) -> int:
        """Zones that hold a collision-free centre position reachable from the start."""
    def max_zones_for(self, fitness: str = "centre", steps: int = 1000) -> int:
        """Z_max of an episode of ``steps`` steps under ``fitness`` (see FITNESS_RULES)."""
    def zone_map(self, fitness: str = "centre") -> npt.NDArray[np.int8]:
        """(zones, zones), row = y index from the bottom: -1 where ``fitness`` counts no visit."""
    def to_toml(self) -> str:
        """The room as TOML text (schema 1), loadable by ``from_toml``."""

@final
class Episode:
    """One rollout: what the robot sensed, did and covered."""

    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """(steps + 1, 3): x, y (mm), heading (rad) before each step and after the last."""
    @property
    def actions(self) -> npt.NDArray[np.int8]:
        """(steps,): 0 forward 55 mm, 1 left 30 deg, 2 right 30 deg, 3 turn 180 deg left."""
    @property
    def sensors(self) -> npt.NDArray[np.float64]:
        """(steps, 8): the readings in [0, 1] each action was chosen from."""
    @property
    def zone_map(self) -> npt.NDArray[np.int8]:
        """(zones, zones): -1 unreachable, 0 unvisited, 1 visited (under ``fitness_rule``)."""
    @property
    def first_visit(self) -> npt.NDArray[np.int32]:
        """(zones, zones): step after which a zone was first covered (0 = start), -1 never."""
    @property
    def visited(self) -> int:
        """Z_v, the number of visited zones."""
    @property
    def max_zones(self) -> int:
        """Z_max of the room under ``fitness_rule`` for this episode's length."""
    @property
    def fitness(self) -> float:
        """Z_v / Z_max."""
    @property
    def fitness_rule(self) -> str:
        """The rule the zones were counted by: "footprint" or "centre"."""
    @property
    def steps(self) -> int: ...

def sense(
    room: Room,
    pose: npt.ArrayLike,
    *,
    noise: bool = False,
    seed: int = 0,
    noise_model: str = "additive-all",
) -> npt.NDArray[np.float64]:
    """(8,) readings in [0, 1] at ``pose`` = (x, y, heading).

    The pose must be one the robot can take: its disc inside the room and overlapping no
    wall or obstacle by more than CONTACT_TOLERANCE (touching is allowed); else
    ``ArgumentError`` naming the pose.
    """

def rollout(
    genome: npt.ArrayLike,
    room: Room,
    *,
    steps: int = 1000,
    seed: int = 0,
    index: int = 0,
    noise: bool = True,
    noise_model: str = "additive-all",
    fitness: str = "centre",
    contacts: str = "stop",
    sensor_range: float | None = None,
    start_heading: str = "fixed",
    actuator_noise: float = 0.0,
) -> Episode:
    """One episode of the 8-5-2 network ``genome`` (57 numbers); noise stream (seed, index)."""

def rollout_actions(
    actions: npt.ArrayLike,
    room: Room,
    *,
    start: tuple[float, float, float] | None = None,
    fitness: str = "centre",
    contacts: str = "stop",
    sensor_range: float | None = None,
    start_heading: str = "fixed",
    actuator_noise: float = 0.0,
) -> Episode:
    """Replay a given action list (values 0..3), noise-free sensors.

    ``start`` (default: the room's) must leave the robot's disc inside the room and clear
    of every wall and obstacle by more than CONTACT_TOLERANCE, else ``ArgumentError``.
    """

def rollout_baseline(
    name: str,
    room: Room,
    *,
    steps: int = 1000,
    seed: int = 0,
    index: int = 0,
    noise: bool = True,
    noise_model: str = "additive-all",
    fitness: str = "centre",
    contacts: str = "stop",
    sensor_range: float | None = None,
    start_heading: str = "fixed",
    actuator_noise: float = 0.0,
) -> Episode:
    """One episode of a scripted baseline controller (see ``BASELINES``)."""

def evaluate(
    genomes: npt.ArrayLike,
    room: Room,
    *,
    steps: int = 1000,
    seed: int = 0,
    noise: bool = True,
    threads: int | None = None,
    noise_model: str = "additive-all",
    fitness: str = "centre",
    contacts: str = "stop",
    sensor_range: float | None = None,
    start_heading: str = "fixed",
    actuator_noise: float = 0.0,
) -> npt.NDArray[np.float64]:
    """(P,) fitness of a (P, 57) float64 population, in parallel with the GIL released.

    ``evaluate(G, room, seed=s)[i] == rollout(G[i], room, seed=s, index=i).fitness``
    bit for bit, whatever ``threads`` is (``None``: one per core; the calling thread is
    one of them). Ctrl-C stops a running call within about 50 ms plus one episode and
    raises ``KeyboardInterrupt``.
    """

@final
class BatchStep:
    """What ``Batch.reset`` and ``Batch.step`` return, one row per environment."""

    @property
    def observations(self) -> npt.NDArray[np.float32]:
        """(N, 8): the readings at each robot's pose."""
    @property
    def rewards(self) -> npt.NDArray[np.float64]:
        """(N,): the zones first counted in the step over Z_max."""
    @property
    def terminated(self) -> npt.NDArray[np.bool_]:
        """(N,): the episode has visited all Z_max zones."""
    @property
    def truncated(self) -> npt.NDArray[np.bool_]:
        """(N,): the episode has taken all its steps."""
    @property
    def new_zones(self) -> npt.NDArray[np.int64]:
        """(N,): the zones first counted in the step."""
    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """(N, 3): each robot's pose (NaN before its first reset)."""
    @property
    def visited(self) -> npt.NDArray[np.int64]:
        """(N,): the zones visited so far, Z_v."""

@final
class Evaluation:
    """An ``evaluate`` started on the pool's threads (``threads - 1``) while Python goes on.

    ``join()`` evaluates the rest with the calling thread too and returns each row's mean
    fitness over ``seeds`` (summed in order from 0, then divided: what adding one
    ``evaluate`` per seed into zeros gives, bit for bit); row ``r`` runs as individual
    ``first_index + r``. Evaluations started one after another run in that order.
    Dropped unjoined, it is cancelled.
    """

    def __new__(
        cls,
        genomes: npt.ArrayLike,
        room: Room,
        *,
        seeds: Sequence[int],
        first_index: int = 0,
        steps: int = 1000,
        noise: bool = True,
        threads: int | None = None,
        noise_model: str = "additive-all",
        fitness: str = "centre",
        contacts: str = "stop",
        sensor_range: float | None = None,
        start_heading: str = "fixed",
        actuator_noise: float = 0.0,
    ) -> Evaluation: ...
    def join(self) -> npt.NDArray[np.float64]:
        """(P,) the mean fitness of each row; once (Ctrl-C stops it as it stops ``evaluate``)."""

@final
class Batch:
    """N robots, each in its own episode, stepped together by one call (GIL released).

    Environment ``i`` runs in ``rooms[room_index[i]]`` under ``fitness`` (one rule name
    for all, or one per environment), episodes of ``steps`` steps. A reset of ``i`` with
    ``(i, seed, index)`` starts an episode on the simulator streams ``(seed, index)``, the
    same as ``rollout(..., seed=seed, index=index)``; its observation is the readings at the
    start pose. A step performs each action and returns the readings at the new pose; the
    reward is the zones first counted in the step over Z_max (the first step also counts
    the start pose's zones), so an episode's rewards add up to its fitness. An episode is
    truncated after ``steps`` steps and terminated once it has visited all Z_max zones;
    stepping it again needs a reset. ``threads``: ``None`` uses every core, else that many.
    """

    def __new__(
        cls,
        rooms: Sequence[Room],
        room_index: Sequence[int],
        *,
        steps: int = 1000,
        noise: bool = True,
        noise_model: str = "additive-all",
        fitness: str | Sequence[str] = "centre",
        threads: int | None = None,
    ) -> Batch: ...
    def __len__(self) -> int: ...
    @property
    def max_zones(self) -> npt.NDArray[np.int64]:
        """(N,): Z_max of each environment's episodes."""
    def reset(self, resets: Sequence[tuple[int, int, int]]) -> BatchStep:
        """(Re)start the episodes of ``(env, seed, index)``; the others are left alone."""
    def step(
        self, actions: npt.ArrayLike, resets: Sequence[tuple[int, int, int]] | None = None
    ) -> BatchStep:
        """One step of every environment, in one call.

        Environment ``i`` performs ``actions[i]`` (an integer 0..3), except those in
        ``resets``, which start a new episode instead (their action is ignored).

        ``actions`` must be 1-D with one whole number per environment (any integer or float
        dtype), each 0..3; every stepped environment must have a running episode. Else
        ``ArgumentError`` naming the first bad entry, and nothing changes.
        """
    def zone_map(self, env: int) -> npt.NDArray[np.int8]:
        """(zones, zones) map of environment ``env``'s episode: -1 unreachable, 0, 1 visited."""
    def first_visit(self, env: int) -> npt.NDArray[np.int32]:
        """(zones, zones): step after which a zone was first covered (0 = start), -1 never."""
