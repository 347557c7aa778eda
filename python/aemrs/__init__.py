"""aemrs: evolve neural Khepera controllers that explore rooms (Navarro et al.).

The simulator is compiled Rust (``aemrs._core``, private); this package re-exports its
small typed API and adds the genetic algorithm, experiments, recordings and the CLI.
"""

from aemrs._core import (
    BASELINES,
    CONTACT_TOLERANCE,
    DEFAULT_FITNESS,
    DEFAULT_NOISE_MODEL,
    DEFAULT_ROOM_SET,
    FITNESS_RULES,
    GENOME_SIZE,
    NOISE_MODELS,
    ROBOT_RADIUS,
    ROOM_SETS,
    SENSOR_LAYOUT,
    SENSOR_RANGE,
    SENSOR_SPREAD,
    AemrsError,
    ArgumentError,
    Batch,
    Episode,
    GenomeError,
    Room,
    RoomError,
    __version__,
    evaluate,
    rollout,
    rollout_actions,
    rollout_baseline,
    sense,
)
from aemrs.evolve.config import GAConfig, Stage, TrainConfig, parse_schedule, preset
from aemrs.runs import load_genome
from aemrs.scoring.trials import RoomTest, test_genome
from aemrs.sim.errors import ConfigError
from aemrs.sim.generate import DESIGNS, GeneratedRoom, generate_room
from aemrs.training.loop import TrainInterrupted, TrainResult, train

__all__ = [
    "BASELINES",
    "CONTACT_TOLERANCE",
    "DEFAULT_FITNESS",
    "DEFAULT_NOISE_MODEL",
    "DEFAULT_ROOM_SET",
    "DESIGNS",
    "FITNESS_RULES",
    "GENOME_SIZE",
    "NOISE_MODELS",
    "ROBOT_RADIUS",
    "ROOM_SETS",
    "SENSOR_LAYOUT",
    "SENSOR_RANGE",
    "SENSOR_SPREAD",
    "AemrsError",
    "ArgumentError",
    "Batch",
    "ConfigError",
    "Episode",
    "GAConfig",
    "GeneratedRoom",
    "GenomeError",
    "Room",
    "RoomError",
    "RoomTest",
    "Stage",
    "TrainConfig",
    "TrainInterrupted",
    "TrainResult",
    "__version__",
    "evaluate",
    "generate_room",
    "load_genome",
    "parse_schedule",
    "preset",
    "rollout",
    "rollout_actions",
    "rollout_baseline",
    "sense",
    "test_genome",
    "train",
]
