"""The one mapping of errors to what the user sees: ``Error: ...`` (exit 2), Ctrl-C (130).

Every user error is one line on stderr. Click's own usage errors (an unknown option, a value
out of an option's range, a missing argument) print a usage block and a help hint in click;
here they become one ``Error: ... (see 'aemrs CMD --help')`` line too. Messages of the
configuration name its fields (``test_trials: ...``); around the code that builds a run's
settings from options, :func:`options_named` rewrites them to the options typed
(``--test-trials: ...``), through the one map :func:`option_of`.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator
from typing import Any

import click

from aemrs import _core
from aemrs.sim.errors import one_line

__all__ = [
    "INTERRUPTED",
    "Group",
    "UserError",
    "option_of",
    "options_named",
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


_OPTION_OF_FIELD = {"room_set": "--set", "schedule generations": "--generations"}
"""Settings whose option is not ``--`` + the field's name with ``-`` for ``_``."""

_FIELD = re.compile(r"^(schedule generations(?=: )|schedule(?= entry )|[a-z][a-z_]*[a-z](?=: ))")


def option_of(field: str) -> str:
    """The command-line option of a run setting: ``test_trials`` -> ``--test-trials``.

    The one place a configuration field is mapped to the option that sets it.
    """
    return _OPTION_OF_FIELD.get(field, "--" + field.replace("_", "-"))


@contextlib.contextmanager
def options_named(fields: tuple[str, ...] | frozenset[str] | None = None) -> Iterator[None]:
    """Rewrite a configuration error's field (``test_trials: ...``) to its option.

    Wrap only the code that builds settings from options given on the command line (a
    field named in a run folder's or a spec file's error is not an option). ``fields``:
    the settings the command takes as options (default: any field).
    """
    try:
        yield
    except _core.AemrsError as exc:
        text = one_line(exc)
        match = _FIELD.match(text)
        if match is None or (fields is not None and match.group(1) not in fields):
            raise user_error(exc) from None
        start, end = match.span(1)
        raise UserError(text[:start] + option_of(match.group(1)) + text[end:]) from None
