"""The one mapping of errors to what the user sees: ``Error: ...`` (exit 2), Ctrl-C (130).

Every user error is one line on stderr. Click's own usage errors (an unknown option, a value
out of an option's range, a missing argument) print a usage block and a help hint in click;
here they become one ``Error: ... (see 'aemrs CMD --help')`` line too. (Messages name
the options as typed: the settings schema, ``aemrs.evolve.schema``, maps a configuration
field to its option.)
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import click

from aemrs import _core
from aemrs.sim.errors import one_line

__all__ = [
    "INTERRUPTED",
    "Group",
    "UserError",
    "usage_line",
    "user_error",
    "user_errors",
]


class UserError(click.ClickException):
    """A user error shown as one ``Error: ...`` line, exit status 2."""

    exit_code = 2


def user_error(exc: BaseException) -> UserError:
    """Build the one-line user error for an ``AemrsError`` or ``OSError``."""
    return UserError(one_line(exc) or type(exc).__name__)


def usage_line(exc: click.UsageError) -> UserError:
    """Click's usage error as one line, the help hint once at its end."""
    message = one_line(click.ClickException(exc.format_message()))
    ctx = exc.ctx
    if ctx is not None and ctx.command.get_help_option(ctx) is not None:
        message += f" (see '{ctx.command_path} --help')"
    return UserError(message)


INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT), in every command and phase."""


def _one_line_usage(exc: click.UsageError) -> click.ClickException:
    if isinstance(exc, click.exceptions.NoArgsIsHelpError):  # bare `aemrs`: the help itself
        return exc
    return usage_line(exc)


class Group(click.Group):
    """A click group whose commands show every user error as one ``Error: ...`` line (exit 2).

    aemrs' input errors and unreadable files as well as click's usage errors; Ctrl-C exits 130.
    """

    def make_context(
        self,
        info_name: str | None,
        args: list[str],
        parent: click.Context | None = None,
        **extra: Any,
    ) -> click.Context:
        """Parse the group's own options; a usage error is one line (see the class)."""
        try:
            return super().make_context(info_name, args, parent=parent, **extra)
        except click.UsageError as exc:
            raise _one_line_usage(exc) from None

    def invoke(self, ctx: click.Context) -> Any:
        """Invoke the command, mapping its errors (see the class)."""
        try:
            return super().invoke(ctx)
        except BrokenPipeError:  # `aemrs ... | head`: click exits quietly (status 1)
            raise
        except click.UsageError as exc:
            raise _one_line_usage(exc) from None
        except (_core.AemrsError, OSError) as exc:
            raise user_error(exc) from None
        except KeyboardInterrupt:  # a phase without its own message (click would exit 1)
            click.echo("\nInterrupted.", err=True)
            raise click.exceptions.Exit(INTERRUPTED) from None


@contextlib.contextmanager
def user_errors(what: str) -> Iterator[None]:
    """Turn aemrs' input errors and unreadable files into the one-line ``Error:`` (exit 2).

    The mapping of every other command (:func:`user_error`), also when a command runs alone.
    """
    try:
        yield
    except _core.AemrsError as exc:
        raise user_error(exc) from None
    except OSError as exc:
        if exc.filename is None:
            exc.filename = what
        raise user_error(exc) from None
