"""One declaration per run setting: its option, help, type, bounds, and whether a sweep varies it.

A :class:`Setting` is declared once, as the ``metadata`` of its ``GAConfig`` / ``TrainConfig``
field (:func:`declare`; the field's default is the setting's) or, for the settings that only
shape a config (``--room``, ``--generations``, ``--set``), in ``evolve/options.py``. From the
settings come the command line's options (``cli/options.py``), a sweep's grid keys and
``sweep.toml`` keys (the option's name: ``set``, ``mutation-rate``), the checks (their
messages name the option as the user typed it, :func:`as_typed`) and the command line that
reproduces a run (:func:`command_line`).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from aemrs.sim.errors import ConfigError, check_choice, check_int

__all__ = [
    "KINDS",
    "Setting",
    "as_typed",
    "command_line",
    "declare",
    "field_settings",
    "known_fields",
]

KINDS = ("int", "float", "choice", "bool", "text", "seed")
"""What a setting's value is: ``text`` is parsed further by the config (rooms, schedules)."""

_KEY = "aemrs.setting"


@dataclass(frozen=True, kw_only=True)
class Setting:
    """A run setting: what the command line, a sweep and config.json call it, and its checks.

    ``name`` is the keyword of ``build_config`` (a ``GAConfig`` / ``TrainConfig`` field's
    name, or ``room``, ``generations``, ``room_set``); ``flag`` the option (``None``: the
    API only); ``target`` where ``build_config`` takes it (``ga``: a GAConfig field,
    ``field``: a TrainConfig field, ``build``: an argument that shapes the config; ``cma``:
    a ``CmaConfig`` field, which ``build_config`` never takes);
    ``default`` the value when not given (``None``: worked out, the help says how).
    """

    name: str = ""
    flag: str | None
    help: str = ""
    kind: str
    default: Any = None
    choices: tuple[Any, ...] = ()
    low: float | None = None
    high: float | None = None
    sweep: bool = True
    target: str = "field"
    secondary: str | None = None
    """The flag that sets a ``bool`` to false (``--no-noise``)."""
    low_open: bool = False
    """``low`` itself is refused (a ``float`` above it: CMA-ES's ``sigma0``)."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"setting {self.name}: kind {self.kind!r} not in {KINDS}")

    @property
    def key(self) -> str:
        """The grid and ``sweep.toml`` key: the option's name without ``--``."""
        return (self.flag or self.name).removeprefix("--")

    def check(self, value: Any, where: str | None = None) -> None:
        """Raise ConfigError naming ``where`` (default: the field's name) unless ``value`` fits."""
        where = where or self.name
        if self.kind == "int":
            top = None if self.high is None else int(self.high)
            check_int(where, value, int(self.low if self.low is not None else -(2**63)), top)
        elif self.kind == "float":
            lo = -math.inf if self.low is None else self.low
            hi = math.inf if self.high is None else self.high
            ok = not isinstance(value, bool) and isinstance(value, (int, float))
            above = (lambda v: v > lo) if self.low_open else (lambda v: v >= lo)
            if not ok or not math.isfinite(value) or not above(value) or value > hi:
                raise ConfigError(f"{where}: expected {self._numbers(lo, hi)}, got {value!r}")
        elif self.kind == "choice":
            check_choice(where, value, self.choices)
        elif self.kind == "bool" and not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")

    def _numbers(self, lo: float, hi: float) -> str:
        """The numbers a ``float`` setting takes, in words."""
        if not self.low_open:
            return f"a number in [{lo:g}, {hi:g}]"
        if math.isinf(hi):
            return "a positive number" if lo == 0 else f"a number above {lo:g}"
        return f"a number in ({lo:g}, {hi:g}]"


def declare(default: Any = dataclasses.MISSING, **setting: Any) -> Any:
    """A dataclass field whose ``metadata`` carries its :class:`Setting` (default: the field's)."""
    factory = callable(default) and not isinstance(default, type)
    plain = None if default is dataclasses.MISSING or factory else default
    meta = {_KEY: Setting(default=plain, **setting)}
    if factory:
        return dataclasses.field(default_factory=default, metadata=meta)
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def field_settings(cls: type, target: str) -> tuple[Setting, ...]:
    """The settings declared on ``cls``'s fields, named and with their defaults."""
    out = []
    for f in dataclasses.fields(cls):
        s = f.metadata.get(_KEY)
        if s is None:
            continue
        default = f.default if f.default is not dataclasses.MISSING else s.default
        where = target if s.target == "field" else s.target  # a field that shapes the config
        out.append(dataclasses.replace(s, name=f.name, target=where, default=default))
    return tuple(out)


def as_typed(exc: ConfigError, settings: Iterable[Setting]) -> ConfigError:
    """``exc``, its leading field name (``test_trials: ...``) as the option (``--test-trials``)."""
    text = str(exc)
    for s in settings:
        if s.flag and re.match(rf"{re.escape(s.name)}\b:", text):
            return ConfigError(s.flag + text[len(s.name) :])
    return exc


def command_line(
    settings: Iterable[Setting],
    values: Mapping[str, Any],
    defaults: Mapping[str, Any] | None = None,
) -> str:
    """The options that give ``values`` (name -> value) wherever they differ from the default.

    In the order of ``settings``. ``defaults`` (name -> value) are the command's own where
    they are not the setting's (``aemrs ceiling --episodes`` 72000; ``None``: always
    written). A ``bool`` is its flag or its ``secondary``; a value with a space or a comma
    list is written as it is (room specs and schedules hold neither).
    """
    own = defaults or {}
    parts = []
    for s in settings:
        default = own.get(s.name, s.default)
        if s.name not in values or s.flag is None or values[s.name] == default:
            continue
        value = values[s.name]
        if s.kind == "bool":
            parts.append(s.flag if value else str(s.secondary))
        else:
            text = ",".join(map(str, value)) if isinstance(value, (list, tuple)) else str(value)
            parts.append(f"{s.flag} {text}")
    return " ".join(parts)


def known_fields(data: object, names: Iterable[str], what: str) -> dict[str, Any]:
    """``data`` (a config.json object) as a dict, if every key is one of ``names``.

    Else a ConfigError naming ``what`` (``config``, ``ga``, ``cma config``): not an object,
    or its first unknown field.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(f"{what}: expected a JSON object")
    d = dict(data)
    unknown = sorted(set(d) - set(names))
    if unknown:
        raise ConfigError(f"{what}: unknown field {unknown[0]!r}")
    return d
