"""`powderpack forces`: the quasi-static normal force of two spheres against their separation."""
from __future__ import annotations

from pathlib import Path

from analysis.atomic_write import atomic_open
from analysis.errors import ParameterError
from powderpack.commands.law_options import (UM, add_law_options, law_from_args, material_from_args,
                                             positive_float, refuse_overwrite)


def add_parser(sub):
    p = sub.add_parser("forces", help="quasi-static normal force vs surface separation (CSV)")
    add_law_options(p)
    p.add_argument("--d1", type=positive_float("d1"), required=True, help="diameter 1 (um)")
    p.add_argument("--d2", type=positive_float("d2"), required=True, help="diameter 2 (um)")
    p.add_argument("--engine", choices=("numpy", "lammps"), default="numpy")
    p.add_argument("--csv", required=True, help="output file, columns h_m,fn_N")
    p.add_argument("--points", type=int, default=400, help="grid points (>= 400)")
    p.add_argument("--overwrite", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    from analysis.model import forces as npforces
    from powderpack.two_body import force_grid

    mat = material_from_args(args)
    law, _ = law_from_args(args, mat)
    if args.points < 400:
        raise ParameterError(f"--points={args.points} must be >= 400")
    out = Path(args.csv)
    refuse_overwrite(out, args.overwrite)
    d1, d2 = args.d1 * UM, args.d2 * UM
    h = force_grid(d1, d2, mat, args.points)
    if args.engine == "lammps":
        from powderpack.two_body import lammps_normal_force_curve
        h, fn = lammps_normal_force_curve(d1, d2, h, mat, law)
    else:
        # the same realised separations as the LAMMPS placement (x2 - (R1 + R2))
        h = (0.5 * (d1 + d2) + h) - 0.5 * (d1 + d2)
        # a quasi-static curve from afar: classic JKR on its loading branch, as in LAMMPS
        fn = npforces.normal_force(h, 0.5 * d1, 0.5 * d2, law.model, mat,
                                   vdw_contact=law.vdw_contact, adhesion=law.adhesion,
                                   noncontact=law.noncontact)
    fn = fn + 0.0    # no negative zeros in the table
    with atomic_open(out) as fh:
        np.savetxt(fh, np.column_stack([h, fn]), delimiter=",", header="h_m,fn_N", comments="",
                   fmt="%.17g")
    print(f"wrote {len(h)} points ({args.engine}, model {law.model}) to {out}")
    return 0
