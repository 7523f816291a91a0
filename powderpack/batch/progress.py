"""The progress report of a running batch: rows done, failed, running and left, the
elapsed time and the ETA, and each running row's last progress line."""
from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

from powderpack import cost
from powderpack.batch.plan import read_record
from powderpack.deposit.progress import eta_from_line


PROGRESS_PREFIX = "["    # a run's progress lines in run.log: "[sample model preset] t = ..."


def last_progress_line(log: Path) -> str | None:
    """The last progress line a run has written to its log (None before the first)."""
    try:
        with open(log, "rb") as fh:
            fh.seek(max(0, fh.seek(0, os.SEEK_END) - 4096))
            lines = fh.read().decode("utf-8", "replace").splitlines()
    except OSError:
        return None
    return next((ln.strip() for ln in reversed(lines) if ln.startswith(PROGRESS_PREFIX)), None)


def last_error(log: Path, returncode: int) -> str:
    """What a row that failed said last in its log after its command line (the runner's
    '# DATE COMMAND'), or, if nothing, how it ended."""
    try:
        lines = log.read_text(errors="replace").splitlines()
    except OSError:
        lines = []
    start = max((k for k, ln in enumerate(lines) if ln.startswith("# ")), default=-1)
    said = [ln.strip() for ln in lines[start + 1:] if ln.strip()]
    if said:
        return said[-1]
    how = f"killed by {signal.Signals(-returncode).name}" if returncode < 0 else f"exit status {returncode}"
    return f"{how}, with no output"


class BatchProgress:
    """Rows done, failed, running and left, the elapsed time and the ETA
    (:func:`powderpack.cost.batch_eta_hours`) of a batch, shared by the threads that
    run its rows."""

    def __init__(self, todo: list[dict], costs: dict, done_before: int, n_rows: int,
                 jobs: int, ranks: int):
        # expected core-hours of each row's rest, and what a checkpointed row had spent
        self.row_hours = {r["name"]: (0.0 if isinstance(costs[r["name"]], str) else costs[r["name"]].core_hours_left)
                          for r in todo}
        self.spent_before = {r["name"]: (0.0 if isinstance(costs[r["name"]], str) else costs[r["name"]].spent_core_hours)
                             for r in todo}
        self.done_before, self.n_rows, self.jobs, self.ranks = done_before, n_rows, jobs, ranks
        self.done, self.failed, self.started, self.running = 0, [], set(), {}   # running: name -> log
        self.interrupted = []
        self.measured_core_h = self.expected_core_h = 0.0
        self.lock, self.t0 = threading.Lock(), time.time()

    def start(self, name: str, log: Path):
        with self.lock:
            self.started.add(name)
            self.running[name] = log

    def end(self, name: str, run_dir: Path, returncode: int, stopping: bool) -> str:
        """Book a row that ended; its outcome: ok, interrupted (checkpoint kept) or FAILED."""
        with self.lock:
            self.running.pop(name, None)
            if returncode == 0 and (run_dir / "result.json").exists():
                self.done += 1
                r = read_record(run_dir / "result.json") or {}
                core_s = cost.core_seconds(r.get("core_s"), r.get("wall_s", 0.0), r.get("mpi_ranks", self.ranks))
                self.measured_core_h += max(core_s / 3600.0 - self.spent_before[name], 0.0)
                self.expected_core_h += self.row_hours[name]
                return "ok"
            if returncode == 3 or stopping:
                self.interrupted.append(name)
                return "interrupted (checkpoint kept)"
            self.failed.append({"name": name, "exit_status": returncode,
                                "error": last_error(run_dir / "run.log", returncode),
                                "log": str(run_dir / "run.log")})
            return "FAILED"

    def status(self, event: str = "") -> str:
        """"[k/n done, f failed, r running, l left] EVENT  elapsed T  ETA T"; a batch
        whose last rows were interrupted ends with "ETA stopped" (the exit message gives
        the rest)."""
        with self.lock:
            elapsed_h = (time.time() - self.t0) / 3600.0
            not_started = [h for n, h in self.row_hours.items() if n not in self.started]
            if self.running or not_started:
                # a row running past its estimate: at least what its own line still expects
                own_h = [(eta_from_line(last_progress_line(log)) or 0.0) / 3600.0
                         for log in self.running.values()]
                eta = cost.format_hours(max([cost.batch_eta_hours(
                    list(self.row_hours.values()), not_started, self.measured_core_h,
                    self.expected_core_h, elapsed_h, self.jobs, self.ranks)] + own_h))
            else:   # every row ended, whatever wall time resumed rows brought along
                eta = "stopped" if self.interrupted else cost.format_hours(0.0)
            return (f"[{self.done_before + self.done}/{self.n_rows} done, {len(self.failed)} failed, "
                    f"{len(self.running)} running, {len(not_started)} left] {event}  "
                    f"elapsed {cost.format_hours(elapsed_h)}  ETA {eta}")

    def monitor(self, interval_s: float) -> threading.Event:
        """Every ``interval_s`` (none if <= 0), print the status and each running row's
        last progress line; set the returned event to stop."""
        stop = threading.Event()

        def loop():
            while not stop.wait(interval_s):
                with self.lock:
                    running = dict(self.running)
                lines = [f"  {name}: {last_progress_line(log) or 'starting'}" for name, log in running.items()]
                print("\n".join([self.status("running:")] + lines), flush=True)

        if interval_s > 0:
            threading.Thread(target=loop, daemon=True).start()
        return stop


