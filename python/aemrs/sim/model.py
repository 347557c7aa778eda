"""The simulated model's named choices: fitness readings and sensor noise models.

The core's names (``FITNESS_RULES``, ``NOISE_MODELS``) and the defaults of a run
(``DEFAULT_FITNESS``, ``DEFAULT_NOISE_MODEL``); a config's episode settings as keyword
arguments (``episode_kwargs``).
"""

from __future__ import annotations

from typing import Any

from aemrs import _core

__all__ = [
    "DEFAULT_FITNESS",
    "DEFAULT_NOISE_MODEL",
    "EPISODE_SETTINGS",
    "FITNESS_RULES",
    "NOISE_MODELS",
    "episode_kwargs",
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

EPISODE_SETTINGS: tuple[str, ...] = ("steps", "noise", "noise_model", "fitness")
"""A run config's fields that shape each episode, by ``aemrs.evaluate``'s keyword names."""


def episode_kwargs(config: object) -> dict[str, Any]:
    """``config``'s episode settings (``EPISODE_SETTINGS``) as ``evaluate`` keyword arguments."""
    return {name: getattr(config, name) for name in EPISODE_SETTINGS}
