"""`powderpack run`: one deposition (see powderpack.deposit)."""
from __future__ import annotations

import functools
import json
from pathlib import Path

from analysis.errors import ParameterError
from analysis.model.parameters import SWITCHES


@functools.lru_cache(maxsize=None)
def sample_names() -> tuple[str, ...]:
    """The samples of data/samples.csv."""
    from analysis.sample.psd import load_samples

    return tuple(load_samples().index)


@functools.lru_cache(maxsize=None)
def preset_names() -> tuple[str, ...]:
    """The presets of powderpack.deposit.PRESETS."""
    from powderpack.deposit import PRESETS

    return tuple(PRESETS)


# option name -> (type, help); shared with `batch`, whose table columns are these names
RUN_OPTIONS = {
    "sample": (str, "a sample of data/samples.csv"),
    "psd-file": (str, "a PSD table (CSV: d_um with q3 or Q3) instead of a sample"),
    "diameter-um": (float, "a bed of one size (um) instead of a sample"),
    "preset": (str, "run settings besides the physics (powderpack.deposit.PRESETS)"),
    "seed": (int, "random seed of sizes and placement"),
    "stiffness-scale": (float, "Y used = scale * Y (overrides the preset)"),
    "adhesion-scaling": (str, "how gamma, A_H, D_min follow the stiffness scale S: none | energy "
                              "(gamma, A_H x S^(2/5)) | similar (gamma x S^(2/5), D_min x "
                              "S^(-2/5), A_H from Eq. 10)"),
    "box-factor": (float, "Lx = Ly = factor * <d> (overrides the preset)"),
    "bed-depth-factor": (float, "settled bed deeper than factor * <d> (overrides the preset)"),
    "restitution": (float, "e at the reference impact (1 m/s, 10 um), sets A_n"),
    "variant": (str, "named reading of the open switches (analysis.model.variants); the "
                     "switch columns override it"),
    **{switch.option: (str, switch.doc) for switch in SWITCHES},
    "material": (str, "material table (parameter,symbol,value,unit); default data/glass.csv"),
    "d-cut-um": (float, "lower truncation of the PSD (um); default d1"),
    "psd-shape": (str, "exact (the four published numbers, may be U-shaped) | unimodal "
                       "(single-peaked, misses <d> by 0.5-3.3 %%)"),
    "time-limit-s": (float, "simulated-time limit (s); default: the preset's fall times"),
    "time-limit-falls": (float, "simulated-time limit in free-fall times of the column top "
                                "(default 5 for quick, 20 for paper); not with --time-limit-s"),
    "release-velocity": (str, "every particle's downward speed at t = 0 (m/s; default 0, the "
                              "release from rest), or 'terminal': each particle at its own "
                              "terminal speed in the air (needs --air-drag)"),
    "phi0": (float, "the column's initial filling, in (0, 0.45]; default the preset's 0.2"),
    "air-drag": (str, "drag of still air on every particle: off | stokes | schiller-naumann "
                      "(buoyancy in the gravity)"),
    "air-file": (str, "the air's table (parameter,symbol,value,unit: mu_a, rho_a); default "
                      "data/air.csv"),
    "ke-relative": (float, "relaxed when E_kin < value * N m g <d>"),
    "dt-s": (float, "force this time step (s)"),
}


TERMINAL = "terminal"    # --release-velocity terminal: each particle at its own terminal speed


def release_velocity(text: str):
    """--release-velocity: a speed (m/s, float; checked by RunConfig.validate) or 'terminal'."""
    if text == TERMINAL:
        return TERMINAL
    try:
        return float(text)
    except ValueError:
        raise ParameterError(f"release_velocity={text!r} is neither a speed (m/s) nor "
                             f"'{TERMINAL}'") from None


def add_run_options(p, required_sample=False):
    from analysis.model.drag import AIR_DRAG_LAWS
    from analysis.model.material import ADHESION_SCALING, DEFAULT_ADHESION_SCALING
    from analysis.sample.psd import PSD_SHAPES
    from powderpack.commands.law_options import add_switch_options
    from powderpack.deposit import RunConfig

    src = p.add_mutually_exclusive_group(required=required_sample)
    src.add_argument("--sample", choices=sample_names(), help=RUN_OPTIONS["sample"][1])
    src.add_argument("--psd-file", help=RUN_OPTIONS["psd-file"][1])
    src.add_argument("--diameter-um", type=float, default=None, help=RUN_OPTIONS["diameter-um"][1])
    add_switch_options(p)
    p.add_argument("--preset", choices=preset_names(), default=RunConfig.preset,
                   help=RUN_OPTIONS["preset"][1])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--material", default=None, help=RUN_OPTIONS["material"][1])
    p.add_argument("--adhesion-scaling", choices=ADHESION_SCALING, default=DEFAULT_ADHESION_SCALING,
                   help=RUN_OPTIONS["adhesion-scaling"][1])
    p.add_argument("--psd-shape", choices=tuple(PSD_SHAPES), default="exact",
                   help=RUN_OPTIONS["psd-shape"][1])
    p.add_argument("--release-velocity", type=release_velocity, default=0.0,
                   help=RUN_OPTIONS["release-velocity"][1])
    p.add_argument("--air-drag", choices=AIR_DRAG_LAWS, default="off", help=RUN_OPTIONS["air-drag"][1])
    p.add_argument("--air-file", default=None, help=RUN_OPTIONS["air-file"][1])
    p.add_argument("--force-dt", action="store_true",
                   help="accept a --dt-s above T_col/20 of the smallest pair (unsafe)")
    for name in ("stiffness-scale", "box-factor", "bed-depth-factor", "restitution", "d-cut-um",
                 "time-limit-s", "time-limit-falls", "ke-relative", "dt-s", "phi0"):
        p.add_argument(f"--{name}", type=float, default=None, help=RUN_OPTIONS[name][1])


def config_from_args(args):
    from analysis.model import collision
    from analysis.model.material import GLASS, load_material
    from powderpack.commands.law_options import switches_from_args
    from powderpack.deposit import RunConfig

    if args.sample is None and args.psd_file is None and args.diameter_um is None:
        raise ParameterError(f"give --sample {{{','.join(sample_names())}}}, --psd-file FILE "
                             "or --diameter-um D")
    if args.material is not None and not Path(args.material).is_file():
        raise ParameterError(f"material file {args.material} does not exist")
    material = GLASS if args.material is None else load_material(args.material)
    return RunConfig(material=material, material_file=args.material, variant=args.variant,
        **switches_from_args(args), adhesion_scaling=args.adhesion_scaling,
        sample=args.sample, psd_file=args.psd_file, diameter_um=args.diameter_um,
        model=args.model, preset=args.preset,
        seed=args.seed, stiffness_scale=args.stiffness_scale, box_factor=args.box_factor,
        bed_depth_factor=args.bed_depth_factor,
        restitution=collision.DEFAULT_RESTITUTION if args.restitution is None else args.restitution,
        d_cut_um=args.d_cut_um, psd_shape=args.psd_shape, time_limit_s=args.time_limit_s,
        time_limit_falls=args.time_limit_falls,
        ke_relative=args.ke_relative, phi0=args.phi0, air_drag=args.air_drag, air_file=args.air_file,
        release_velocity_m_s=0.0 if args.release_velocity == TERMINAL else args.release_velocity,
        release_terminal=args.release_velocity == TERMINAL,
        dt_s=args.dt_s, force_dt=bool(getattr(args, "force_dt", False)))


def add_parser(sub):
    p = sub.add_parser("run", help="one deposition under gravity (LAMMPS)")
    add_run_options(p)
    p.add_argument("--out", default=None, help="output folder (default runs/<sample>_<model>_<preset>_s<seed>)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--resume", metavar="DIR", default=None,
                   help="continue the interrupted run in DIR from its checkpoint (other options "
                        "ignored, except --time-limit-s or --time-limit-falls, which replaces "
                        "its time limit)")
    p.add_argument("--checkpoint-minutes", type=float, default=10.0,
                   help="write a checkpoint every this many minutes of wall time (default 10)")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys

    from powderpack import deposit
    from powderpack.deposit.setup import source_name

    if args.checkpoint_minutes <= 0:
        raise ParameterError(f"--checkpoint-minutes={args.checkpoint_minutes} must be > 0")
    if args.resume:
        cfg, out = None, Path(args.resume)
    else:
        cfg = config_from_args(args)
        cfg.validate()
        name = f"{source_name(cfg)}_{cfg.model.replace('+', '')}_{cfg.preset}_s{cfg.seed}"
        out = Path(args.out) if args.out else Path("runs") / name
        if (out / "checkpoint.json").exists():
            raise ParameterError(f"{out} holds an interrupted run: continue it with --resume {out}")
    try:
        result = deposit.run(cfg, out, progress=not args.no_progress, resume=bool(args.resume),
                             checkpoint_minutes=args.checkpoint_minutes,
                             time_limit_s=args.time_limit_s if args.resume else None,
                             time_limit_falls=args.time_limit_falls if args.resume else None)
    except deposit.Interrupted as exc:
        print(f"powderpack run: interrupted: {exc}", file=sys.stderr)
        return 3
    if not result:    # an MPI rank other than 0: rank 0 reports
        return 0
    keys = ("sample", "model", "preset", "n_particles", "phi_mean", "phi_std", "phi_exact_mean",
            "relaxed", "sim_time_s", "steps", "dt_s", "dt_eq13_s", "dt_capture_s", "dt_damping_s", "adhesion_number", "impact_speed_m_s", "wall_s", "core_s")
    print(json.dumps({k: result[k] for k in keys}, indent=1))
    print(f"results in {out}")
    return 0
