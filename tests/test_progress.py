"""Progress through logging: stage messages at INFO, Lanczos solves as progress records, the
console handler of the command line."""

from __future__ import annotations

import io
import logging
import re

from conftest import COARSE

from brakefe.fe.store import get_modes
from brakefe.params import with_overrides
from brakefe.progress import PROGRESS, ConsoleHandler, solves, to_console

SMALL = with_overrides(COARSE, ["mesh.shoe_size=0.02", "modal.shoe_modes=10"])


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_library_user_sees_the_stages_through_logging(tmp_path, caplog):
    with caplog.at_level(logging.DEBUG, logger="brakefe"):
        get_modes(SMALL, "shoe", directory=tmp_path)
        get_modes(SMALL, "shoe", directory=tmp_path)
    stages = [r.getMessage() for r in caplog.records if r.levelno == logging.INFO]
    assert any(m.startswith("shoe: meshed") for m in stages)
    assert any(m.startswith("shoe: assembled K, M") for m in stages)
    assert any("modes from cache" in m for m in stages)
    steps = [r.brakefe_progress for r in caplog.records if hasattr(r, "brakefe_progress")]
    assert steps and all(task == "shoe" and expected == 30 for task, _, expected in steps)
    assert [done for _, done, _ in steps] == sorted(done for _, done, _ in steps)
    assert all(r.name.startswith("brakefe.") for r in caplog.records)


def test_console_lines_bars_and_restored_loggers():
    root = logging.getLogger("brakefe")
    before = root.level, root.propagate, PROGRESS.level, list(root.handlers)
    log_file, terminal = io.StringIO(), _Terminal()
    with to_console(log_file):
        logging.getLogger("brakefe.study.pipeline").info("model: 1.0 s")
        logging.getLogger("brakefe.study.pipeline").debug("not shown")
        for done in range(0, 101, 25):
            solves("drum", done, 100)
    lines = log_file.getvalue().splitlines()
    assert lines[0].endswith("] model: 1.0 s") and lines[0].startswith("[")
    lines[1:] = [re.sub(r", ~\d+ s left$", "", line) for line in lines[1:]]  # instantaneous here
    assert lines[1:] == ["  drum Lanczos: 0 solves (~100 expected)", "  drum Lanczos: 50 solves (~100 expected)",
                         "  drum Lanczos: 100 solves (~100 expected)"]  # one line per 50 solves in a file
    assert (root.level, root.propagate, PROGRESS.level, list(root.handlers)) == before
    handler = ConsoleHandler(terminal, width=10)
    root.addHandler(handler)
    PROGRESS.setLevel(logging.DEBUG)
    try:
        solves("shoe", 5, 10)
        solves("shoe", 10, 10)
    finally:
        root.removeHandler(handler)
        PROGRESS.setLevel(before[2])
    assert terminal.getvalue() == ("\r  shoe Lanczos [#####.....] 5 solves (~10)"
                                   "\r  shoe Lanczos [##########] 10 solves (~10)\n")
    solves("shoe", 1, 10)  # nobody listening: no record is made


def test_the_time_left_follows_the_rate_of_the_solves():
    """The estimate of the time left: the solves still expected at the rate since the task's
    first record (5 solves/s here), in a log file one line per 50 solves."""
    out = io.StringIO()
    handler = ConsoleHandler(out)
    for created, done in ((100.0, 10), (105.0, 35), (110.0, 60), (120.0, 110)):
        record = logging.LogRecord("brakefe.progress", logging.DEBUG, __file__, 0,
                                   "drum Lanczos: %d solves (~%d expected)", (done, 210), None)
        record.brakefe_progress, record.created = ("drum", done, 210), created
        handler.emit(record)
    assert out.getvalue().splitlines() == ["  drum Lanczos: 10 solves (~210 expected)",
                                           "  drum Lanczos: 60 solves (~210 expected), ~30 s left",
                                           "  drum Lanczos: 110 solves (~210 expected), ~20 s left"]
    # the same task solved again (a finer mesh, say): its count restarts, so does its rate
    for created, done in ((200.0, 20), (204.0, 60)):
        record = logging.LogRecord("brakefe.progress", logging.DEBUG, __file__, 0,
                                   "drum Lanczos: %d solves (~%d expected)", (done, 120), None)
        record.brakefe_progress, record.created = ("drum", done, 120), created
        handler.emit(record)
    assert out.getvalue().splitlines()[3:] == ["  drum Lanczos: 20 solves (~120 expected)",
                                               "  drum Lanczos: 60 solves (~120 expected), ~6 s left"]
    # on a terminal a shorter line clears what the longer one before it left
    terminal = _Terminal()
    bar = ConsoleHandler(terminal, width=4)
    for created, done in ((0.0, 1), (1.0, 2), (2.0, 100)):
        record = logging.LogRecord("brakefe.progress", logging.DEBUG, __file__, 0, "", (), None)
        record.brakefe_progress, record.created = ("shoe", done, 100), created
        bar.emit(record)
    frames = terminal.getvalue().split("\r")[1:]
    last = frames[2].rstrip("\n")
    assert frames[1].endswith("2 solves (~100, ~98 s left)") and last.rstrip().endswith("100 solves (~100)")
    assert len(last) == len(frames[1])
