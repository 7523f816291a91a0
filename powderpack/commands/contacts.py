"""``powderpack contacts``: the contact network of LAMMPS dumps, and how it changes.

Usage::

    powderpack contacts DUMP [DUMP ...] [--json]

For the last frame of each dump, in the order given (e.g. a run's
``snapshots/snap_*.dump``): the number of sphere-sphere contacts (surface gap at most
1e-3 of the smaller radius, adhesive overlaps included), the contacts made and broken
since the dump before (particles matched by atom ID) and the mean shift of all particles,
the motion of a rigid cake.  A network that no longer changes is the frozen-contacts
relaxation criterion of ``powderpack run`` (docs/protocol.md).
"""
from __future__ import annotations

import json
import sys

from analysis.errors import ParameterError
from analysis.sample.packing import contacts_of_dumps

PROG = "powderpack contacts"


def add_parser(subparsers):
    p = subparsers.add_parser("contacts", help="contact network of dumps, and its changes",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("dumps", metavar="DUMP", nargs="+", help="LAMMPS text dumps with id radius x y z")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=run)
    return p


def run(args) -> int:
    try:
        rows = contacts_of_dumps(args.dumps)
    except (ParameterError, OSError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'dump':<40} {'step':>10} {'contacts':>8} {'made':>5} {'broken':>6}  mean shift (um)")
    for r in rows:
        name = r["path"] if len(r["path"]) <= 40 else "..." + r["path"][-37:]
        if r["made"] is None:
            print(f"{name:<40} {r['step']:>10} {r['n_contacts']:>8} {'':>5} {'':>6}")
        else:
            shift = ", ".join(f"{v * 1e6:+.3f}" for v in r["mean_shift_m"])
            print(f"{name:<40} {r['step']:>10} {r['n_contacts']:>8} {r['made']:>5} {r['broken']:>6}  ({shift})")
    return 0
