"""Layer 8, the ``aemrs`` command line (click): one module per command group.

``aemrs.cli.main`` holds the group and the script's entry point; the group, ``main`` and
every command are handed on here, as the one ``aemrs/cli.py`` had them, so ``aemrs.cli:main``
and ``from aemrs.cli import cli, train_command`` keep working. A command is imported when it
is first asked for (through the group), so importing a command's module loads no other
command's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from aemrs.cli.errors import INTERRUPTED, UserError, user_error
from aemrs.cli.main import cli, main  # `main` the function, not the module (as before)

if TYPE_CHECKING:
    from aemrs.cli.compare import compare_command
    from aemrs.cli.ensemble import ensemble_command
    from aemrs.cli.experiments import reproduce_command, results_command, sweep_command
    from aemrs.cli.rooms import rooms_group
    from aemrs.cli.study import ceiling_command, study_command
    from aemrs.cli.training import eval_command, train_command
    from aemrs.cli.viz import figures, replay

__all__ = [
    "INTERRUPTED",
    "UserError",
    "ceiling_command",
    "cli",
    "compare_command",
    "ensemble_command",
    "eval_command",
    "figures",
    "main",
    "replay",
    "reproduce_command",
    "results_command",
    "rooms_group",
    "study_command",
    "sweep_command",
    "train_command",
    "user_error",
]

_COMMANDS = {
    "train_command": "train",
    "eval_command": "eval",
    "rooms_group": "rooms",
    "reproduce_command": "reproduce",
    "sweep_command": "sweep",
    "results_command": "results",
    "study_command": "study",
    "ceiling_command": "ceiling",
    "ensemble_command": "ensemble",
    "replay": "replay",
    "figures": "figures",
    "compare_command": "compare",
}
"""A command handed on here -> its name in the group (``aemrs.cli.main.COMMANDS``)."""


def __getattr__(name: str) -> Any:
    """A command handed on, as the group loads it, imported when first asked for."""
    if name not in _COMMANDS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    command = cli.commands[_COMMANDS[name]]
    globals()[name] = command
    return command
