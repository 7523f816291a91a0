"""`powderpack batch TABLE.csv`: one `powderpack run` per row, N in parallel.

Table columns are `run` options (``sample, model, preset, seed, stiffness-scale, ...``;
dashes or underscores), plus an optional ``name`` column naming the row's folder.  Each
row runs as its own process (output DIR/<name>/, log DIR/<name>/run.log).  Rows whose
DIR/<name>/result.json exists are skipped, so a rerun continues a study.  The results of
all finished rows are collected into DIR/results.csv (written atomically); a failed row is
recorded in DIR/failed.csv with its error and the other rows still run (exit status 1).
"""
from __future__ import annotations

import concurrent.futures as cf
import csv
import functools
import io
import json
import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from analysis.atomic_write import write_csv_atomic
from analysis.errors import ParameterError
from analysis.model.material import ADHESION_SCALING
from analysis.model.parameters import SWITCHES
from analysis.model.variants import VARIANTS
from analysis.sample.psd import PSD_SHAPES
from powderpack import cost
from powderpack.commands.run import RUN_OPTIONS, preset_names, sample_names
from powderpack.deposit.progress import eta_from_line


@functools.lru_cache(maxsize=None)
def column_choices() -> dict[str, tuple[str, ...]]:
    """The allowed values of each column that takes a name."""
    return {**{switch.option: switch.choices for switch in SWITCHES},
            "preset": preset_names(), "adhesion-scaling": ADHESION_SCALING,
            "variant": tuple(VARIANTS),
            "sample": sample_names(), "psd-shape": tuple(PSD_SHAPES)}


def read_table(path: Path, overrides: list[str] = ()) -> list[dict]:
    """Rows of a parameter table as {option: value}, validated; ParameterError names the
    file, row (1 = first data row) and column of anything unknown or ill-typed.
    ``overrides``: COLUMN=VALUE items that every row takes instead of the table's value."""
    path = Path(path)
    if not path.exists():
        raise ParameterError(f"parameter table {path} does not exist")
    with open(path, newline="") as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    lines = _apply_overrides(lines, overrides)
    reader = csv.DictReader(lines)
    if reader.fieldnames is None:
        raise ParameterError(f"{path}: empty table")
    columns = {}
    for col in reader.fieldnames:
        key = col.strip().replace("_", "-")
        if key != "name" and key not in RUN_OPTIONS:
            raise ParameterError(f"{path}: unknown column {col!r} (known: name, {', '.join(RUN_OPTIONS)})")
        columns[col] = key
    rows, names = [], set()
    for k, raw in enumerate(reader, start=1):
        row = {}
        for col, key in columns.items():
            text = (raw.get(col) or "").strip()
            if text == "":
                continue
            if key == "name":
                row["name"] = text
                continue
            typ = RUN_OPTIONS[key][0]
            try:
                value = typ(float(text)) if typ is int and float(text).is_integer() else typ(text)
            except ValueError:
                raise ParameterError(f"{path}: row {k}, column {col!r}: {text!r} is not a {typ.__name__}")
            if typ is float and not (math.isfinite(value) and value > 0):
                raise ParameterError(f"{path}: row {k}, column {col!r}: {text!r} must be a positive number")
            choices = column_choices().get(key)
            if choices and value not in choices:
                raise ParameterError(f"{path}: row {k}, column {col!r}: unknown value {text!r} "
                                     f"(choose from {', '.join(choices)})")
            row[key] = value
        if "sample" not in row and "psd-file" not in row:
            raise ParameterError(f"{path}: row {k} names neither a sample nor a psd-file")
        row.setdefault("name", default_name(row))
        if row["name"] in names:
            raise ParameterError(f"{path}: row {k}: duplicate run name {row['name']!r}")
        names.add(row["name"])
        rows.append(row)
    if not rows:
        raise ParameterError(f"{path}: no rows")
    return rows


def _apply_overrides(lines: list[str], overrides) -> list[str]:
    """The table's CSV lines with each COLUMN=VALUE of ``overrides`` set in every row."""
    if not overrides or not lines:
        return lines
    rows = list(csv.reader(lines))
    header = rows[0]
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"--set {item!r}: give COLUMN=VALUE")
        key = key.strip()
        col = next((k for k, h in enumerate(header) if h.strip().replace("_", "-") == key.replace("_", "-")),
                   None)
        if col is None:
            header.append(key)
            col = len(header) - 1
        for row in rows[1:]:
            row.extend([""] * (len(header) - len(row)))
            row[col] = value.strip()
    out = []
    for row in rows:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(row)
        out.append(buf.getvalue())
    return out


def default_name(row: dict) -> str:
    from powderpack.deposit import RunConfig

    src = row.get("sample") or Path(row.get("psd-file", "psd")).stem
    parts = [src, row.get("model", RunConfig.model).replace("+", ""),
             row.get("preset", RunConfig.preset), f"s{row.get('seed', RunConfig.seed)}"]
    for key in ("stiffness-scale", "box-factor", "bed-depth-factor"):
        if key in row:
            parts.append(f"{key.split('-')[0]}{row[key]:g}")
    if row.get("psd-shape", "exact") != "exact":
        parts.append(row["psd-shape"])
    return "_".join(parts)


def mpi_launcher(ranks: int) -> list[str]:
    """The command prefix that runs a row on ``ranks`` MPI ranks (none for 1): the
    mpiexec of the mpich wheel next to this Python, else the first on PATH."""
    if ranks == 1:
        return []
    import shutil

    here = Path(sys.prefix) / "bin" / "mpiexec"
    exe = str(here) if here.exists() else shutil.which("mpiexec")
    if exe is None:
        raise ParameterError(f"--ranks={ranks} needs mpiexec, which is neither in {here.parent} nor on PATH")
    return [exe, "-n", str(ranks)]


def row_argv(row: dict, out_dir: Path, ranks: int = 1) -> list[str]:
    run = mpi_launcher(ranks) + [sys.executable, "-m", "powderpack.cli", "run", "--no-progress"]
    if (out_dir / "checkpoint.json").exists():    # interrupted before: continue it, with
        limit = [a for key in ("time-limit-s", "time-limit-falls") if key in row    # the table's
                 for a in (f"--{key}", str(row[key]))]                             # time limit
        return run + ["--resume", str(out_dir)] + limit
    argv = run + ["--out", str(out_dir)]
    for key, value in row.items():
        if key != "name":
            argv += [f"--{key}", str(value)]
    return argv


def collect(out: Path, rows: list[dict]) -> list[dict]:
    results = []
    for row in rows:
        f = out / row["name"] / "result.json"
        if f.exists():
            r = json.loads(f.read_text())
            r["name"] = row["name"]
            results.append(r)
    return results


def add_parser(sub):
    p = sub.add_parser("batch", help="run a parameter table (one run per row)")
    p.add_argument("table")
    p.add_argument("--jobs", type=int, default=1)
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
                        "row ends (default 5)")
    p.add_argument("--dry-run", action="store_true",
                   help="print each row's particles, stiffness scale, time step, expected steps "
                        "and core-hours (from the measured cost of finished runs), and the total "
                        "and wall time for --jobs x --ranks; run nothing")
    p.set_defaults(func=run)


def row_config(row: dict):
    """The RunConfig a row runs with, parsed by the `run` options themselves."""
    import argparse

    from powderpack.commands.run import add_run_options, config_from_args

    parser = argparse.ArgumentParser(prog=f"row {row['name']}")
    add_run_options(parser)
    tokens = [t for key, value in row.items() if key != "name" for t in (f"--{key}", str(value))]
    return config_from_args(parser.parse_args(tokens))


def recorded_rule(run_dir: Path) -> tuple[str, float | None] | None:
    """(adhesion scaling, stiffness scale) a finished or checkpointed row ran with, from its
    result.json or checkpoint.json (None: neither exists; a record older than the rule
    ran with checkpoint.UNRECORDED_CHOICES; the scale is None while the quick rule has not
    resolved it)."""
    from powderpack.deposit.checkpoint import UNRECORDED_CHOICES

    for name, config in (("result.json", lambda d: d), ("checkpoint.json", lambda d: d["config"])):
        if (run_dir / name).exists():
            record = {**UNRECORDED_CHOICES, **config(json.loads((run_dir / name).read_text()))}
            return record["adhesion_scaling"], record.get("stiffness_scale")
    return None


def check_rules(rows: list[dict], out: Path):
    """Refuse to continue ``out`` when a row there was run (or checkpointed) under another
    adhesion scaling than the table asks for: the rule sets gamma, A_H, D_min and the quick
    S, so one table would mix two models.  At S = 1 every rule is the same law."""
    mixed = []    # (row name, rule it ran with, rule the table asks for)
    for row in rows:
        recorded = recorded_rule(out / row["name"])
        if recorded is None or recorded[1] == 1.0:
            continue
        try:
            wanted = row_config(row).adhesion_scaling
        except (ParameterError, SystemExit):    # the cost table names an invalid row
            continue
        if recorded[0] != wanted:
            mixed.append((row["name"], recorded[0], wanted))
    if mixed:
        listed = ", ".join(f"{name} ({ran}; the table asks for {wanted})" for name, ran, wanted in mixed[:3])
        listed += f" and {len(mixed) - 3} more" if len(mixed) > 3 else ""
        raise ParameterError(
            f"{out} holds {len(mixed)} row(s) run under another adhesion scaling: {listed}. "
            f"Write to another --out (or move {out} aside), or run the table under their "
            f"rule: --set adhesion-scaling={mixed[0][1]}")


def estimate_rows(rows: list[dict], out: Path) -> dict:
    """{row name: powderpack.cost.RowCost} from each row's set-up (no LAMMPS run but the
    capture check's two-particle one); the rates come from the committed results, from
    the finished rows in ``out`` and from its checkpointed rows' cost so far."""
    from powderpack.deposit import prepare

    rates = cost.measured_rates(("results/**/result.json", str(out.resolve() / "*" / "result.json")))
    setups, checkpoints, costs = {}, {}, {}
    for row in rows:
        try:
            setups[row["name"]] = prepare(row_config(row), log=lambda *a: None)
        except (ParameterError, SystemExit) as exc:    # SystemExit: argparse refused a value
            costs[row["name"]] = str(exc) or "invalid row"
            continue
        ck = out / row["name"] / "checkpoint.json"
        if ck.exists() and not (out / row["name"] / "result.json").exists():
            checkpoints[row["name"]] = json.loads(ck.read_text())
    rates = rates.with_runs(run for run in (
        cost.checkpointed_run(ck, setups[name], str((out / name).resolve()))
        for name, ck in checkpoints.items()) if run)
    for name, setup in setups.items():
        costs[name] = cost.row_cost(setup, rates)
        if name in checkpoints:
            costs[name] = cost.resumed_cost(costs[name], checkpoints[name])
    return {row["name"]: costs[row["name"]] for row in rows}


def print_cost_table(rows: list[dict], costs: dict, out: Path, jobs: int, ranks: int):
    """The dry-run table, with the expected wall time of the rows still to run."""
    print(f"{'row':<28} {'N':>6} {'S':>7} {'dt (s)':>9} {'falls':>5} {'steps':>9} "
          f"{'particle-steps':>14} {'core-h':>7} {'(limit)':>8}  state")
    todo_hours = []
    for row in rows:
        c = costs[row["name"]]
        if isinstance(c, str):
            print(f"{row['name']:<28} cannot run: {c}")
            continue
        done = (out / row["name"] / "result.json").exists()
        state = ("done" if done else "to run" if c.steps_done == 0 else
                 f"checkpointed at {c.steps_done:.3g} steps, {c.spent_core_hours:.2f} core-h spent, "
                 f"{c.core_hours_left:.2f} left")
        if not done:
            todo_hours.append(c.core_hours_left)
        print(f"{row['name']:<28} {c.n_particles:>6} {c.stiffness_scale:>7.3g} {c.dt_s:>9.3g} "
              f"{c.expected_falls:>5.2f} {c.steps:>9.3g} {c.particle_steps:>14.3g} "
              f"{c.core_hours:>7.2f} {c.core_hours_limit:>8.2f}  {state}")
    wall = cost.makespan_hours(todo_hours, jobs, ranks)
    every = "the row at its time limit" if len(rows) == 1 else f"all {len(rows)} at their time limits"
    print(f"to run: {len(todo_hours)} of {_count(len(rows), 'row')}, {sum(todo_hours):.1f} core-hours expected "
          f"(at most {sum(c.core_hours_limit for c in costs.values() if not isinstance(c, str)):.1f} "
          f"for {every}); wall time about {cost.format_hours(wall)} "
          f"with {_count(jobs, 'job')} x {_count(ranks, 'rank')}", flush=True)


def rest_of_batch(rows: list[dict], out: Path, jobs: int, ranks: int) -> str:
    """What the rows of ``rows`` not finished in ``out`` still cost, priced as
    ``--dry-run`` prices them (checkpointed rows by their rest)."""
    left = [r for r in rows if not (out / r["name"] / "result.json").exists()]
    hours = [c.core_hours_left for c in estimate_rows(left, out).values() if not isinstance(c, str)]
    return (f"left: {_count(len(left), 'row')}, {sum(hours):.1f} core-hours expected; wall time "
            f"about {cost.format_hours(cost.makespan_hours(hours, jobs, ranks))} with "
            f"{_count(jobs, 'job')} x {_count(ranks, 'rank')}")


def _count(n: int, noun: str) -> str:
    """'1 job', '2 jobs'."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def select_rows(rows: list[dict], patterns: str | None) -> list[dict]:
    """The rows whose name matches one of the comma-separated glob patterns (all if None);
    a pattern that matches no row is refused, naming it and the table's row names."""
    if patterns is None:
        return rows
    import fnmatch

    chosen = [p.strip() for p in patterns.split(",") if p.strip()]
    if not chosen:
        raise ParameterError(f"--rows={patterns!r} names no pattern")
    names = [r["name"] for r in rows]
    for pat in chosen:
        if not fnmatch.filter(names, pat):
            raise ParameterError(f"--rows pattern {pat!r} matches no row (rows: {', '.join(names)})")
    return [r for r in rows if any(fnmatch.fnmatchcase(r["name"], pat) for pat in chosen)]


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
                wall_s = json.loads((run_dir / "result.json").read_text()).get("wall_s", 0.0)
                self.measured_core_h += max(wall_s * self.ranks / 3600.0 - self.spent_before[name], 0.0)
                self.expected_core_h += self.row_hours[name]
                return "ok"
            if returncode == 3 or stopping:
                self.interrupted.append(name)
                return "interrupted (checkpoint kept)"
            tail = (run_dir / "run.log").read_text().strip().splitlines()[-1:] or ["?"]
            self.failed.append({"name": name, "exit_status": returncode, "error": tail[0],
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


def run(args) -> int:
    table = Path(args.table)
    rows = read_table(table, args.set)
    if args.jobs < 1:
        raise ParameterError(f"--jobs={args.jobs} must be >= 1")
    if args.ranks < 1:
        raise ParameterError(f"--ranks={args.ranks} must be >= 1")
    mpi_launcher(args.ranks)    # refused here, before any row starts, if mpiexec is missing
    out = Path(args.out) if args.out else Path("results") / table.stem
    selected = select_rows(rows, args.rows)
    check_rules(selected, out)
    costs = estimate_rows(selected, out)
    print_cost_table(selected, costs, out, args.jobs, args.ranks)
    if args.dry_run:
        return 2 if any(isinstance(c, str) for c in costs.values()) else 0
    out.mkdir(parents=True, exist_ok=True)
    todo = [r for r in selected if not (out / r["name"] / "result.json").exists()]
    done_before = len(selected) - len(todo)
    print(f"{table}: {_count(len(selected), 'row')}{'' if args.rows is None else f' of {len(rows)} (--rows {args.rows})'}, "
          f"{done_before} already finished, {len(todo)} to run with {_count(args.jobs, 'job')}"
          f"{'' if args.ranks == 1 else f' of {args.ranks} MPI ranks'} -> {out}", flush=True)
    progress = BatchProgress(todo, costs, done_before, len(selected), args.jobs, args.ranks)
    children = set()
    stopping = {"signal": None}

    def on_signal(signum, frame):
        # pass the signal on: each run writes a checkpoint and stops; no new rows start
        stopping["signal"] = signum
        for c in list(children):    # no lock here: the handler runs in the main thread
            c.send_signal(signum)

    import signal
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)

    def one(row):
        if stopping["signal"] is not None:
            return
        run_dir = out / row["name"]
        run_dir.mkdir(parents=True, exist_ok=True)
        progress.start(row["name"], run_dir / "run.log")
        with open(run_dir / "run.log", "a") as log:
            argv = row_argv(row, run_dir, args.ranks)
            log.write(f"# {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(argv)}\n")
            log.flush()
            proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
            with progress.lock:
                children.add(proc)
            proc.wait()
            with progress.lock:
                children.discard(proc)
        outcome = progress.end(row["name"], run_dir, proc.returncode, stopping["signal"] is not None)
        print(progress.status(f"{row['name']}: {outcome}"), flush=True)
        with progress.lock:    # one writer at a time
            write_csv_atomic(out / "results.csv", collect(out, rows))

    monitor = progress.monitor(args.progress_minutes * 60.0)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        list(pool.map(one, todo))
    monitor.set()
    results = collect(out, rows)
    write_csv_atomic(out / "results.csv", results)
    if stopping["signal"] is not None:
        print(f"interrupted by signal {stopping['signal']}: {len(results)} finished rows kept in "
              f"{out / 'results.csv'}; rerun the same command to continue "
              f"(interrupted rows resume from their checkpoints)", file=sys.stderr)
        print(rest_of_batch(selected, out, args.jobs, args.ranks), file=sys.stderr)
        return 3
    if progress.failed:
        write_csv_atomic(out / "failed.csv", progress.failed)
        print(f"{len(progress.failed)} rows failed: see {out / 'failed.csv'}", file=sys.stderr)
        return 1
    if (out / "failed.csv").exists():
        os.replace(out / "failed.csv", out / "failed.previous.csv")
    print(f"{len(results)} results in {out / 'results.csv'}")
    return 0
