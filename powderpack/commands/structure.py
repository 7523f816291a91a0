"""``powderpack structure``: contacts, radical Voronoi local packing fraction, g(r) and
tree-like motifs of the final state of run folders.

Usage::

    powderpack structure DIR [DIR ...] [--window 0.3 0.7] [--json] [--no-write]

For each run folder (``final.dump``, and ``result.json`` for D_max and the labels), over
the Eq. 11 window and over the whole bed (:func:`analysis.sample.structure.bed_structure`):
contacts per sphere Z (overlap xi > 0, the floor counted as one contact) and the van der
Waals partners (gap <= D_max), rattlers (Z <= 1), the local packing fraction of the radical
Voronoi cells (periodic in x and y, bounded by the floor and the top of the bed) for all
spheres and for fines and coarse (split at d50,3), g(x) with x = r / (R_i + R_j), and the
loop-free (tree-like) part of the contact network.  Writes ``structure.json`` into each
folder unless ``--no-write``; ``--json`` prints one object per run.  A folder that cannot
be measured (no final.dump, a bad dump) is named on stderr, the others are measured, and
the exit status is 2.
"""
from __future__ import annotations

import json
import sys

from analysis.errors import ParameterError

PROG = "powderpack structure"


def add_parser(subparsers):
    """Add the ``structure`` subcommand to an ``argparse`` subparsers object."""
    p = subparsers.add_parser("structure", help="coordination, Voronoi local Phi, g(r), motifs of runs",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("runs", metavar="DIR", nargs="+", help="run folder with final.dump (and result.json)")
    p.add_argument("--window", nargs=2, type=float, default=(0.3, 0.7), metavar=("LOW", "HIGH"),
                   help="Eq. 11 window as fractions of the bed height (default 0.3 0.7)")
    p.add_argument("--json", action="store_true", help="print one JSON object per run (a list)")
    p.add_argument("--no-write", action="store_true", help="do not write structure.json")
    p.set_defaults(func=run)
    return p


def _row(res) -> str:
    w, b = res["window"], res["whole_bed"]
    phi = res.get("phi_eq11")
    return (f"{res['run']:<44} {res['n_bed']:>5} {'' if phi is None else format(phi, '.3f'):>6} "
            f"{w['mean_coordination']:>5.2f} {w['mean_coordination_vdw']:>5.2f} "
            f"{w['rattler_fraction']:>5.3f} {w['voronoi_phi_mean']:>6.3f} {w['voronoi_phi_std']:>6.3f} "
            f"{w['size_classes']['fines']['voronoi_phi_mean']:>6.3f} "
            f"{w['size_classes']['coarse']['voronoi_phi_mean']:>6.3f} "
            f"{b['tree_like_fraction']:>5.3f} {res['motifs']['largest_tree']:>5}")


def run(args) -> int:
    """Execute ``powderpack structure``; returns the exit status (2 on bad input)."""
    from analysis.sample.structure import structure_of_run, write_structure

    lo, hi = args.window
    if not 0.0 <= lo < hi <= 1.0:
        print(f"{PROG}: error: --window {lo} {hi} must satisfy 0 <= LOW < HIGH <= 1", file=sys.stderr)
        return 2
    results, status = [], 0
    for run_dir in args.runs:
        try:
            res = structure_of_run(run_dir, window=(lo, hi))
        except ParameterError as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            status = 2
            continue
        if not args.no_write:
            write_structure(res, run_dir)
        results.append(res)
    if args.json:
        print(json.dumps(results, indent=1))
        return status
    if not results:
        return status
    print(f"{'run':<44} {'N':>5} {'Phi':>6} {'Z':>5} {'Z_vdW':>5} {'ratt':>5} {'phi_V':>6} "
          f"{'width':>6} {'fines':>6} {'coarse':>6} {'tree':>5} {'maxT':>5}")
    for res in results:
        print(_row(res))
    print("window of Eq. 11: Z (overlap > 0, floor counts), Z_vdW (gap <= D_max), ratt (Z <= 1), "
          "radical Voronoi local Phi mean and std, fines/coarse (split at d50,3); whole bed: "
          "tree = fraction outside the 2-core, maxT = largest loop-free tree")
    return status
