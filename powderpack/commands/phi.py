"""``powderpack phi``: packing fraction of the last frame of LAMMPS dumps.

Usage::

    powderpack phi DUMP [DUMP ...] [--window 0.3 0.7] [--n-sub 2] [--z-floor-um 0]
                   [--dt-s DT] [--json]

Prints STUDY.md Eq. 11 (whole spheres whose centre lies in the window, mean and sample
standard deviation over the n_sub x n_sub lateral sub-boxes) and, beside it, the exact
solid fraction of the same slab (sphere parts inside it).  The dump must be written with
``dump ... custom ... id type radius x y z`` (any column order) in SI units.

With several dumps (e.g. a run's ``snapshots/snap_*.dump``) it prints one row per dump:
Phi over time.  The time is step x dt, with dt from ``--dt-s`` or from the run folder's
``result.json`` or ``checkpoint.json`` (the dump's folder or the one above it); a run
keeps one dt and counts steps on across resumes.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from analysis.errors import ParameterError
from analysis.sample.packing import phi_of_dump

PROG = "powderpack phi"


def add_parser(subparsers):
    """Add the ``phi`` subcommand to an ``argparse`` subparsers object; returns its parser."""
    p = subparsers.add_parser("phi", help="packing fraction (Eq. 11) of LAMMPS dumps",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("dumps", metavar="DUMP", nargs="+",
                   help="LAMMPS text dump (last frame is used); several: one row each")
    p.add_argument("--window", nargs=2, type=float, default=(0.3, 0.7),
                   metavar=("LOW", "HIGH"),
                   help="slab as fractions of the bed height z_max (default 0.3 0.7)")
    p.add_argument("--n-sub", type=int, default=2,
                   help="sub-boxes per lateral direction for the std (default 2: 4 boxes)")
    p.add_argument("--z-floor-um", type=float, default=0.0,
                   help="floor height in um (default 0)")
    p.add_argument("--include-airborne", action="store_true",
                   help="count particles in flight above the bed too (default: left out, "
                        "so that a bouncing particle does not set z_max)")
    p.add_argument("--floor-frame", action="store_true",
                   help="measure heights from the floor even when the whole bed hovers "
                        "above it (default: from the bed's own bottom, see bed_lift)")
    p.add_argument("--dt-s", type=float, default=None,
                   help="time step in s, for the time of each dump (default: dt_s of the "
                        "run folder's result.json or checkpoint.json, if there is one)")
    p.add_argument("--json", action="store_true",
                   help="print the result as JSON (a list with several dumps)")
    p.set_defaults(func=run)
    return p


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None  # e.g. the std of a single sub-box; JSON has no NaN
    return obj


def run_time_step_s(dump_path) -> float | None:
    """dt_s (s) of the run a dump belongs to: from result.json or checkpoint.json in the
    dump's folder or the folder above it (a run's snapshots/); None if there is none."""
    here = Path(dump_path).resolve().parent
    for folder in (here, here.parent):
        for name in ("result.json", "checkpoint.json"):
            f = folder / name
            if f.is_file():
                try:
                    dt = json.loads(f.read_text()).get("dt_s")
                except (OSError, ValueError, AttributeError):
                    continue
                if isinstance(dt, (int, float)) and dt > 0:
                    return float(dt)
    return None


def _print_series(results: list) -> None:
    """One row per dump: Phi over time."""
    print(f"{'dump':<28} {'step':>10} {'t (ms)':>8} {'Eq. 11':>15} {'slab':>15} "
          f"{'z_max (um)':>10} {'lift (nm)':>9} {'contacts':>8} {'floor':>5} {'flight':>6}")
    for res in results:
        e, x = res["eq11"], res["exact"]
        name = res["path"] if len(res["path"]) <= 28 else "..." + res["path"][-25:]
        t = "" if res["time_s"] is None else f"{res['time_s'] * 1e3:.3f}"
        print(f"{name:<28} {res['step']:>10} {t:>8} {e['phi_mean']:>7.4f} +- {e['phi_std']:.3f} "
              f"{x['phi_mean']:>7.4f} +- {x['phi_std']:.3f} {e['z_max_m'] * 1e6:>10.2f} "
              f"{res['bed_lift_m'] * 1e9:>9.1f} {res['n_contacts']:>8} {res['n_floor_contacts']:>5} "
              f"{res['n_airborne']:>6}")


def run(args) -> int:
    """Execute ``powderpack phi``; returns the exit status (2 on bad input)."""
    if args.dt_s is not None and not (args.dt_s > 0 and math.isfinite(args.dt_s)):
        print(f"{PROG}: error: --dt-s {args.dt_s} must be a time step > 0 s", file=sys.stderr)
        return 2
    results = []
    try:
        for path in args.dumps:
            res = phi_of_dump(path, window=tuple(args.window), n_sub=args.n_sub,
                              z_floor_m=args.z_floor_um * 1e-6,
                              exclude_airborne=not args.include_airborne,
                              bed_frame=not args.floor_frame)
            dt = args.dt_s if args.dt_s is not None else run_time_step_s(path)
            res["time_s"] = None if dt is None else res["step"] * dt
            results.append(res)
    except ParameterError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    if len(results) > 1:
        if args.json:
            print(json.dumps(_jsonable(results), indent=2))
        else:
            _print_series(results)
        return 0
    res = results[0]
    if args.json:
        print(json.dumps(_jsonable(res), indent=2))
        return 0
    e, x = res["eq11"], res["exact"]
    nb = args.n_sub * args.n_sub
    when = "" if res["time_s"] is None else f" (t = {res['time_s'] * 1e3:.4g} ms)"
    print(f"{res['path']}: step {res['step']}{when}, {res['n_particles']} particles"
          + (f", {res['n_airborne']} in flight left out (top of all: "
             f"{res['z_top_all_m'] * 1e6:.4g} um)" if res["n_airborne"] else ""))
    print(f"{res['n_contacts']} sphere-sphere contacts; {res['n_floor_contacts']} particles touch the floor"
          + (f"; the bed hovers {res['bed_lift_m'] * 1e9:.4g} nm above it (heights from its "
             f"own bottom)" if res["bed_lift_m"] > 0 else ""))
    print(f"bed top z_max = {e['z_max_m'] * 1e6:.4g} um, window "
          f"{e['h_lower_m'] * 1e6:.4g}-{e['h_upper_m'] * 1e6:.4g} um")
    print(f"Eq. 11 (whole spheres, centre in window): phi = {e['phi_mean']:.4f} "
          f"+- {e['phi_std']:.4f} (std over {nb} boxes), {e['n_in_window']} particles")
    print(f"exact slab (sphere parts in window):      phi = {x['phi_mean']:.4f} "
          f"+- {x['phi_std']:.4f} (std over {nb} boxes)")
    return 0
