"""The CLI as a user runs it, for the tests: click's runner, the checks of a success and of a
user error, and the small training settings the tests share (one definition each)."""

from click.testing import CliRunner, Result

from aemrs.cli import cli

SMALL_GA = {"population": 24, "elites": 2, "partners": 5}
"""A small GA (2 elites x 5 partners + 14 random), as ``build_config(ga=...)`` takes it."""
TINY_GA = {"population": 12, "elites": 2, "partners": 3}
"""The smallest GA the tests train with (2 elites x 3 partners + 4 random)."""


def options(**settings: object) -> list[str]:
    """``options(test_trials=2)`` -> ``["--test-trials", "2"]``: settings as CLI options."""
    return [x for k, v in settings.items() for x in (f"--{k.replace('_', '-')}", str(v))]


TINY = options(**TINY_GA, generations=2, steps=60, test_trials=2)
"""A tiny run per case and seed (sweeps, reproduce): 2 generations of 60-step episodes."""
TINY_CASE2 = options(**TINY_GA, generations=6, steps=60, test_trials=2)
"""The ``aemrs train --case 2`` options of a sweep's case-2 run with TINY (which trains case 2
for 3 x --generations, case 1's budget)."""


def invoke(*args: object) -> Result:
    """Run ``aemrs ARGS`` in-process (exceptions are not swallowed)."""
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def ok(*args: object) -> Result:
    """Run ``aemrs ARGS``, which must succeed (exit 0)."""
    result = invoke(*args)
    assert result.exit_code == 0, result.output
    return result


def fails(*args: object, message: str) -> Result:
    """A user error: exit 2, stderr one ``Error:`` line naming the problem, no traceback."""
    result = invoke(*args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = result.stderr.splitlines()
    assert len(errors) == 1 and errors[0].startswith("Error: "), result.stderr
    assert message in errors[0], errors[0]
    return result
