"""The progress line of a running deposition (stderr, rank 0 only): a line rewritten in
place on a terminal, and one line per update, a minute apart, where stderr is a file or a
pipe (a batch row's log, ``run ... 2> log``), so that a log stays readable."""
from __future__ import annotations

import math
import sys
import time

from powderpack.deposit.record import spring_net_work_j

LIVE_INTERVAL_S = 2.0     # between updates of the live line on a terminal
LOG_INTERVAL_S = 60.0     # between lines in a log


def fmt_time(s: float) -> str:
    """A duration (s) as seconds, minutes or hours; "?" if not finite."""
    if not math.isfinite(s):
        return "?"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


ETA_MARK = "ETA ~"     # precedes the ETA in the line; eta_from_line reads it back
_UNIT_S = {"s": 1.0, "min": 60.0, "h": 3600.0}


def eta_from_line(line: str | None) -> float | None:
    """The ETA (s) a progress line printed with :func:`fmt_time` ("ETA ~12.5 min"); None
    if it has none or it is "?"."""
    if not line or ETA_MARK not in line:
        return None
    value, _, unit = line.rsplit(ETA_MARK, 1)[1].strip().partition(" ")
    try:
        return float(value) * _UNIT_S[unit.strip()]
    except (ValueError, KeyError):
        return None


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):     # no isatty, or a closed stream
        return False


class ProgressLine:
    """Prints the state of the run every LIVE_INTERVAL_S (``live``: over itself) or
    LOG_INTERVAL_S of wall time; the ETA is to max(2 T_fall, 1.2 t) at this segment's rate."""

    def __init__(self, label: str, live: bool, fall_time_s: float, time_limit_s: float,
                 ke_target_j: float, n_rattlers: int, clock, t_start_s: float, stream=None):
        self.stream = sys.stderr if stream is None else stream
        # rewriting a line in place (carriage return) needs a terminal to show it
        live = bool(live) and _is_terminal(self.stream)
        self.label, self.live, self.fall_time_s, self.time_limit_s = label, live, fall_time_s, time_limit_s
        self.ke_target_j, self.n_rattlers, self.clock, self.t_start_s = ke_target_j, n_rattlers, clock, t_start_s
        self.tick = time.time()

    def maybe_print(self, t: float, ke: float, ke_bulk: float, drift: float, springs_j, held_j: float):
        if time.time() - self.tick <= (LIVE_INTERVAL_S if self.live else LOG_INTERVAL_S):
            return
        self.tick = time.time()
        wall = self.clock.total_s()
        t_est = max(2.0 * self.fall_time_s, 1.2 * t)
        rate = self.clock.segment_s() / max(t - self.t_start_s, 1e-30)    # wall s per sim s
        eta = rate * (t_est - t)
        print(f"{chr(13) if self.live else ''}[{self.label}] t = {t * 1e3:.3f} ms "
              f"(fall {self.fall_time_s * 1e3:.2f} ms, limit {self.time_limit_s * 1e3:.0f} ms)  "
              f"KE = {ke:.3e} J, w/o {self.n_rattlers} rattlers {ke_bulk:.3e} J (target {self.ke_target_j:.1e})  "
              f"drift {drift:.1e} m/s  springs' net work {spring_net_work_j(*springs_j, held_j):+.1e} J  "
              f"wall {fmt_time(wall)}  {ETA_MARK}{fmt_time(eta)}   ",
              end="" if self.live else "\n", file=self.stream, flush=True)

    def finish(self):
        """End the live line."""
        if self.live:
            print(file=self.stream)
