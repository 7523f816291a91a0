"""`powderpack particles`: the particles of a run, without running LAMMPS.

Writes OUT/particles.data (the LAMMPS data file `powderpack run` starts from: the same
sizes and positions for the same sample, preset and seed) and OUT/params.json (the
material with the stiffness actually used, dt, box, fall time and the relaxation
settings), so that another engine (yade_scripts/deposit.py) can deposit the very same
particles.  Default model: none (set I), whose dt is the Eq. 13 step.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from analysis.errors import ParameterError


def add_parser(sub):
    from powderpack.commands.run import add_run_options

    p = sub.add_parser("particles", help="write a run's particles.data + params.json (no LAMMPS)")
    add_run_options(p, required_sample=False)
    p.set_defaults(model="none")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=run)


def params_of(s) -> dict:
    """Everything another engine needs to repeat the deposition of Setup s (SI units)."""
    from powderpack import deposit

    mat, preset = s.material, s.preset
    return {
        "sample": s.config.sample, "psd_file": s.config.psd_file, "seed": int(s.config.seed),
        "preset": s.config.preset, "model": s.config.model,
        "n_particles": int(len(s.diameters_m)), "mean_d_m": s.mean_d_m, "box_lx_m": s.lx_m,
        "fill_height_m": s.fill_height_m, "fall_time_s": s.fall_time_s,
        "dt_s": s.dt_s, "dt_eq13_s": s.dt_eq13_s, "stiffness_scale": preset.stiffness_scale,
        "restitution": s.config.restitution, "damping_time_s": s.law.damping_time_s,
        "ke_relative": preset.ke_relative, "rattler_fraction": preset.rattler_fraction,
        "frozen_tolerance": preset.frozen_tolerance,
        "time_limit_s": deposit.effective_time_limit_s(s.config, s),
        "material": dataclasses.asdict(mat),
        "youngs_pa": mat.youngs_pa, "poisson": mat.poisson, "friction": mat.friction,
        "density_kg_m3": mat.density_kg_m3, "gravity_m_s2": mat.gravity_m_s2,
        "surface_energy_j_m2": mat.surface_energy_j_m2,
    }


def run(args) -> int:
    from powderpack import deposit
    from powderpack.commands.run import config_from_args

    cfg = config_from_args(args)
    out = Path(args.out)
    if (out / "particles.data").exists():
        raise ParameterError(f"{out / 'particles.data'} exists; not overwriting it")
    s = deposit.prepare(cfg)
    out.mkdir(parents=True, exist_ok=True)
    deposit.write_data_file(out / "particles.data", s)
    params = dict(params_of(s), code_version=deposit.code_version())
    (out / "params.json").write_text(json.dumps(params, indent=1))
    print(f"{params['n_particles']} particles (sample {cfg.sample or cfg.psd_file}, seed {cfg.seed}, "
          f"{cfg.preset}), dt = {s.dt_s:.4g} s, fall time {s.fall_time_s * 1e3:.3g} ms -> {out}")
    return 0
