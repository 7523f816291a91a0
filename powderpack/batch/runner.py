"""The runner of a batch: each row as its own `powderpack run` process, ``jobs`` at a
time, with its log in DIR/<name>/run.log; a signal to the batch is passed on to its rows
(each checkpoints and stops) and no new row starts; results.csv is rewritten as each row
ends.  A row dies with its batch, however the batch ends (kill -9 included): it gets
SIGTERM, checkpoints and stops, and the row's folder stays locked by it until then."""
from __future__ import annotations

import concurrent.futures as cf
import ctypes
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from analysis.atomic_write import write_csv_atomic
from analysis.errors import ParameterError
from powderpack import folder_lock, output_folder
from powderpack.batch.plan import collect, row_argv
from powderpack.batch.progress import BatchProgress


PR_SET_PDEATHSIG = 1    # linux/prctl.h
ROW_LOCK_WAIT_S = 600.0    # how long a row waits for a run of an ended batch to checkpoint
# resolved here, in the batch: between fork and exec the row only calls it (no dlopen there)
_PRCTL = ctypes.CDLL(None, use_errno=True).prctl if sys.platform.startswith("linux") else None


def die_with(parent_pid: int):
    """The preexec_fn of a row: SIGTERM when the thread that started it ends (the batch's
    worker threads live as long as the batch), and at once if the batch is gone already.
    Only system calls: the child of a threaded parent must not take locks before exec."""
    if _PRCTL is not None:
        _PRCTL(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    if os.getppid() != parent_pid:
        os.kill(os.getpid(), signal.SIGTERM)


def wait_for_lock(run_dir: Path, timeout_s: float = ROW_LOCK_WAIT_S) -> str | None:
    """Wait until no process holds the row folder (a run of an ended batch finishing its
    checkpoint); the holder if it still does after ``timeout_s``."""
    end = time.time() + timeout_s
    while True:
        try:
            with folder_lock.held(run_dir, "row folder"):
                return None
        except ParameterError as exc:
            if time.time() > end:
                return str(exc)
            time.sleep(1.0)


class Runner:
    """Runs the rows ``todo`` of the table ``rows`` into ``out``; ``stopping`` is the signal
    that stopped the batch (None while it runs)."""

    def __init__(self, rows: list[dict], out: Path, progress: BatchProgress, ranks: int):
        self.rows, self.out, self.progress, self.ranks = rows, out, progress, ranks
        self.children, self.stopping, self.pid = set(), None, os.getpid()

    def on_signal(self, signum, frame):
        # pass the signal on: each run writes a checkpoint and stops; no new rows start
        self.stopping = signum
        for c in list(self.children):    # no lock here: the handler runs in the main thread
            c.send_signal(signum)

    def one(self, row: dict):
        if self.stopping is not None:
            return
        progress, run_dir = self.progress, self.out / row["name"]
        output_folder.mark(run_dir)
        progress.start(row["name"], run_dir / "run.log")
        busy = wait_for_lock(run_dir)    # then its checkpoint, if any, is whole
        with open(run_dir / "run.log", "a") as log:
            if busy is not None:    # booked as failed, with this as its error
                log.write(f"{busy}\n")
                returncode = 2
            elif self.stopping is not None:    # a signal came while it waited
                returncode = 3
            else:
                returncode = self.launch(row_argv(row, run_dir, self.ranks), log)
        self.book(row, run_dir, returncode)

    def launch(self, argv: list[str], log) -> int:
        """Run a row's command with its output in ``log``; its exit status."""
        log.write(f"# {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(argv)}\n")
        log.flush()
        proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                preexec_fn=lambda: die_with(self.pid))
        with self.progress.lock:
            self.children.add(proc)
        proc.wait()
        with self.progress.lock:
            self.children.discard(proc)
        return proc.returncode

    def book(self, row: dict, run_dir: Path, returncode: int):
        """Report a row that ended and rewrite results.csv."""
        progress = self.progress
        outcome = progress.end(row["name"], run_dir, returncode, self.stopping is not None)
        print(progress.status(f"{row['name']}: {outcome}"), flush=True)
        with progress.lock:    # one writer at a time
            try:
                write_csv_atomic(self.out / "results.csv", collect(self.out, self.rows))
            except OSError as exc:    # a full disk: the rows go on, the table is written at the end
                print(f"cannot write {self.out / 'results.csv'} now ({exc.strerror}); "
                      f"the batch writes it again when the next row ends", file=sys.stderr, flush=True)

    def run(self, todo: list[dict], jobs: int, progress_minutes: float) -> list[dict]:
        """Run ``todo``; the results of every finished row of the table, also written to
        results.csv."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self.on_signal)
        monitor = self.progress.monitor(progress_minutes * 60.0)
        with cf.ThreadPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(self.one, todo))
        monitor.set()
        results = collect(self.out, self.rows)
        write_csv_atomic(self.out / "results.csv", results)
        return results
