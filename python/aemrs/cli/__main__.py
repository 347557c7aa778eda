"""``python -m aemrs.cli``: the ``aemrs`` command."""

from aemrs.cli.main import main

main()
