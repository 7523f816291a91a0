"""`powderpack batch TABLE.csv`: one `powderpack run` per row, N in parallel.

Table columns are `run` options (``sample, model, preset, seed, stiffness-scale, ...``;
dashes or underscores), plus an optional ``name`` column naming the row's folder
(powderpack.batch.table.ROW_NAME).  Each row runs as its own process (output
DIR/<name>/, log DIR/<name>/run.log).  Rows whose DIR/<name>/result.json exists are
skipped, so a rerun continues a study.  The results of all finished rows are collected
into DIR/results.csv (written atomically); a failed row is recorded in DIR/failed.csv with
its error and the other rows still run (exit status 1).  DIR is powderpack's (it holds
the marker .powderpack) and one batch's at a time (DIR/.powderpack.lock).

The work is in powderpack.batch: table (the reader), plan (each row's command and the
checks), progress (the report) and runner; this module is the command line.
"""
from __future__ import annotations

import math
import os
import sys
from pathlib import Path

from analysis.atomic_write import write_csv_atomic
from analysis.errors import ParameterError
from powderpack import cost, folder_lock, output_folder
from powderpack.batch.plan import (check_row_folders, check_rules, collect, count,  # noqa: F401
                                   estimate_rows, mpi_launcher, print_cost_table, recorded_rule,
                                   row_argv, row_config, select_rows, set_aside_unreadable)
from powderpack.batch.progress import PROGRESS_PREFIX, BatchProgress, last_progress_line  # noqa: F401
from powderpack.batch.runner import Runner
from powderpack.batch.table import column_choices, default_name, read_table  # noqa: F401
from powderpack.engine import lammps_path


def add_parser(sub):
    p = sub.add_parser("batch", help="run a parameter table (one run per row)")
    p.add_argument("table", help="the parameter table (CSV): one row per run, its columns "
                                  "`run` options and an optional name")
    p.add_argument("--jobs", type=int, default=1, help="rows run at the same time")
    p.add_argument("--ranks", type=int, default=1,
                   help="MPI ranks per row (mpiexec -n RANKS); --jobs x --ranks processes in all")
    p.add_argument("--out", default=None, help="output folder (default results/<table name>)")
    p.add_argument("--rows", default=None, metavar="PATTERNS",
                   help="run only the rows whose name matches one of these comma-separated "
                        "glob patterns (e.g. 'd_*,h_*'); results.csv still collects every "
                        "finished row of the table")
    p.add_argument("--set", action="append", default=[], metavar="COLUMN=VALUE",
                   help="give every row this column value (a `run` option, e.g. "
                        "adhesion-scaling=similar), replacing the table's; repeatable")
    p.add_argument("--progress-minutes", type=float, default=5.0, metavar="MIN",
                   help="every MIN minutes print the table's progress and each running row's "
                        "last line (simulated time, kinetic energy, its ETA); 0: only when a "
                        "row ends")
    p.add_argument("--force", action="store_true",
                   help="write into --out even if it is a non-empty folder without powderpack "
                        "output")
    p.add_argument("--dry-run", action="store_true",
                   help="print each row's particles, stiffness scale, time step, expected steps "
                        "and core-hours (from the measured cost of finished runs), and the total "
                        "and wall time for --jobs x --ranks; run nothing")
    p.set_defaults(func=run)


def rest_of_batch(rows: list[dict], out: Path, jobs: int, ranks: int) -> str:
    """What the rows of ``rows`` not finished in ``out`` still cost, priced as
    ``--dry-run`` prices them (checkpointed rows by their rest)."""
    left = [r for r in rows if not (out / r["name"] / "result.json").exists()]
    hours = [c.core_hours_left for c in estimate_rows(left, out).values() if not isinstance(c, str)]
    return (f"left: {count(len(left), 'row')}, {sum(hours):.1f} core-hours expected; wall time "
            f"about {cost.format_hours(cost.makespan_hours(hours, jobs, ranks))} with "
            f"{count(jobs, 'job')} x {count(ranks, 'rank')}")


ROW_SIGNS = ("run.log", "result.json", "checkpoint.json")    # files of a batch row's folder


def check_options(args):
    """Refuse --jobs, --ranks and --progress-minutes out of range, and --ranks without
    mpiexec, before any row starts."""
    if args.jobs < 1:
        raise ParameterError(f"--jobs={args.jobs} must be >= 1")
    if args.ranks < 1:
        raise ParameterError(f"--ranks={args.ranks} must be >= 1")
    if not (args.progress_minutes >= 0 and math.isfinite(args.progress_minutes)):
        raise ParameterError(f"--progress-minutes={args.progress_minutes} must be a number >= 0")
    mpi_launcher(args.ranks)


def run(args) -> int:
    table = Path(args.table)
    rows = read_table(table, args.set)
    check_options(args)
    out = Path(args.out) if args.out else Path("results") / table.stem
    lammps_path(out)    # a folder LAMMPS cannot name is refused before any row starts
    check_row_folders(rows, out)
    # a batch folder from before the marker: a row's own files, which only powderpack writes
    output_folder.check(out, args.force, signs=[f"{r['name']}/{f}" for r in rows for f in ROW_SIGNS])
    selected = select_rows(rows, args.rows)
    check_rules(selected, out)
    costs = estimate_rows(selected, out)
    print_cost_table(selected, costs, out, args.jobs, args.ranks)
    invalid = [name for name, c in costs.items() if isinstance(c, str)]
    if args.dry_run:
        return 2 if invalid else 0
    if invalid:    # known before any row starts: none does
        raise ParameterError(f"{count(len(invalid), 'row')} cannot run ({', '.join(invalid)}, see "
                             f"above): fix the table or leave them out with --rows; no row was started")
    output_folder.mark(out)
    with folder_lock.held(out, "batch folder"):    # one batch per folder while it lives
        return run_rows(table, rows, selected, costs, out, args)


def run_rows(table: Path, rows: list[dict], selected: list[dict], costs: dict, out: Path, args) -> int:
    """Run the rows of ``selected`` not finished in ``out``; the exit status."""
    for line in set_aside_unreadable(selected, out):
        print(line, file=sys.stderr)
    todo = [r for r in selected if not (out / r["name"] / "result.json").exists()]
    done_before = len(selected) - len(todo)
    print(f"{table}: {count(len(selected), 'row')}{'' if args.rows is None else f' of {len(rows)} (--rows {args.rows})'}, "
          f"{done_before} already finished, {len(todo)} to run with {count(args.jobs, 'job')}"
          f"{'' if args.ranks == 1 else f' of {args.ranks} MPI ranks'} -> {out}", flush=True)
    progress = BatchProgress(todo, costs, done_before, len(selected), args.jobs, args.ranks)
    runner = Runner(rows, out, progress, args.ranks)
    results = runner.run(todo, args.jobs, args.progress_minutes)
    return report(runner, results, selected, out, args)


def report(runner: Runner, results: list[dict], selected: list[dict], out: Path, args) -> int:
    """The batch's last words and exit status: 3 interrupted, 1 a row failed, 0 all done."""
    if runner.stopping is not None:
        print(f"interrupted by signal {runner.stopping}: {len(results)} finished rows kept in "
              f"{out / 'results.csv'}; rerun the same command to continue "
              f"(interrupted rows resume from their checkpoints)", file=sys.stderr)
        print(rest_of_batch(selected, out, args.jobs, args.ranks), file=sys.stderr)
        return 3
    failed = runner.progress.failed
    if failed:
        write_csv_atomic(out / "failed.csv", failed)
        print(f"{len(failed)} rows failed: see {out / 'failed.csv'}", file=sys.stderr)
        return 1
    if (out / "failed.csv").exists():
        os.replace(out / "failed.csv", out / "failed.previous.csv")
    print(f"{len(results)} results in {out / 'results.csv'}")
    return 0
