"""The ``powderpack`` command line.  SI units inside; diameters in um at this edge.

Subcommands: forces, restitution, capture (the force law); psd, phi, contacts, run, batch
(depositions) and the analysis of their results.  Bad input: a message naming the value,
exit status 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from analysis.atomic_write import atomic_open
from analysis.material import (ADHESION_SCALING, DEFAULT_ADHESION_SCALING, GLASS_CSV, Material,
                               ParameterError, load_material, plain, scaled_material)

UM = 1e-6


class UsageError(ParameterError):
    pass


def positive_float(name):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}={text!r} is not a number")
        if not (value > 0 and math.isfinite(value)):
            raise argparse.ArgumentTypeError(f"{name}={text!r} must be a positive number")
        return value
    return parse


def add_switch_options(p: argparse.ArgumentParser, default_model: str | None = None):
    """--model, --tension-damping, ...: each switch of analysis.parameters with its choices,
    default and description; ``default_model`` replaces the model's default (None: keep)."""
    from analysis.parameters import SWITCHES

    for switch in SWITCHES:
        default = default_model if switch.name == "model" and default_model else switch.default
        p.add_argument(f"--{switch.option}", default=default, choices=switch.choices, help=switch.doc)


def add_law_options(p: argparse.ArgumentParser, default_model: str | None = None):
    """Options shared by every command that runs the force law."""
    add_switch_options(p, default_model)
    p.add_argument("--material", default=str(GLASS_CSV),
                   help="material table (parameter,symbol,value,unit), default data/glass.csv")
    p.add_argument("--stiffness-scale", type=positive_float("stiffness-scale"), default=1.0,
                   metavar="S", help="Y used = S Y (default 1: the material's Y)")
    p.add_argument("--adhesion-scaling", default=DEFAULT_ADHESION_SCALING, choices=ADHESION_SCALING,
                   help="how gamma, A_H and D_min follow S: none (kept), energy (gamma, A_H x S^(2/5)),"
                        " similar (gamma x S^(2/5), D_min x S^(-2/5), A_H from Eq. 10)")
    p.add_argument("--restitution", type=float, default=None, metavar="E",
                   help="coefficient of normal restitution e in (0, 1] at the reference impact "
                        "(1 m/s, two 10 um spheres) from which A_n is derived (default 0.9)")


def law_from_args(args, mat: Material):
    """(LawSettings, restitution e) from the common options; A_n from e (analysis.collision)."""
    from analysis import collision
    from powderpack.lammps_input import LawSettings

    e = collision.DEFAULT_RESTITUTION if args.restitution is None else args.restitution
    if not (0 < e <= 1):
        raise ParameterError(f"restitution e={plain(e)!r} must lie in (0, 1]")
    damping = collision.damping_time_from_restitution(
        e, collision.REFERENCE_DIAMETER_M / 2, collision.REFERENCE_VELOCITY_M_S, mat,
        args.tension_damping)
    law = LawSettings(model=args.model, damping_time_s=float(damping),
                      tension_damping=args.tension_damping, friction_normal=args.friction_normal,
                      tangential_form=args.tangential_form, vdw_contact=args.vdw_contact)
    return law, e


def material_from_args(args) -> Material:
    """The material file's constants with Y -> S Y and the adhesion scaled by the rule."""
    path = Path(args.material)
    if not path.exists():
        raise ParameterError(f"material file {path} does not exist")
    return scaled_material(load_material(path), args.stiffness_scale, args.adhesion_scaling)


def refuse_overwrite(path: Path, overwrite: bool):
    if path.exists() and not overwrite:
        raise ParameterError(f"{path} exists; not overwriting it (pass --overwrite)")


# ---------------------------------------------------------------- forces ----

def _forces_parser(sub):
    p = sub.add_parser("forces", help="quasi-static normal force vs surface separation (CSV)")
    add_law_options(p)
    p.add_argument("--d1", type=positive_float("d1"), required=True, help="diameter 1 (um)")
    p.add_argument("--d2", type=positive_float("d2"), required=True, help="diameter 2 (um)")
    p.add_argument("--engine", choices=("numpy", "lammps"), default="numpy")
    p.add_argument("--csv", required=True, help="output file, columns h_m,fn_N")
    p.add_argument("--points", type=int, default=400, help="grid points (>= 400)")
    p.add_argument("--overwrite", action="store_true")
    p.set_defaults(func=_forces_run)


def _forces_run(args) -> int:
    import numpy as np

    from analysis import forces as npforces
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
        fn = npforces.normal_force(h, 0.5 * d1, 0.5 * d2, law.model, mat,
                                   vdw_contact=law.vdw_contact)
    fn = fn + 0.0    # no negative zeros in the table
    with atomic_open(out) as fh:
        np.savetxt(fh, np.column_stack([h, fn]), delimiter=",", header="h_m,fn_N", comments="",
                   fmt="%.17g")
    print(f"wrote {len(h)} points ({args.engine}, model {law.model}) to {out}")
    return 0


# ----------------------------------------------------------- restitution ----

def _restitution_parser(sub):
    p = sub.add_parser("restitution", help="head-on two-particle collision in LAMMPS")
    add_law_options(p, default_model="none")
    p.add_argument("--d", type=positive_float("d"), required=True, help="diameter (um)")
    p.add_argument("--v", type=positive_float("v"), required=True, help="impact speed (m/s)")
    p.add_argument("--dt", type=positive_float("dt"), default=None,
                   help="time step (s); default T_col/50 of Eq. 13")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_restitution_run)


def _restitution_run(args) -> int:
    from analysis import collision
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


# --------------------------------------------------------------- capture ----

def _capture_parser(sub):
    p = sub.add_parser("capture", help="two particles released at rest 20 nm apart")
    add_law_options(p)
    p.add_argument("--d1", type=positive_float("d1"), required=True, help="diameter 1 (um)")
    p.add_argument("--d2", type=positive_float("d2"), required=True, help="diameter 2 (um)")
    p.add_argument("--dt", type=positive_float("dt"), default=None,
                   help="time step (s); default: the Eq. 13 step of the smaller particle")
    p.add_argument("--gap-nm", type=positive_float("gap-nm"), default=20.0)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_capture_run)


def _capture_run(args) -> int:
    from analysis import collision
    from powderpack.two_body import capture, eq13_time_step

    mat = material_from_args(args)
    law, _ = law_from_args(args, mat)
    d1, d2 = args.d1 * UM, args.d2 * UM
    dt = args.dt if args.dt is not None else eq13_time_step(min(d1, d2), mat)
    a = capture(d1, d2, dt, mat, law, gap_m=args.gap_nm * 1e-9)
    b = capture(d1, d2, 0.5 * dt, mat, law, gap_m=args.gap_nm * 1e-9)
    eq = float(collision.equilibrium_overlap(d1 / 2, d2 / 2, law.model, mat))
    change = abs(a.final_overlap_m - b.final_overlap_m) / abs(b.final_overlap_m) if b.final_overlap_m else math.inf
    passed = bool(a.at_rest and b.at_rest and change < 0.01)
    out = {"d1_um": args.d1, "d2_um": args.d2, "model": law.model, "dt_s": dt,
           "at_rest": a.at_rest, "at_rest_half_dt": b.at_rest, "time_to_rest_s": a.sim_time_s,
           "final_overlap_m": a.final_overlap_m, "final_overlap_half_dt_m": b.final_overlap_m,
           "relative_change": change, "equilibrium_overlap_m": eq, "passed": passed}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"capture d1 = {args.d1} um, d2 = {args.d2} um, model {law.model}, dt = {dt:.4g} s")
        print(f"  at rest: {a.at_rest} after {a.sim_time_s:.3g} s; final overlap {a.final_overlap_m:.6g} m"
              f" (dt/2: {b.final_overlap_m:.6g} m, change {change:.2e});"
              f" static equilibrium {eq:.6g} m -> {'PASS' if passed else 'FAIL'}")
    return 0 if passed else 1


# ------------------------------------------------------------------ main ----

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="powderpack", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    _forces_parser(sub)
    _restitution_parser(sub)
    _capture_parser(sub)
    import importlib

    for name in ("psd", "phi", "contacts", "run", "batch", "table", "fit", "particles", "remeasure",
                 "structure"):
        importlib.import_module(f"powderpack.commands.{name}").add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        print(f"powderpack {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
