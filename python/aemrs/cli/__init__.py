"""Layer 8, the ``aemrs`` command line (click): one module per command group.

``aemrs.cli.main`` holds the group and the script's entry point; the group, ``main`` and
every command are handed on here, as the one ``aemrs/cli.py`` had them, so ``aemrs.cli:main``
and ``from aemrs.cli import cli, train_command`` keep working.
"""

from aemrs.cli.compare import compare_command
from aemrs.cli.ensemble import ensemble_command
from aemrs.cli.errors import INTERRUPTED, UserError, user_error
from aemrs.cli.experiments import reproduce_command, results_command, sweep_command
from aemrs.cli.main import cli, main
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
