"""The simulated model's named choices: fitness readings, sensor noise models, the model options.

The core's names (``FITNESS_RULES``, ``NOISE_MODELS``, ``CONTACTS``) and the defaults of a run
(``DEFAULT_FITNESS``, ``DEFAULT_NOISE_MODEL``, ``DEFAULT_CONTACTS``); a config's episode
settings as keyword arguments (``episode_kwargs``).
"""

from __future__ import annotations

from typing import Any

from aemrs import _core

__all__ = [
    "CONTACTS",
    "DEFAULT_CONTACTS",
    "DEFAULT_FITNESS",
    "DEFAULT_NOISE_MODEL",
    "DEFAULT_START_HEADING",
    "EPISODE_SETTINGS",
    "FITNESS_RULES",
    "MODEL_DEFAULTS",
    "MODEL_HELP",
    "MODEL_OPTIONS",
    "NOISE_MODELS",
    "START_HEADINGS",
    "episode_kwargs",
    "model_kwargs",
]

DEFAULT_FITNESS: str = _core.DEFAULT_FITNESS
"""The fitness reading of a run unless told otherwise, ``centre``: the one the fidelity study
(docs/fidelity.md) finds closer to the paper's Table 1. Set once, in the core: the core's
functions (``evaluate``, ``rollout``, ``Batch``, ...) default to it too."""
DEFAULT_NOISE_MODEL: str = _core.DEFAULT_NOISE_MODEL
"""The sensor noise model of a run unless told otherwise, ``additive-all``: the one the
fidelity study finds closer to the paper's Table 1. Set once, in the core, as above."""
FITNESS_RULES: tuple[str, ...] = _core.FITNESS_RULES
"""``footprint``: zones the swept body overlaps, Z_max = zones the body can reach;
``centre``: the centre's zone after each step, Z_max = min(steps + 1, reachable centre zones)."""
NOISE_MODELS: tuple[str, ...] = _core.NOISE_MODELS
"""``multiplicative``: v * (1 + u) and ``additive``: v + u on the non-zero readings;
``additive-all``: v + u on every reading, zero included; u ~ U[-0.05, 0.05)."""

CONTACTS: tuple[str, ...] = _core.CONTACTS
"""What a blocked forward move does: ``stop`` at the contact, or ``slide`` along the contact
tangent for the rest of its length (docs/model.md)."""
DEFAULT_CONTACTS: str = CONTACTS[0]
"""``stop``, the core's default (listed first): the model of every run before the option."""
START_HEADINGS: tuple[str, ...] = _core.START_HEADINGS
"""The start heading of an episode: ``fixed`` (the start pose's) or ``random`` (uniform, drawn
from the episode's own keyed stream)."""
DEFAULT_START_HEADING: str = START_HEADINGS[0]
"""``fixed``, the core's default (listed first)."""

MODEL_DEFAULTS: dict[str, Any] = {
    "contacts": DEFAULT_CONTACTS,
    "sensor_range": _core.SENSOR_RANGE,
    "start_heading": DEFAULT_START_HEADING,
    "actuator_noise": 0.0,
}
"""The model options (docs/model.md, "Model options") and their defaults, the model of a run
that gives none: each option changes one thing from it. A run config's fields and the core's
keywords (``evaluate``, ``rollout``, ...) by these names."""
MODEL_OPTIONS: tuple[str, ...] = tuple(MODEL_DEFAULTS)
"""The model options' names."""
MODEL_HELP: dict[str, str] = {
    "contacts": (
        "What a blocked forward move does: stop = it stops at the contact; slide = it goes on "
        "along the contact tangent for the rest of its 55 mm."
    ),
    "sensor_range": (
        "Length of every sensor ray, mm; the response curve is the same (docs/model.md: beyond "
        "about 64 mm a clean reading quantises to 0)."
    ),
    "start_heading": (
        "The heading each episode starts with: fixed = the start pose's; random = uniform, drawn "
        "per episode (seed, index)."
    ),
    "actuator_noise": (
        "Actuator noise F: each forward step is 55 mm x (1 + u) and each turn its angle x (1 + v), "
        "u and v uniform in [-F, F), drawn per episode (seed, index)."
    ),
}
"""Each model option's help, as ``aemrs train --help`` shows it."""

EPISODE_SETTINGS: tuple[str, ...] = ("steps", "noise", "noise_model", "fitness", *MODEL_OPTIONS)
"""A run config's fields that shape each episode, by ``aemrs.evaluate``'s keyword names."""


def episode_kwargs(config: object) -> dict[str, Any]:
    """``config``'s episode settings (``EPISODE_SETTINGS``) as ``evaluate`` keyword arguments."""
    return {name: getattr(config, name) for name in EPISODE_SETTINGS}


def model_kwargs(config: object) -> dict[str, Any]:
    """``config``'s model options (``MODEL_OPTIONS``) as ``evaluate`` keyword arguments."""
    return {name: getattr(config, name) for name in MODEL_OPTIONS}
