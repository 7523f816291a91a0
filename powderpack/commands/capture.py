"""`powderpack capture`: two particles released at rest 20 nm apart, the time-step capture check."""
from __future__ import annotations

import json
import math

from analysis.errors import ParameterError
from powderpack.commands.law_options import (UM, add_law_options, law_from_args, material_from_args,
                                             positive_float)


def add_parser(sub):
    p = sub.add_parser("capture", help="two particles released at rest 20 nm apart")
    add_law_options(p)
    p.add_argument("--d1", type=positive_float("d1"), required=True, help="diameter 1 (um)")
    p.add_argument("--d2", type=positive_float("d2"), required=True, help="diameter 2 (um)")
    p.add_argument("--dt", type=positive_float("dt"), default=None,
                   help="time step (s); default: the Eq. 13 step of the smaller particle")
    p.add_argument("--gap-nm", type=positive_float("gap-nm"), default=20.0,
                   help="the gap they start at (nm), below the van der Waals cut-off D_max")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    from analysis.model import collision
    from powderpack.two_body import capture, eq13_time_step

    mat = material_from_args(args)
    law, _ = law_from_args(args, mat)
    if not args.gap_nm * 1e-9 < mat.d_max_m:    # beyond D_max nothing pulls them together
        raise ParameterError(f"gap-nm={args.gap_nm:g} must be below the van der Waals cut-off "
                             f"D_max = {mat.d_max_m * 1e9:g} nm")
    d1, d2 = args.d1 * UM, args.d2 * UM
    dt = args.dt if args.dt is not None else eq13_time_step(min(d1, d2), mat)
    a = capture(d1, d2, dt, mat, law, gap_m=args.gap_nm * 1e-9)
    b = capture(d1, d2, 0.5 * dt, mat, law, gap_m=args.gap_nm * 1e-9)
    eq = float(collision.equilibrium_overlap(d1 / 2, d2 / 2, collision.Aspects.of(law), mat))
    change = abs(a.final_overlap_m - b.final_overlap_m) / abs(b.final_overlap_m) if b.final_overlap_m else math.inf
    passed = bool(a.at_rest and b.at_rest and change < 0.01)
    # not at rest when the check stops following them: no verdict on the time step
    verdict = "PASS" if passed else "FAIL" if a.at_rest and b.at_rest else (
        f"NO VERDICT: still moving at the time cap ({max(a.sim_time_s, b.sim_time_s):.3g} s)")
    out = {"d1_um": args.d1, "d2_um": args.d2, "model": law.model, "dt_s": dt,
           "at_rest": a.at_rest, "at_rest_half_dt": b.at_rest, "time_to_rest_s": a.sim_time_s,
           "final_overlap_m": a.final_overlap_m, "final_overlap_half_dt_m": b.final_overlap_m,
           "relative_change": change, "equilibrium_overlap_m": eq, "passed": passed,
           "verdict": verdict}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"capture d1 = {args.d1} um, d2 = {args.d2} um, model {law.model}, dt = {dt:.4g} s")
        print(f"  at rest: {a.at_rest} after {a.sim_time_s:.3g} s; final overlap {a.final_overlap_m:.6g} m"
              f" (dt/2: {b.final_overlap_m:.6g} m, change {change:.2e});"
              f" static equilibrium {eq:.6g} m -> {verdict}")
    return 0 if passed else 1
