"""The plan of a batch: each row's command line and configuration, the checks of its
folder against the table, and the expected cost of the rows (the dry-run table)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

from analysis.errors import ParameterError
from powderpack import cost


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


def check_row_folders(rows: list[dict], out: Path):
    """Every row's folder lies directly inside ``out`` and is its own (after resolving
    links); otherwise ParameterError naming the row."""
    root, seen = out.resolve(), {}
    for row in rows:
        folder = (out / row["name"]).resolve()
        if folder.parent != root:
            raise ParameterError(f"row {row['name']!r}: its folder {folder} is not inside --out {root}")
        if folder in seen:
            raise ParameterError(f"rows {seen[folder]!r} and {row['name']!r} share the folder {folder}")
        seen[folder] = row["name"]


def collect(out: Path, rows: list[dict]) -> list[dict]:
    """The result.json of every finished row (an unreadable one is left out)."""
    results = []
    for row in rows:
        r = read_record(out / row["name"] / "result.json")
        if r is not None:
            results.append({**r, "name": row["name"]})
    return results


def read_record(path: Path) -> dict | None:
    """A run's JSON record (None: missing or unreadable)."""
    from powderpack.deposit.checkpoint import load_json

    try:
        return load_json(path) if path.exists() else None
    except ParameterError:
        return None


def set_aside_unreadable(rows: list[dict], out: Path) -> list[str]:
    """Move each unreadable result.json of ``rows`` to result.json.unreadable (the row then
    runs again from scratch); one line per row moved."""
    from powderpack.deposit.checkpoint import load_json

    moved = []
    for row in rows:
        f = out / row["name"] / "result.json"
        try:
            if f.exists():
                load_json(f)
        except ParameterError as exc:
            os.replace(f, f.with_name("result.json.unreadable"))
            moved.append(f"row {row['name']}: {exc}; moved to result.json.unreadable, the row runs again")
    return moved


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
        saved = read_record(run_dir / name)
        if saved is not None:    # an unreadable record: the row is rerun or fails naming it
            record = {**UNRECORDED_CHOICES, **config(saved)}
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
        ck = read_record(out / row["name"] / "checkpoint.json")    # unreadable: priced afresh
        if ck is not None and not (out / row["name"] / "result.json").exists():
            checkpoints[row["name"]] = ck
    rates = rates.with_runs(run for run in (
        cost.checkpointed_run(ck, setups[name], str((out / name).resolve()))
        for name, ck in checkpoints.items()) if run)
    for name, setup in setups.items():
        row_cost = cost.row_cost(setup, rates)
        if name in checkpoints:
            row_cost = cost.resumed_cost(row_cost, checkpoints[name])
        costs[name] = cost.refusal(row_cost) or row_cost    # a price past reason: not run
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
    print(f"to run: {len(todo_hours)} of {count(len(rows), 'row')}, {sum(todo_hours):.1f} core-hours expected "
          f"(at most {sum(c.core_hours_limit for c in costs.values() if not isinstance(c, str)):.1f} "
          f"for {every}); wall time about {cost.format_hours(wall)} "
          f"with {count(jobs, 'job')} x {count(ranks, 'rank')}", flush=True)


def count(n: int, noun: str) -> str:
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


