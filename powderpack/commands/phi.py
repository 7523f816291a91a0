"""``powderpack phi``: packing fraction of the last frame of a LAMMPS dump.

Usage::

    powderpack phi DUMP [--window 0.3 0.7] [--n-sub 2] [--z-floor-um 0] [--json]

Prints STUDY.md Eq. 11 (whole spheres whose centre lies in the window, mean and sample
standard deviation over the n_sub x n_sub lateral sub-boxes) and, beside it, the exact
solid fraction of the same slab (sphere parts inside it).  The dump must be written with
``dump ... custom ... id type radius x y z`` (any column order) in SI units.
"""
from __future__ import annotations

import json
import sys

import numpy as np

from analysis.material import ParameterError
from analysis.packing import phi_of_dump

PROG = "powderpack phi"


def add_parser(subparsers):
    """Add the ``phi`` subcommand to an ``argparse`` subparsers object; returns its parser."""
    p = subparsers.add_parser("phi", help="packing fraction (Eq. 11) of a LAMMPS dump",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("dump", metavar="DUMP", help="LAMMPS text dump (last frame is used)")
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
    p.add_argument("--json", action="store_true", help="print the result as JSON")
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


def run(args) -> int:
    """Execute ``powderpack phi``; returns the exit status (2 on bad input)."""
    try:
        res = phi_of_dump(args.dump, window=tuple(args.window), n_sub=args.n_sub,
                          z_floor_m=args.z_floor_um * 1e-6,
                          exclude_airborne=not args.include_airborne,
                          bed_frame=not args.floor_frame)
    except ParameterError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(_jsonable(res), indent=2))
        return 0
    e, x = res["eq11"], res["exact"]
    nb = args.n_sub * args.n_sub
    print(f"{res['path']}: step {res['step']}, {res['n_particles']} particles"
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
