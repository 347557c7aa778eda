"""The CLI as a user runs it, for the tests: click's runner, and the check of a user error."""

from click.testing import CliRunner, Result

from aemrs.cli import cli


def invoke(*args: object) -> Result:
    """Run ``aemrs ARGS`` in-process (exceptions are not swallowed)."""
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def fails(*args: object, message: str) -> Result:
    """A user error: exit 2, one ``Error:`` line naming the problem, no traceback."""
    result = invoke(*args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = [ln for ln in result.stderr.splitlines() if ln.startswith("Error:")]
    assert len(errors) == 1, result.stderr
    assert message in errors[0], errors[0]
    return result
