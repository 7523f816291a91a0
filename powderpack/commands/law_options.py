"""Options of the commands that run the force law (forces, restitution, capture) and the
switches that `run` shares with them: every switch comes from analysis.model.parameters."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from analysis.errors import ParameterError, plain
from analysis.model.material import (ADHESION_SCALING, DEFAULT_ADHESION_SCALING, Material,
                                     load_material, scaled_material)
from analysis.paths import GLASS_CSV

UM = 1e-6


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
    """--variant, --model, --tension-damping, ...: each switch of analysis.model.parameters with
    its choices and description; the switches a variant sets default to None (the variant's
    value, see `switches_from_args`); ``default_model`` replaces the model's default."""
    from analysis.model.parameters import SWITCHES
    from analysis.model.variants import DEFAULT_VARIANT, VARIANT_SWITCHES, VARIANTS

    p.add_argument("--variant", default=DEFAULT_VARIANT, choices=tuple(VARIANTS),
                   help=f"named reading of the open switches (docs/model.md); default {DEFAULT_VARIANT}")
    for switch in SWITCHES:
        if switch.name in VARIANT_SWITCHES:
            p.add_argument(f"--{switch.option}", default=None, choices=switch.choices,
                           help=f"{switch.doc} (default: the variant's)")
        else:
            p.add_argument(f"--{switch.option}", default=default_model or switch.default,
                           choices=switch.choices, help=switch.doc)


def switches_from_args(args) -> dict[str, str]:
    """{switch name: value} of the options: the variant's, with the explicit ones instead."""
    from analysis.model.variants import VARIANT_SWITCHES, resolve_switches

    return resolve_switches(args.variant, {name: getattr(args, name) for name in VARIANT_SWITCHES})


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
    """(LawSettings, restitution e) from the common options; A_n from e (analysis.model.collision)."""
    from analysis.model import collision
    from powderpack.lammps_input import LawSettings

    e = collision.DEFAULT_RESTITUTION if args.restitution is None else args.restitution
    if not (0 < e <= 1):
        raise ParameterError(f"restitution e={plain(e)!r} must lie in (0, 1]")
    switches = switches_from_args(args)
    damping = collision.damping_time_from_restitution(
        e, collision.REFERENCE_DIAMETER_M / 2, collision.REFERENCE_VELOCITY_M_S, mat,
        switches["tension_damping"])
    law = LawSettings(model=args.model, damping_time_s=float(damping), **switches)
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
