"""The progress line: its ETA reads back (the batch takes a running row's ETA from its log),
and it is one line per update in a log, a line rewritten in place on a terminal."""
import io
import math

import pytest

from powderpack.deposit.progress import ProgressLine, eta_from_line, fmt_time


@pytest.mark.parametrize("eta_s", [45.0, 750.0, 4.5 * 3600.0, 30 * 3600.0])
def test_the_eta_of_a_progress_line_reads_back(eta_s):
    """fmt_time keeps 3 significant digits at most (1 decimal of min or h), so the ETA
    read back is within half of its last digit: 0.5 s, 3 s, 180 s."""
    line = f"[i none quick] t = 1.0 ms  wall 2.0 min  ETA ~{fmt_time(eta_s)}   "
    last_digit_s = 1.0 if eta_s < 120 else 6.0 if eta_s < 7200 else 360.0
    assert eta_from_line(line) == pytest.approx(eta_s, abs=last_digit_s / 2)


def test_no_eta_without_one():
    assert eta_from_line(None) is None
    assert eta_from_line("[i none quick] starting") is None
    assert eta_from_line(f"[i none quick] t = 0 ms  ETA ~{fmt_time(math.inf)}") is None


class _Clock:
    def total_s(self):
        return 30.0

    def segment_s(self):
        return 30.0


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _two_updates(stream):
    """Two updates of a progress line, 10 and 20 ms into a 100 ms run, written to stream."""
    line = ProgressLine("i none quick", True, 0.01, 0.05, 1e-18, 3, _Clock(), 0.0,
                        stream=stream)
    for t in (0.01, 0.02):
        line.tick = -1e9          # as if the update interval had passed
        line.maybe_print(t, 1e-12, 1e-13, 1e-4, (0.0, 0.0, 0.0), 0.0)
    line.finish()
    return stream.getvalue()


def test_progress_is_one_line_per_update_in_a_log():
    """Where stderr is a file (a log), each update is a line of its own: two updates give
    two newline-ended lines and no carriage return, whatever the caller asked for."""
    text = _two_updates(io.StringIO())
    assert "\r" not in text
    lines = text.splitlines()
    assert len(lines) == 2 and lines[0].startswith("[i none quick] t = 10.000 ms")
    assert lines[1].startswith("[i none quick] t = 20.000 ms")


def test_progress_rewrites_its_line_on_a_terminal():
    """On a terminal the line is rewritten in place: each update starts with a carriage
    return, and only finish() ends the line."""
    text = _two_updates(_Terminal())
    assert text.count("\r") == 2 and text.count("\n") == 1 and text.endswith("\n")
