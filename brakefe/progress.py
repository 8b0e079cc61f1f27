"""Progress of long stages, reported through the standard :mod:`logging` module.

Every module logs its stage messages (meshed, assembled, modes solved, cache hits, stage times)
at INFO on its own logger under ``brakefe`` (``logging.getLogger(__name__)``); a library user
sees them with any logging configuration, e.g. ``logging.basicConfig(level=logging.INFO)``, and
nothing when logging is not configured. The Lanczos iterations report each solved block as a
DEBUG record of the ``brakefe.progress`` logger carrying ``record.brakefe_progress = (task,
done, expected)``, which :class:`ConsoleHandler` draws as a bar.

The command line installs :class:`ConsoleHandler` (:func:`to_console`): time-stamped stage lines
on stderr and one bar per solve on a terminal (a line every 50 solves in a log file), each with
an estimate of the time left from the rate of the solves so far. The bar is
a dozen lines of our own: tqdm or rich would add a dependency for one bar and take over stderr.
"""

from __future__ import annotations

import contextlib
import logging
import sys
import time
from typing import IO, Iterator

__all__ = ["PROGRESS", "solves", "ConsoleHandler", "to_console"]

#: The logger of the step-by-step progress records (DEBUG, so plain INFO logging stays quiet).
PROGRESS = logging.getLogger("brakefe.progress")


def solves(task: str, done: int, expected: int) -> None:
    """Report ``done`` of about ``expected`` solves of ``task`` (e.g. ``"drum"``)."""
    if PROGRESS.isEnabledFor(logging.DEBUG):
        PROGRESS.debug("%s Lanczos: %d solves (~%d expected)", task, done, expected,
                       extra={"brakefe_progress": (task, done, expected)})


class ConsoleHandler(logging.Handler):
    """Stage messages as ``[HH:MM:SS] message`` lines; progress records as a bar.

    Parameters
    ----------
    stream
        Where to write (default: ``sys.stderr`` at the time of each record).
    width
        Characters of the bar.
    """

    #: Solves between two progress lines in a log file.
    LOG_EVERY = 50

    def __init__(self, stream: IO[str] | None = None, width: int = 30) -> None:
        super().__init__(logging.DEBUG)
        self._stream, self.width = stream, width
        self._tasks: dict[str, _Solve] = {}

    @property
    def stream(self) -> IO[str]:
        """The output stream."""
        return self._stream if self._stream is not None else sys.stderr

    def emit(self, record: logging.LogRecord) -> None:
        try:
            out = self.stream
            task = getattr(record, "brakefe_progress", None)
            if task is None:
                stamp = time.strftime("%H:%M:%S", time.localtime(record.created))
                out.write(f"[{stamp}] {record.getMessage()}\n")
            else:
                name, done, expected = task
                solve = self._tasks.get(name)
                if solve is None or done <= solve.last:  # the count restarts: a new solve of that task
                    solve = self._tasks[name] = _Solve(record.created, done)
                solve.last = done
                left = solve.left(done, expected, record.created)
                if out.isatty():
                    filled = min(self.width, self.width * done // max(expected, 1))
                    line = (f"  {name} Lanczos [{'#' * filled}{'.' * (self.width - filled)}] "
                            f"{done} solves (~{expected}{left})")
                    out.write("\r" + line.ljust(solve.drawn) + ("\n" if done >= expected else ""))
                    solve.drawn = len(line)
                elif done // self.LOG_EVERY > solve.line:
                    solve.line = done // self.LOG_EVERY
                    out.write(f"  {record.getMessage()}{left}\n")
            out.flush()
        except Exception:  # a broken stream must not stop the analysis
            self.handleError(record)


class _Solve:
    """What the console knows of one solve under way: when and at which count it was first seen
    (for the rate), its last count, its last log line (in LOG_EVERY solves), the width of its bar."""

    def __init__(self, start: float, first: int) -> None:
        self.start, self.first, self.last, self.line, self.drawn = start, first, first - 1, -1, 0

    def left(self, done: int, expected: int, now: float) -> str:
        """``, ~T s left`` at the rate since the first record (empty before a rate is known or
        once the expected count is passed)."""
        if done <= self.first or done >= expected or now <= self.start:
            return ""
        return f", ~{(expected - done) * (now - self.start) / (done - self.first):.0f} s left"


@contextlib.contextmanager
def to_console(stream: IO[str] | None = None) -> Iterator[ConsoleHandler]:
    """Show brakefe's stage messages and progress bars on ``stream`` (default stderr) while the
    block runs; the loggers are restored afterwards."""
    root, handler = logging.getLogger("brakefe"), ConsoleHandler(stream)
    before = root.level, root.propagate, PROGRESS.level
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    root.propagate = False  # the console shows each line once, whatever the root logger does
    PROGRESS.setLevel(logging.DEBUG)
    try:
        yield handler
    finally:
        root.removeHandler(handler)
        root.setLevel(before[0])
        root.propagate = before[1]
        PROGRESS.setLevel(before[2])
