"""The model options of a run (docs/model.md, "Model options"), each declared once.

:class:`ModelOptions` is a base of ``TrainConfig``: each field is a run setting
(``evolve/schema.py``), so a ``train`` and ``sweep`` option, a sweep grid key and a
``config.json`` key, and an episode keyword of the core (``aemrs.sim.model.MODEL_OPTIONS``).
Each changes one thing from the default model, which every default here is.
"""

from __future__ import annotations

from dataclasses import dataclass

from aemrs import _core
from aemrs.evolve.schema import declare
from aemrs.sim.model import (
    CONTACTS,
    DEFAULT_CONTACTS,
    DEFAULT_START_HEADING,
    MODEL_HELP,
    START_HEADINGS,
)

__all__ = ["ModelOptions"]


@dataclass(frozen=True, kw_only=True)
class ModelOptions:
    """The model options, in training and in the test (``TrainConfig``'s first fields)."""

    contacts: str = declare(DEFAULT_CONTACTS, flag="--contacts", kind="choice",
                            choices=CONTACTS, help=MODEL_HELP["contacts"])  # fmt: skip
    """What a blocked forward move does (``CONTACTS``), in training and in the test."""
    sensor_range: float = declare(_core.SENSOR_RANGE, flag="--sensor-range", kind="float", low=0,
                                  low_open=True, high=_core.MAX_SENSOR_RANGE,
                                  help=MODEL_HELP["sensor_range"])  # fmt: skip
    """The length of every sensor ray, mm, in training and in the test."""
    start_heading: str = declare(DEFAULT_START_HEADING, flag="--start-heading", kind="choice",
                                 choices=START_HEADINGS,
                                 help=MODEL_HELP["start_heading"])  # fmt: skip
    """The start heading of every episode (``START_HEADINGS``), in training and in the test."""
    actuator_noise: float = declare(0.0, flag="--actuator-noise", kind="float", low=0,
                                    high=_core.MAX_ACTUATOR_NOISE,
                                    help=MODEL_HELP["actuator_noise"])  # fmt: skip
    """The relative error of each step and turn, in training and in the test."""
