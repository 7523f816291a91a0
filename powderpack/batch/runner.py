"""The runner of a batch: each row as its own `powderpack run` process, ``jobs`` at a
time, with its log in DIR/<name>/run.log; a signal to the batch is passed on to its rows
(each checkpoints and stops) and no new row starts; results.csv is rewritten as each row
ends."""
from __future__ import annotations

import concurrent.futures as cf
import signal
import subprocess
import time
from pathlib import Path

from analysis.atomic_write import write_csv_atomic
from powderpack import output_folder
from powderpack.batch.plan import collect, row_argv
from powderpack.batch.progress import BatchProgress


class Runner:
    """Runs the rows ``todo`` of the table ``rows`` into ``out``; ``stopping`` is the signal
    that stopped the batch (None while it runs)."""

    def __init__(self, rows: list[dict], out: Path, progress: BatchProgress, ranks: int):
        self.rows, self.out, self.progress, self.ranks = rows, out, progress, ranks
        self.children, self.stopping = set(), None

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
        with open(run_dir / "run.log", "a") as log:
            argv = row_argv(row, run_dir, self.ranks)
            log.write(f"# {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(argv)}\n")
            log.flush()
            proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
            with progress.lock:
                self.children.add(proc)
            proc.wait()
            with progress.lock:
                self.children.discard(proc)
        outcome = progress.end(row["name"], run_dir, proc.returncode, self.stopping is not None)
        print(progress.status(f"{row['name']}: {outcome}"), flush=True)
        with progress.lock:    # one writer at a time
            write_csv_atomic(self.out / "results.csv", collect(self.out, self.rows))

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
