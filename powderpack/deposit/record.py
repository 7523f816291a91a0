"""The record of a finished deposition: result.json (about 80 keys: what was run, the
packing of Eq. 11, how the run ended, its energies, time steps, material, law and
provenance), written last and atomically; the checkpoint then becomes *.done.
"""
from __future__ import annotations

import dataclasses
import errno
import functools
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from analysis.atomic_write import write_json_atomic
from analysis.model import collision
from analysis.model.adhesion_number import run_adhesion_numbers
from analysis.model.variants import matching_variant
from analysis.paths import REPO_ROOT
from analysis.sample import psd as psdmod

UM = 1e-6


@functools.lru_cache(maxsize=None)
def code_version() -> str:
    """git describe of the code this process runs: read once, at its first use (a run's
    start), so that a checkout changing under a running process is not recorded."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=REPO_ROOT,
                             capture_output=True, text=True, timeout=10)
        if out.returncode == 0:
            return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


# what a run's output may change in a checkout without changing the code that runs
NOT_CODE = ("results", "figures", "docs", "runs", "*.md")


@functools.lru_cache(maxsize=None)
def code_changes(root: Path = REPO_ROOT) -> str:
    """The tracked files of the code that differ from its commit (``git diff --name-only
    HEAD`` outside NOT_CODE), space-separated: 'none' when the code that runs is the
    commit's, whatever ``code_version``'s ``-dirty`` says of results being written beside
    it; 'unknown' without git.  Read once, at a run's start, as code_version is."""
    try:
        out = subprocess.run(["git", "diff", "--name-only", "HEAD", "--", ".",
                              *(f":(exclude){p}" for p in NOT_CODE)],
                             cwd=root, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if out.returncode != 0:
        return "unknown"
    return " ".join(out.stdout.split()) or "none"


def spring_net_work_j(gained_pair_j, gained_floor_j, slide_loss_j, held_j):
    """Net work (J) the tangential springs have done on the particles since t = 0:
    gained - held - removed by sliding. A conservative spring that starts unloaded can
    only take energy (<= 0); what is positive came from the stiffness changes."""
    return gained_pair_j + gained_floor_j - held_j - slide_loss_j


@dataclasses.dataclass
class RunEnd:
    """How the chunked run ended: simulated time t_s (s) after ``steps``, wall time (s) and
    CPU time (core-seconds, all ranks) over all segments, the criterion that held (None:
    the time limit), the last kinetic energies (J, all and without the rattlers), the
    springs' energy held (J), and the settings of the kinetic-energy criterion and the
    time limit (s) in force."""

    t_s: float
    steps: int
    wall_s: float
    core_s: float
    relaxed_by: str | None
    resumed: bool
    ke_j: float
    ke_bulk_j: float
    spring_held_j: float
    n_rattlers: int
    ke_target_j: float
    time_limit_s: float
    mpi_ranks: int
    engine_version: str


def _run_keys(s, n: int) -> dict:
    cfg = s.config
    return {"sample": cfg.sample, "psd_file": cfg.psd_file, "diameter_um": cfg.diameter_um,
            "psd_shape": cfg.psd_shape, "release_velocity_m_s": cfg.release_velocity_m_s,
            "release_terminal": cfg.release_terminal,
            "model": cfg.model, "preset": cfg.preset, "seed": int(cfg.seed),
            "mean_d_um": s.mean_d_m / UM, "n_particles": n}


def _packing_keys(bed: dict) -> dict:
    """Eq. 11 of the bed and the exact Phi (analysis.sample.packing.bed_packing)."""
    eq11, exact = bed["eq11"], bed["exact"]
    return {"phi_mean": float(eq11["phi_mean"]), "phi_std": float(eq11["phi_std"]),
            "phi_exact_mean": float(exact["phi_mean"]), "phi_exact_std": float(exact["phi_std"]),
            "z_max_m": float(eq11["z_max_m"]), "n_airborne": bed["n_airborne"],
            "n_floor_contacts": bed["n_floor_contacts"], "bed_lift_m": bed["bed_lift_m"],
            "z_top_all_m": bed["z_top_all_m"]}


def _course_keys(end: RunEnd, state: dict, preset, bed: dict) -> dict:
    return {"sim_time_s": end.t_s, "steps": end.steps, "wall_s": end.wall_s,
            "core_s": end.core_s,
            "relaxed": end.relaxed_by is not None, "relaxed_by": end.relaxed_by or "time limit",
            "resumed": bool(end.resumed), "frozen_tolerance": preset.frozen_tolerance,
            "phi_history": json.dumps(state["phi_history"]), "n_contacts": bed["n_contacts"],
            "contact_history": json.dumps(state.get("contact_history", []))}


def _energy_keys(end: RunEnd, state: dict) -> dict:
    """Final kinetic energies and the tangential springs' ledger (docs/model.md, "The
    tangential springs' energy ledger"); history rows [t, gained by pair contacts, gained
    by floor contacts, held now, removed by sliding] (J)."""
    springs = state.get("spring_energy_j", [0.0] * 3)    # gained pair, gained floor, slid
    return {"ke_final_j": end.ke_j, "ke_bulk_final_j": end.ke_bulk_j,
            **dict(zip(("spring_stiffening_energy_j", "spring_stiffening_energy_floor_j",
                        "spring_slide_loss_j"), springs)),
            "spring_energy_held_j": end.spring_held_j,
            "spring_net_work_j": spring_net_work_j(*springs, end.spring_held_j),
            "spring_energy_history": json.dumps(state.get("spring_energy_history", [])),
            "spring_ledger_from_s": state.get("spring_ledger_from_s", 0.0),
            "max_drift_velocity_m_s": state.get("max_drift_m_s")}


def _step_keys(end: RunEnd, s) -> dict:
    """The explicit-damping margin of the smallest particle with 6 adhesive contacts (< 2),
    the relaxation settings, the time steps and the column."""
    preset = s.preset
    ratios = collision.damping_step_ratio(float(s.diameters_m.min()) / 2, s.law.damping_time_s,
                                          s.dt_s, s.material)
    phi0 = float(s.diameters_m.__pow__(3).sum() * math.pi / 6 / (s.lx_m ** 2 * s.fill_height_m))
    return {**{f"damping_step_ratio_{k}": v for k, v in ratios.items() if k != "overlap_m"},
            "n_rattlers_excluded": end.n_rattlers, "rattler_fraction": preset.rattler_fraction,
            "ke_target_j": end.ke_target_j, "time_limit_s": end.time_limit_s,
            "dt_s": s.dt_s, "dt_eq13_s": s.dt_eq13_s, "dt_capture_s": s.dt_capture_s,
            "dt_damping_s": s.dt_damping_s, "reference_impact_m_s": s.reference_impact_m_s,
            "fall_time_s": s.fall_time_s, "rest_fall_time_s": s.rest_fall_time_s,
            "fill_height_m": s.fill_height_m, "phi0": phi0, "box_lx_m": s.lx_m,
            "box_factor": preset.box_factor, "bed_depth_factor": preset.bed_depth_factor,
            "stiffness_scale": preset.stiffness_scale, "ke_relative": preset.ke_relative}


def _material_keys(s) -> dict:
    """The material at the stiffness used, the law and the sizes."""
    mat, law, cfg = s.material, s.law, s.config
    summary = psdmod.psd_summary(s.psd)
    return {"youngs_pa": mat.youngs_pa, "poisson": mat.poisson, "friction": mat.friction,
            "surface_energy_j_m2": mat.surface_energy_j_m2, "hamaker_j": mat.hamaker_j,
            "d_min_m": mat.d_min_m, "d_max_m": mat.d_max_m, "density_kg_m3": mat.density_kg_m3,
            "gravity_m_s2": mat.gravity_m_s2, "damping_time_s": law.damping_time_s,
            "restitution": cfg.restitution, "variant": matching_variant(cfg.switches()),
            "adhesion": law.adhesion, "noncontact": law.noncontact,
            "jkr_hysteresis": law.jkr_hysteresis,
            "tension_damping": law.tension_damping,
            "friction_normal": law.friction_normal, "tangential_form": law.tangential_form,
            "vdw_contact": law.vdw_contact, "rolling": law.rolling,
            "rolling_friction": mat.rolling_friction,
            "material_file": cfg.material_file or "data/glass.csv",
            "adhesion_scaling": cfg.adhesion_scaling,
            "d_small_um": float(s.diameters_m.min() / UM),
            "d_large_um": float(s.diameters_m.max() / UM), "d_cut_um": summary.get("d_cut_um"),
            "lost_mass_fraction": summary.get("lost_mass_fraction")}


def adhesion_keys(s) -> dict:
    """The adhesion numbers of the run and the impact speed they take
    (analysis.model.adhesion_number.run_adhesion_numbers; R the radius of <d>)."""
    cfg = s.config
    return run_adhesion_numbers(s.material, cfg.material, cfg.model, s.impact_speed_m_s, s.mean_d_m / 2)


def _air_keys(s) -> dict:
    """The air drag and the still air it acts in (None without drag)."""
    air, cfg = s.air, s.config
    return {"air_drag": cfg.air_drag, "air_file": cfg.air_file or ("data/air.csv" if air else None),
            "air_viscosity_pa_s": air.viscosity_pa_s if air else None,
            "air_density_kg_m3": air.density_kg_m3 if air else None}


def _provenance_keys(end: RunEnd, state: dict) -> dict:
    return {"code_version": code_version(), "code_versions": "+".join(state["code_versions"]),
            "code_changes": code_changes(),
            "time_limit_changes": json.dumps(state.get("time_limit_changes", [])),
            "engine_version": end.engine_version, "mpi_ranks": end.mpi_ranks,
            "python": platform.python_version(), "host": platform.node()}


def result_record(s, state: dict, bed: dict, end: RunEnd) -> dict:
    """The keys of result.json, in their order, for the set-up s (powderpack.deposit.Setup),
    the driver's state, the final bed (analysis.sample.packing.bed_packing) and the run's end."""
    n = len(s.diameters_m)
    return {**_run_keys(s, n), **_packing_keys(bed), **_course_keys(end, state, s.preset, bed),
            **_energy_keys(end, state), **_step_keys(end, s), **_material_keys(s),
            **adhesion_keys(s), **_air_keys(s), **_provenance_keys(end, state)}


FULL_DISK_WAIT_S, FULL_DISK_RETRY_S = 1800.0, 30.0    # how long a finished result waits for space


def _spare_copy(result: dict) -> str:
    """Write ``result`` to the system's temporary folder; where, or why not."""
    spare = Path(tempfile.gettempdir()) / f"powderpack-result-{os.getpid()}.json"
    try:
        write_json_atomic(spare, result)
        return str(spare)
    except OSError as exc:
        return f"no file ({spare}: {exc.strerror})"


def write_result(out_dir: Path, result: dict):
    """result.json (atomically, last of a run's files); the checkpoint becomes *.done.  On
    a full disk the result is held in memory and written once there is space (tried every
    FULL_DISK_RETRY_S for FULL_DISK_WAIT_S); then a copy goes to the system's temporary
    folder if it can and the error (errno ENOSPC) is raised naming it."""
    waited = 0.0
    while True:
        try:
            write_json_atomic(out_dir / "result.json", result)
            break
        except OSError as exc:
            if exc.errno not in (errno.ENOSPC, errno.EDQUOT):
                raise
            if waited >= FULL_DISK_WAIT_S:
                raise OSError(exc.errno, f"{exc.strerror}; the finished result is kept in "
                                         f"{_spare_copy(result)}", str(out_dir / "result.json")) from None
            print(f"{out_dir}: disk full; the finished result waits in memory "
                  f"(next try in {FULL_DISK_RETRY_S:g} s)", file=sys.stderr, flush=True)
            time.sleep(FULL_DISK_RETRY_S)
            waited += FULL_DISK_RETRY_S
    for f in [*out_dir.glob("checkpoint*.restart"), out_dir / "checkpoint.json"]:
        if f.exists():
            os.replace(f, f.with_name(f.name + ".done"))
