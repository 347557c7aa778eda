"""Layer 8, the ``aemrs`` command line (click): one module per command group.

``aemrs.cli.main`` holds the group and the script's entry point; ``cli`` and ``main`` are
handed on here, so ``aemrs.cli:main`` (the script) and ``from aemrs.cli import cli`` work.
"""

from aemrs.cli.main import cli, main

__all__ = ["cli", "main"]
