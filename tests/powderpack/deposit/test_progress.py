"""The progress line's ETA reads back: the batch takes a running row's ETA from its log."""
import math

import pytest

from powderpack.deposit.progress import eta_from_line, fmt_time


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
