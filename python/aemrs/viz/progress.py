"""Progress of a training run on stderr (an ``aemrs.callbacks.TrainCallback``).

On a terminal a tqdm bar redraws one line (generation, rate and time left from tqdm; room,
best and mean fitness beside it). Anywhere else (a log file, a pipe, a test runner) tqdm is
off and a few plain lines are written instead: one when a schedule stage (room) starts,
one at most every ``interval`` seconds (60) while it runs, and one when the run ends, so a
log holds a handful of lines per run however many generations it has.

:class:`SweepProgress` is the one bar of a sweep across its runs (done / total, rate and
time left), with the same plain-lines fallback off a terminal.
"""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING, Any, TextIO

from aemrs.evolve.callbacks import GenerationRecord

if TYPE_CHECKING:  # tqdm is imported when a bar is drawn: `aemrs rooms list` starts faster
    from tqdm import tqdm

__all__ = ["ProgressBar", "SweepProgress", "duration"]


def duration(seconds: float) -> str:
    """A time span in words: ``1 h 02 min 03 s``, ``4 min 05 s``, ``6.0 s`` (also in docs)."""
    s = max(0, round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    if h:
        return f"{h} h {m:02d} min {s:02d} s"
    return f"{m} min {s:02d} s" if m else f"{max(0.0, seconds):.1f} s"


class ProgressBar:
    """Generation, room, best / mean fitness, rate and time left, on ``stream``.

    Args:
        stream: where to write (default ``sys.stderr``).
        prefix: text before the bar (e.g. ``"case1 seed 3"``).
        width: unused (kept for compatibility; tqdm fits the bar to the terminal).
        interval: off a terminal, the least time between two progress lines, seconds.
        tty: draw the tqdm bar (default: whether ``stream`` is a terminal).

    """

    def __init__(
        self,
        stream: TextIO | None = None,
        *,
        prefix: str = "",
        width: int | None = None,
        interval: float = 60.0,
        tty: bool | None = None,
    ):
        self.stream = stream if stream is not None else sys.stderr
        self.prefix = prefix
        self.interval = interval
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)()) if tty is None else tty
        self.total = 0
        self.first = 0
        self.t0 = 0.0
        self._bar: tqdm | None = None
        self._last_line = 0.0
        self._last: GenerationRecord | None = None

    # -- the callback interface

    def on_start(self, config: Any, *, resumed_from: int) -> None:
        """Remember the run's length, start the clock (and the bar on a terminal)."""
        self.total = int(config.generations)
        self.first = resumed_from
        self.t0 = self._last_line = time.perf_counter()
        if self.tty:
            from tqdm import tqdm  # only when a bar is drawn: `aemrs rooms list` starts faster

            self._bar = tqdm(
                total=self.total,
                initial=resumed_from,
                desc=self.prefix or None,
                unit="gen",
                file=self.stream,
                dynamic_ncols=True,
                leave=True,
            )
        elif resumed_from:
            self._line(f"resuming at generation {resumed_from}/{self.total}")

    def on_room(self, stage: int, room: Any, room_label: str, first_generation: int) -> None:
        """A schedule stage starts: shown on the bar, or one line off a terminal."""
        if self._bar is not None:
            self._bar.set_postfix_str(room_label, refresh=False)
        else:
            self._line(f"gen {first_generation + 1}/{self.total}: training in {room_label}")

    def on_generation(self, record: GenerationRecord) -> None:
        """Advance the bar, or write a line if ``interval`` has passed (off a terminal)."""
        self._last = record
        if self._bar is not None:
            self._bar.set_postfix_str(
                f"{record.room_label} best {record.best:.3f} mean {record.mean:.3f}",
                refresh=False,
            )
            self._bar.update(1)
            return
        now = time.perf_counter()
        done = record.generation + 1
        if done < self.total and now - self._last_line >= self.interval:
            self._line(self._status(record))

    def on_finish(self, result: Any) -> None:
        """Close the bar, or write the last generation's line (off a terminal)."""
        if self._bar is not None:
            self.close()
        elif self._last is not None:
            self._line(self._status(self._last, final=True))
            self._last = None

    def close(self) -> None:
        """End the bar's line (e.g. after Ctrl-C); safe to call more than once."""
        if self._bar is not None:
            bar, self._bar = self._bar, None
            bar.close()

    # -- plain lines

    def _status(self, record: GenerationRecord, *, final: bool = False) -> str:
        done = record.generation + 1
        elapsed = time.perf_counter() - self.t0
        rate = (done - self.first) / elapsed if elapsed > 0 else 0.0
        left = (self.total - done) / rate if rate > 0 else 0.0
        when = f"done in {duration(elapsed)}" if final else f"{duration(left)} left"
        return (
            f"gen {done}/{self.total} {record.room_label} best {record.best:.3f} "
            f"mean {record.mean:.3f}, {rate:.2f} gen/s, {when}"
        )

    def _line(self, text: str) -> None:
        self._last_line = time.perf_counter()
        prefix = f"{self.prefix}: " if self.prefix else ""
        self.stream.write(prefix + text + "\n")
        self.stream.flush()


class SweepProgress:
    """Runs done / total of a sweep, with tqdm's rate and time left, on ``stream``.

    Finished runs found at the start count as done (the bar starts there). Off a terminal
    one line when the sweep starts, one at most every ``interval`` seconds as runs finish,
    and one at the end.
    """

    def __init__(
        self, stream: TextIO | None = None, *, interval: float = 60.0, tty: bool | None = None
    ):
        self.stream = stream if stream is not None else sys.stderr
        self.interval = interval
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)()) if tty is None else tty
        self.total = self.done = self.first = 0
        self.t0 = self._last_line = 0.0
        self._bar: tqdm | None = None

    def start(self, *, total: int, done: int) -> None:
        """The sweep has ``total`` runs, ``done`` of them finished before."""
        self.total, self.done, self.first = total, done, done
        self.t0 = self._last_line = time.perf_counter()
        if self.tty:
            from tqdm import tqdm  # only when a bar is drawn: `aemrs rooms list` starts faster

            self._bar = tqdm(
                total=total, initial=done, desc="sweep", unit="run", file=self.stream,
                dynamic_ncols=True, leave=True,
            )  # fmt: skip
        else:
            self._line(f"{done}/{total} runs done, {total - done} to run")

    def advance(self, key: str) -> None:
        """Run ``key`` has finished."""
        self.done += 1
        if self._bar is not None:
            self._bar.set_postfix_str(key, refresh=False)
            self._bar.update(1)
            return
        now = time.perf_counter()
        if self.done == self.total or now - self._last_line >= self.interval:
            elapsed = now - self.t0
            rate = (self.done - self.first) / elapsed if elapsed > 0 else 0.0
            left = (self.total - self.done) / rate if rate > 0 else 0.0
            when = (
                f"done in {duration(elapsed)}"
                if self.done == self.total
                else (f"{duration(left)} left")
            )
            self._line(f"{self.done}/{self.total} runs done (last: {key}), {when}")

    def close(self) -> None:
        """End the bar's line; safe to call more than once."""
        if self._bar is not None:
            bar, self._bar = self._bar, None
            bar.close()

    def _line(self, text: str) -> None:
        self._last_line = time.perf_counter()
        self.stream.write(f"sweep: {text}\n")
        self.stream.flush()
