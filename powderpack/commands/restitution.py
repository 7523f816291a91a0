"""`powderpack restitution`: a head-on two-particle collision in LAMMPS against the model's e."""
from __future__ import annotations

import json
import math

from analysis.errors import ParameterError
from powderpack.commands.law_options import (UM, add_law_options, law_from_args, material_from_args,
                                             positive_float)

MAX_SPEED_M_S = 100.0    # far past the elastic limit of glass spheres; Eq. 2 has no meaning there
ADHESION_NEGLIGIBLE = 1e-2    # snap-in energy / impact energy below which Eq. 2 alone is the target


def add_parser(sub):
    p = sub.add_parser("restitution", help="head-on two-particle collision in LAMMPS")
    add_law_options(p, default_model="none")
    p.add_argument("--d", type=positive_float("d"), required=True, help="diameter (um)")
    p.add_argument("--v", type=positive_float("v"), required=True,
                   help=f"impact speed (m/s, at most {MAX_SPEED_M_S:g})")
    p.add_argument("--dt", type=positive_float("dt"), default=None,
                   help="time step (s); default T_col/50 of Eq. 13")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    from analysis.model import collision
    from powderpack.two_body import head_on_collision

    if args.v > MAX_SPEED_M_S:
        raise ParameterError(f"v={args.v:g} m/s is above {MAX_SPEED_M_S:g} m/s, where the elastic "
                             f"law of Eq. 2 has no meaning")
    mat = material_from_args(args)
    law, e = law_from_args(args, mat)
    d, v = args.d * UM, args.v
    adhesion = adhesion_share(d, v, law, mat)
    target = None if adhesion > ADHESION_NEGLIGIBLE else float(collision.head_on_restitution(
        law.damping_time_s, d / 2, d / 2, v, mat, law.tension_damping))
    res = head_on_collision(d, v, mat, law, dt_s=args.dt, e_target=target)
    if args.json:
        print(json.dumps({"e_measured": res.e_measured, "e_target": target,
                          "adhesion_to_impact_energy": adhesion,
                          "damping_time_s": law.damping_time_s, "dt_s": res.dt_s,
                          "model": law.model, "d_um": args.d, "v_m_s": v}))
        return 0
    print(f"d = {args.d} um, v = {v} m/s, model {law.model}, A_n = {law.damping_time_s:.6g} s "
          f"(e = {e} at 1 m/s, 10 um), dt = {res.dt_s:.4g} s")
    if target is None:
        print(f"e measured (LAMMPS) = {res.e_measured:.6f}   no model target: the snap-in energy is "
              f"{adhesion:.3g} times the impact's, and the target (the ODE of Eq. 2) leaves adhesion out")
    else:
        print(f"e measured (LAMMPS) = {res.e_measured:.6f}   e target (model ODE) = {target:.6f}   "
              f"relative difference {abs(res.e_measured - target) / target:.2e}")
    return 0


def adhesion_share(d_m: float, v_m_s: float, law, mat) -> float:
    """The snap-in energy of two spheres of diameter d over the kinetic energy of their
    head-on impact at v (reduced mass m/2); 0 without adhesion.  ``law``: a LawSettings
    (its adhesion and non-contact aspects) or a model name."""
    from analysis.model import collision

    contact = law if isinstance(law, str) else collision.Aspects.of(law)
    m_eff = mat.density_kg_m3 * math.pi / 6.0 * d_m ** 3 / 2.0
    return float(collision.snap_in_energy(d_m / 2, d_m / 2, contact, mat)) / (0.5 * m_eff * v_m_s ** 2)
