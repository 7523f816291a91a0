"""`powderpack restitution`: a head-on two-particle collision in LAMMPS against the model's e."""
from __future__ import annotations

import json

from powderpack.commands.law_options import (UM, add_law_options, law_from_args, material_from_args,
                                             positive_float)


def add_parser(sub):
    p = sub.add_parser("restitution", help="head-on two-particle collision in LAMMPS")
    add_law_options(p, default_model="none")
    p.add_argument("--d", type=positive_float("d"), required=True, help="diameter (um)")
    p.add_argument("--v", type=positive_float("v"), required=True, help="impact speed (m/s)")
    p.add_argument("--dt", type=positive_float("dt"), default=None,
                   help="time step (s); default T_col/50 of Eq. 13")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    from analysis.model import collision
    from powderpack.two_body import head_on_collision

    mat = material_from_args(args)
    law, e = law_from_args(args, mat)
    d, v = args.d * UM, args.v
    target = float(collision.head_on_restitution(law.damping_time_s, d / 2, d / 2, v, mat,
                                                 law.tension_damping))
    res = head_on_collision(d, v, mat, law, dt_s=args.dt, e_target=target)
    if args.json:
        print(json.dumps({"e_measured": res.e_measured, "e_target": target,
                          "damping_time_s": law.damping_time_s, "dt_s": res.dt_s,
                          "model": law.model, "d_um": args.d, "v_m_s": v}))
    else:
        print(f"d = {args.d} um, v = {v} m/s, model {law.model}, A_n = {law.damping_time_s:.6g} s "
              f"(e = {e} at 1 m/s, 10 um), dt = {res.dt_s:.4g} s")
        print(f"e measured (LAMMPS) = {res.e_measured:.6f}   e target (model ODE) = {target:.6f}   "
              f"relative difference {abs(res.e_measured - target) / target:.2e}")
    return 0
