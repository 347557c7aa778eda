"""A progress bar on stderr for training runs (an ``aemrs.callbacks.TrainCallback``).

On a terminal the bar redraws one line; otherwise (logs, pipes) it prints a plain line
about every 5% of the run and at each room change, so logs stay short.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

from aemrs.callbacks import GenerationRecord

__all__ = ["ProgressBar"]


def _duration(seconds: float) -> str:
    seconds = max(0, round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class ProgressBar:
    """Generation, room, best / mean fitness, rate and time left, on ``stream``.

    Args:
        stream: where to write (default ``sys.stderr``).
        prefix: text before the bar (e.g. ``"case1 seed 3"``).
        width: bar width in characters.

    """

    def __init__(self, stream: TextIO | None = None, *, prefix: str = "", width: int = 24):
        self.stream = stream if stream is not None else sys.stderr
        self.prefix = f"{prefix} " if prefix else ""
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.total = 0
        self.first = 0
        self.t0 = 0.0
        self._drawn = False
        self._room = ""
        self._last_label = ""

    def on_start(self, config: Any, *, resumed_from: int) -> None:
        """Remember the run's length and start the clock."""
        self.total = int(config.generations)
        self.first = resumed_from
        self.t0 = time.perf_counter()
        if resumed_from:
            self._line(f"{self.prefix}resuming at generation {resumed_from}/{self.total}")

    def on_room(self, stage: int, room: Any, room_label: str, first_generation: int) -> None:
        """Note the room change (shown on the bar)."""
        self._room = room_label

    def on_generation(self, record: GenerationRecord) -> None:
        """Redraw the bar (terminal) or print a line now and then (pipes)."""
        done = record.generation + 1
        elapsed = time.perf_counter() - self.t0
        rate = (done - self.first) / elapsed if elapsed > 0 else 0.0
        left = (self.total - done) / rate if rate > 0 else 0.0
        filled = int(self.width * done / max(1, self.total))
        bar = "#" * filled + "-" * (self.width - filled)
        text = (
            f"{self.prefix}[{bar}] gen {done}/{self.total} {record.room_label} "
            f"best {record.best:.3f} mean {record.mean:.3f} "
            f"{rate:.2f} gen/s ETA {_duration(left)}"
        )
        if self.tty:
            self.stream.write("\r\x1b[2K" + text)
            self.stream.flush()
            self._drawn = True
            return
        step = max(1, self.total // 20)
        is_stage_start = record.room_label != self._last_label
        self._last_label = record.room_label
        if done % step == 0 or done == self.total or is_stage_start:
            self._line(text)

    def on_finish(self, result: Any) -> None:
        """End the bar's line."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False

    def close(self) -> None:
        """End a half-drawn line (e.g. after Ctrl-C)."""
        self.on_finish(None)

    def _line(self, text: str) -> None:
        if self._drawn:
            self.stream.write("\n")
            self._drawn = False
        self.stream.write(text + "\n")
        self.stream.flush()
