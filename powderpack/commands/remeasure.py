"""``powderpack remeasure DIR [DIR ...]``: measure finished runs again with the current
definition of the packing fraction (``analysis.sample.packing.bed_packing``), from their
``final.dump``.

A DIR is a run folder (``result.json`` + ``final.dump``) or a results folder holding run
folders; for a results folder its ``results.csv`` is rebuilt afterwards (same rows, same
order).  Nothing is lost: a value that changes is kept under ``measured_before`` in
``result.json`` (the first time only, so the run's own measurement survives any number of
remeasures), with the code version that measured it, and the new values carry
``remeasured_by`` (code version and date).  Used when a measure changes: for instance,
particles in flight above the bed do not set z_max.

With ``--table TABLE`` the records of a results folder that carry no adhesion number
(written before it was recorded) get it from their row of TABLE: the row's set-up is built
again (no deposition; ``powderpack.deposit.record``'s own function gives the keys) and must
reproduce the record's particle count and column height, else the row is refused by name.
"""
from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

from analysis.atomic_write import write_json_atomic
from analysis.errors import ParameterError
from analysis.sample.packing import phi_of_dump

PROG = "powderpack remeasure"
MEASURED = ("phi_mean", "phi_std", "phi_exact_mean", "phi_exact_std", "z_max_m")


def add_parser(sub):
    p = sub.add_parser("remeasure", help="measure finished runs again from their final.dump",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run folder or results folder")
    p.add_argument("--dry-run", action="store_true", help="print the changes, write nothing")
    p.add_argument("--table", default=None, metavar="TABLE",
                   help="fill in the adhesion numbers of records without them from their rows "
                        "of this batch table (the table the results folder was run from)")
    p.set_defaults(func=run)
    return p


def remeasure_run(run_dir: Path, version: str, dry_run: bool = False) -> dict:
    """Measure one finished run again; returns {"name", "changed", "old", "new", "n_airborne"}."""
    res_file, dump = run_dir / "result.json", run_dir / "final.dump"
    if not res_file.exists() or not dump.exists():
        raise ParameterError(f"{run_dir}: not a finished run (needs result.json and final.dump)")
    result = json.loads(res_file.read_text())
    ph = phi_of_dump(dump)
    new = {"phi_mean": ph["eq11"]["phi_mean"], "phi_std": ph["eq11"]["phi_std"],
           "phi_exact_mean": ph["exact"]["phi_mean"], "phi_exact_std": ph["exact"]["phi_std"],
           "z_max_m": ph["eq11"]["z_max_m"]}
    new = {k: float(v) for k, v in new.items()}
    old = {k: result.get(k) for k in MEASURED}
    changed = any(old[k] is None or abs(float(old[k]) - new[k]) > 1e-12 * max(1.0, abs(new[k]))
                  for k in MEASURED)
    out = {"name": run_dir.name, "changed": changed, "old": old, "new": new,
           "n_airborne": ph["n_airborne"]}
    if dry_run or (not changed and result.get("n_airborne") == ph["n_airborne"]):
        return out
    if changed:
        result.setdefault("measured_before", dict(old, code_version=result.get("code_version")))
        result.update(new)
    result.update(n_airborne=ph["n_airborne"], z_top_all_m=float(ph["z_top_all_m"]),
                  remeasured_by=f"{version} {time.strftime('%Y-%m-%d')}")
    write_json_atomic(res_file, result)
    return out


ADHESION_KEYS = ("adhesion_number", "adhesion_number_material", "impact_speed_m_s")


def fill_adhesion_numbers(run_dir: Path, row: dict, version: str, dry_run: bool = False) -> dict | None:
    """The adhesion keys of a record that lacks them, from the set-up of its table row
    (None: the record has them); ParameterError when the set-up does not reproduce the
    record's particle count and column height."""
    from powderpack.batch.plan import row_config
    from powderpack.deposit import prepare
    from powderpack.deposit.record import adhesion_keys

    res_file = run_dir / "result.json"
    result = json.loads(res_file.read_text())
    if result.get("adhesion_number_material") is not None:
        return None
    s = prepare(row_config(row), log=lambda *a: None)
    n = len(s.diameters_m)
    same = (n == result.get("n_particles")
            and abs(s.fill_height_m - float(result.get("fill_height_m", "nan"))) <= 1e-12 * s.fill_height_m)
    if not same:
        raise ParameterError(f"{run_dir}: row {row['name']} of the table sets up {n} particles "
                             f"in a column of {s.fill_height_m:.6g} m, the record holds "
                             f"{result.get('n_particles')} in {result.get('fill_height_m')}: "
                             "not the run of this row")
    keys = {k: float(v) for k, v in adhesion_keys(s).items()}
    if not dry_run:
        result.update(keys, remeasured_by=f"{version} {time.strftime('%Y-%m-%d')}")
        write_json_atomic(res_file, result)
    return keys


def rebuild_results_csv(results_dir: Path):
    """Rewrite results_dir/results.csv from the run folders' result.json files, keeping the
    rows and their order: a batch table by its ``name`` column (``batch.collect``), a
    table without one (YADE's) from the sorted folders, as yade_scripts/deposit.py
    collects it (no names, no ``phi_history``)."""
    from analysis.atomic_write import write_csv_atomic
    from powderpack.commands.batch import collect

    table = results_dir / "results.csv"
    names = None
    if table.exists():
        with open(table, newline="") as fh:
            reader = csv.DictReader(fh)
            if "name" in (reader.fieldnames or []):
                names = [row["name"] for row in reader]
    if names is not None:
        records = collect(results_dir, [{"name": n} for n in names])
    else:
        records = [json.loads((p / "result.json").read_text()) for p in sorted(results_dir.iterdir())
                   if (p / "result.json").exists()]
        for r in records:
            r.pop("phi_history", None)
    if records:
        write_csv_atomic(table, records)


def read_rows(table: Path) -> dict:
    """{row name: row} of a batch table."""
    from powderpack.batch.table import read_table

    return {r["name"]: r for r in read_table(table, ())}


def _fill_from_table(runs: list[Path], table: Path, version: str, dry_run: bool):
    """fill_adhesion_numbers for each run named by a row of ``table``, printing each fill."""
    rows = read_rows(table)
    for r in runs:
        if r.name in rows:
            keys = fill_adhesion_numbers(r, rows[r.name], version, dry_run)
            if keys is not None:
                print(f"{r}: Ad = {keys['adhesion_number_material']:.4g} (material), "
                      f"{keys['adhesion_number']:.4g} (as used), U = {keys['impact_speed_m_s']:.4g} m/s")


def run(args) -> int:
    from powderpack.deposit import code_version

    version = code_version()
    try:
        for d in map(Path, args.dirs):
            if not d.is_dir():
                raise ParameterError(f"{d}: no such folder")
            single = (d / "result.json").exists()
            runs = [d] if single else sorted(p for p in d.iterdir() if (p / "result.json").exists())
            if not runs:
                raise ParameterError(f"{d}: holds no finished run (no */result.json)")
            for r in runs:
                ch = remeasure_run(r, version, args.dry_run)
                o, n = ch["old"], ch["new"]
                tag = "changed" if ch["changed"] else "same"
                print(f"{r}: {tag}; {ch['n_airborne']} in flight; Eq. 11 "
                      f"{(o['phi_mean'] or float('nan')):.4f} -> {n['phi_mean']:.4f}, exact "
                      f"{(o['phi_exact_mean'] or float('nan')):.4f} -> {n['phi_exact_mean']:.4f}")
            if args.table:
                _fill_from_table(runs, Path(args.table), version, args.dry_run)
            if not single and not args.dry_run:
                rebuild_results_csv(d)
    except ParameterError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    return 0
