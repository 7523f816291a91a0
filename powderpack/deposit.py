"""One deposition: particles from a PSD poured under gravity onto the floor (STUDY.md
"Deposition protocol"), run in LAMMPS with the powderpack plugin.

Sequence: PSD -> sizes (mass fractions follow q3) -> random non-overlapping placement at
Phi(0) = 0.2 in a periodic Lx x Ly column -> time step (Eq. 13, the capture check, the damping bound) ->
LAMMPS run in chunks until the kinetic-energy criterion holds -> Eq. 11 -> result.json.
"""
from __future__ import annotations

import dataclasses
import functools
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from analysis import collision, packing, psd as psdmod
from analysis import forces as npforces
from analysis.material import (ADHESION_SCALING, DEFAULT_ADHESION_SCALING, GLASS, REPO_ROOT, Material,
                               ParameterError, plain, scaled_material)
from powderpack import placement
from powderpack.lammps_input import (HEADER, LID, LawSettings, interaction_range_m, neighbor_commands,
                                     neighbor_skin_m, pair_style_command)

UM = 1e-6
PHI_RCP = 0.64    # random close packing: sizes the bed so it is deep enough at any Phi


@dataclasses.dataclass(frozen=True)
class Preset:
    """Run settings that are not physics parameters of the material.

    box_factor: Lx = Ly = box_factor <d>;  bed_depth_factor: the solid volume is
    PHI_RCP * bed_depth_factor <d> Lx Ly, so the settled bed is deeper than
    bed_depth_factor <d> at any Phi <= PHI_RCP;  stiffness_scale: Y used = scale * Y
    (None: the automatic rule of `auto_stiffness_scale`);
    ke_relative: relaxed when the kinetic energy (translation + rotation) of all but the
    rattler_fraction most energetic particles is < ke_relative * N m_mean g <d>, at three
    consecutive checks after the fall time (rattlers: loose particles under an adhesive
    arch or bouncing on the non-adhesive floor, whose e(v) -> 1 as v -> 0, keep moving
    long after the packing is fixed; their number is reported);
    frozen_tolerance: after two fall times, also relaxed when over a whole fall time Phi
    and z_max of the bed change by less than this (relative for z_max), or when at most
    this fraction of the contacts is made or broken per half fall time;
    time_limit_falls: stop after this many free-fall times of the column top (RunConfig's
    time_limit_falls or time_limit_s override it).
    """

    name: str
    box_factor: float
    bed_depth_factor: float
    stiffness_scale: float | None
    phi0: float = 0.2
    ke_relative: float = 1e-6
    rattler_fraction: float = 0.01
    frozen_tolerance: float = 1e-3
    time_limit_falls: float = 20.0
    dt_fraction: float = 50.0


PRESETS = {
    # STUDY.md protocol, Y = 63 GPa
    "paper": Preset("paper", box_factor=12.0, bed_depth_factor=30.0, stiffness_scale=1.0),
    # the embedded default of `make study` (docs/protocol.md, "Presets").  Its time limit is
    # 5 fall times: the quick and convergence runs that relax do so by 3.74, and a bed that
    # does not (a hopping cake of sample a) would run 20 for nothing
    "quick": Preset("quick", box_factor=6.0, bed_depth_factor=10.0, stiffness_scale=None,
                    time_limit_falls=5.0),
}


def _check_positive(name: str, value):
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise ParameterError(f"{name}={plain(value)!r} must be a positive number")


def _check_time_limits(limit_s, limit_falls, names=("time_limit_s", "time_limit_falls")):
    """Each limit positive if given, and at most one of them (seconds or fall times)."""
    for name, value in zip(names, (limit_s, limit_falls)):
        _check_positive(name, value)
    if limit_s is not None and limit_falls is not None:
        raise ParameterError(f"{names[0]}={plain(limit_s)!r} and {names[1]}={plain(limit_falls)!r}: "
                             "give one time limit, not both")


@dataclasses.dataclass
class RunConfig:
    sample: str | None = "i"
    psd_file: str | None = None
    model: str = "jkr+vdw"
    preset: str = "quick"
    seed: int = 1
    stiffness_scale: float | None = None
    box_factor: float | None = None
    bed_depth_factor: float | None = None
    restitution: float = collision.DEFAULT_RESTITUTION
    tension_damping: str = "allow"
    friction_normal: str = "ve"
    tangential_form: str = "displacement"    # Eq. 5 as the paper writes it; or incremental
    vdw_contact: str = "on"                  # Hamaker force between touching particles too
    adhesion_scaling: str = DEFAULT_ADHESION_SCALING    # how gamma, A_H, D_min follow Y' = S Y
    d_cut_um: float | None = None
    psd_shape: str = "exact"    # analysis.psd.PSD_SHAPES: exact | unimodal (samples only)
    time_limit_s: float | None = None
    time_limit_falls: float | None = None    # the limit in fall times; not with time_limit_s
    ke_relative: float | None = None
    dt_s: float | None = None
    capture_check: bool = True
    force_dt: bool = False      # accept a time step above T_col/20 (numerically unsafe)
    snapshots: int = 12
    material: Material = GLASS
    material_file: str | None = None         # where `material` was read from (None: data/glass.csv)

    def validate(self):
        if self.preset not in PRESETS:
            raise ParameterError(f"unknown preset {self.preset!r} (choose from {', '.join(PRESETS)})")
        if (self.sample is None) == (self.psd_file is None):
            raise ParameterError("give exactly one of --sample or --psd-file")
        for name in ("stiffness_scale", "box_factor", "bed_depth_factor", "ke_relative", "dt_s",
                     "d_cut_um"):
            _check_positive(name, getattr(self, name))
        _check_time_limits(self.time_limit_s, self.time_limit_falls)
        psdmod.shape_options(self.psd_shape)
        if self.adhesion_scaling not in ADHESION_SCALING:
            raise ParameterError(f"adhesion_scaling={self.adhesion_scaling!r} is unknown "
                                 f"(choose from {', '.join(ADHESION_SCALING)})")
        if self.psd_file is not None and self.psd_shape != "exact":
            raise ParameterError(f"psd_shape={self.psd_shape!r} applies to --sample only: "
                                 "a PSD file is used as it is")
        if not (0 < self.restitution <= 1):
            raise ParameterError(f"restitution={plain(self.restitution)!r} must lie in (0, 1]")
        if not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ParameterError(f"seed={self.seed!r} must be a non-negative integer")
        LawSettings(model=self.model, tension_damping=self.tension_damping,
                    friction_normal=self.friction_normal, tangential_form=self.tangential_form,
                    vdw_contact=self.vdw_contact)

    def resolved_preset(self) -> Preset:
        p = PRESETS[self.preset]
        changes = {k: getattr(self, k) for k in ("stiffness_scale", "box_factor", "bed_depth_factor")
                   if getattr(self, k) is not None}
        for k in ("ke_relative", "time_limit_falls"):
            if getattr(self, k) is not None:
                changes[k] = getattr(self, k)
        return dataclasses.replace(p, **changes)


MAX_SOFTENING = 1000.0          # quick preset: Y is never reduced by more than this
MAX_OVERLAP_FRACTION = 0.01     # ... nor so far that the smallest pair's adhesive overlap > 1 % of d


def auto_stiffness_scale(d_small_m: float, mat: Material,
                         adhesion_scaling: str = DEFAULT_ADHESION_SCALING) -> float:
    """Quick-preset rule: the smallest Y/S (S from the 1-2-5 series, S <= MAX_SOFTENING) at
    which two of the smallest particles, adhered at rest (jkr+vdw equilibrium), overlap by
    at most MAX_OVERLAP_FRACTION of their diameter, with the adhesion scaled by the rule
    (analysis.material.scaled_material).  Softening raises the adhesive overlap, roughly
    as S^(-2/3) with the adhesion kept and as S^(-2/5) with it scaled; this bounds the
    overlap.  The same S is used for all three models of a sample, so they stay comparable."""
    series = [s * 10.0 ** k for k in range(4) for s in (1.0, 2.0, 5.0)]
    for softening in sorted((x for x in series if x <= MAX_SOFTENING), reverse=True):
        trial = scaled_material(mat, 1.0 / softening, adhesion_scaling)
        xi = float(collision.equilibrium_overlap(d_small_m / 2, d_small_m / 2, "jkr+vdw", trial))
        if xi <= MAX_OVERLAP_FRACTION * d_small_m:
            return 1.0 / softening
    return 1.0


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


# ------------------------------------------------------------ set-up ----

@dataclasses.dataclass
class Setup:
    config: RunConfig
    preset: Preset
    psd: psdmod.PSD
    material: Material          # with the stiffness actually used
    law: LawSettings
    mean_d_m: float
    lx_m: float
    diameters_m: np.ndarray
    positions_m: np.ndarray
    fill_height_m: float
    dt_eq13_s: float
    dt_capture_s: float | None
    dt_damping_s: float
    dt_s: float
    fall_time_s: float


def build_psd(cfg: RunConfig) -> psdmod.PSD:
    cut = None if cfg.d_cut_um is None else cfg.d_cut_um * UM
    if cfg.sample is not None:
        return psdmod.reconstruct(cfg.sample, d_cut_m=cut, **psdmod.shape_options(cfg.psd_shape))
    table = psdmod.read_psd_csv(cfg.psd_file)
    return table.truncated(cut) if cut is not None else table


def prepare(cfg: RunConfig, log=print) -> Setup:
    """Everything before LAMMPS starts: sizes, placement, material, time step."""
    cfg.validate()
    preset = cfg.resolved_preset()
    rng = np.random.default_rng(cfg.seed)
    dist = build_psd(cfg)
    mean_d = float(dist.untruncated().mean_d_m)    # the sample's <d>, not the truncated one
    lx = preset.box_factor * mean_d
    solid_volume = PHI_RCP * preset.bed_depth_factor * mean_d * lx * lx
    diameters = psdmod.sample_diameters(dist, total_solid_volume_m3=solid_volume, rng=rng)
    # a pair must not touch twice, directly and through a periodic image: the contact
    # history is kept per partner atom and could not tell the two contacts apart
    reach = 2.0 * (float(diameters.max()) + interaction_range_m(cfg.material, LawSettings(model=cfg.model)))
    if lx < reach:
        raise ParameterError(
            f"box_factor={preset.box_factor:g}: Lx = {lx / UM:.1f} um is smaller than "
            f"2 (d_max + interaction range) = {reach / UM:.1f} um, so two particles could touch "
            f"directly and through a periodic image; use box_factor >= {reach / mean_d:.2f}")
    positions, fill_height = placement.random_placement(diameters, lx, lx, phi0=preset.phi0, rng=rng)

    # reduced stiffness: Y -> S Y, the adhesion scaled by cfg.adhesion_scaling (docs/model.md)
    if preset.stiffness_scale is None:
        preset = dataclasses.replace(
            preset, stiffness_scale=auto_stiffness_scale(float(diameters.min()), cfg.material,
                                                         cfg.adhesion_scaling))
    mat = scaled_material(cfg.material, preset.stiffness_scale, cfg.adhesion_scaling)
    damping = float(collision.damping_time_from_restitution(
        cfg.restitution, collision.REFERENCE_DIAMETER_M / 2, collision.REFERENCE_VELOCITY_M_S,
        mat, cfg.tension_damping))
    law = LawSettings(model=cfg.model, damping_time_s=damping, tension_damping=cfg.tension_damping,
                      friction_normal=cfg.friction_normal, tangential_form=cfg.tangential_form,
                      vdw_contact=cfg.vdw_contact)

    from powderpack.two_body import REFERENCE_IMPACT_M_S, pair_collision_time

    d_small = float(diameters.min())
    t_col = pair_collision_time(d_small, d_small, mat, REFERENCE_IMPACT_M_S)    # Eq. 13
    dt_eq13 = t_col / preset.dt_fraction
    # explicit-damping stability of the smallest particle, adhered to 12 neighbours
    # (Eq. 2, Eq. 5; analysis.collision.damping_limited_dt): binds for samples a, b at quick
    dt_damping = collision.damping_limited_dt(d_small / 2, damping, mat)
    dt_capture = None
    if cfg.dt_s is not None:
        dt = cfg.dt_s
    else:
        dt = min(dt_eq13, dt_damping)
        if cfg.capture_check and cfg.model != "none":
            # the capture from 20 nm needs the Hamaker pull: run it with jkr+vdw for both
            # adhesive models, so sets II and III share one time step
            from powderpack.two_body import capture_time_step

            capture_law = dataclasses.replace(law, model="jkr+vdw")
            dt_capture, _ = capture_time_step(d_small, d_small, mat, capture_law, dt_start_s=dt)
            dt = min(dt, dt_capture)
    if dt > t_col / 20 and not cfg.force_dt:
        raise ParameterError(f"time step dt={dt:.4g} s exceeds T_col/20 = {t_col / 20:.4g} s of the "
                             f"smallest pair (d = {d_small / UM:.3g} um); --force-dt to run anyway")
    fall_time = math.sqrt(2 * fill_height / mat.gravity_m_s2)
    return Setup(cfg, preset, dist, mat, law, mean_d, lx, diameters, positions, fill_height,
                 dt_eq13, dt_capture, dt_damping, dt, fall_time)


def write_data_file(path: Path, s: Setup):
    """LAMMPS data file (atom_style sphere: id type diameter density x y z)."""
    n = len(s.diameters_m)
    zhi = 1.05 * s.fill_height_m + s.diameters_m.max()
    with open(path, "w") as fh:
        fh.write(f"powderpack particles: sample {s.config.sample or s.config.psd_file} seed {s.config.seed}\n\n")
        fh.write(f"{n} atoms\n1 atom types\n\n")
        fh.write(f"0 {s.lx_m:.17g} xlo xhi\n0 {s.lx_m:.17g} ylo yhi\n0 {zhi:.17g} zlo zhi\n\nAtoms # sphere\n\n")
        rho = s.material.density_kg_m3
        for k, (d, x) in enumerate(zip(s.diameters_m, s.positions_m), start=1):
            fh.write(f"{k} 1 {d:.17g} {rho:.17g} {x[0]:.17g} {x[1]:.17g} {x[2]:.17g}\n")


def write_vtk(path: Path, positions: np.ndarray, radii: np.ndarray):
    """Legacy VTK polydata (points + radius) that ParaView opens (use a Glyph filter)."""
    n = len(radii)
    with open(path, "w") as fh:
        fh.write("# vtk DataFile Version 3.0\npowderpack deposition\nASCII\nDATASET POLYDATA\n")
        fh.write(f"POINTS {n} double\n")
        np.savetxt(fh, positions, fmt="%.10g")
        fh.write(f"VERTICES {n} {2 * n}\n")
        np.savetxt(fh, np.column_stack([np.ones(n, int), np.arange(n)]), fmt="%d")
        fh.write(f"POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default\n")
        np.savetxt(fh, radii, fmt="%.10g")


def _fmt_time(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


# -------------------------------------------------------------- run ----

def _bulk_kinetic_energy(lmp, n_excluded: int, masses_kg: np.ndarray,
                         radii_m: np.ndarray) -> tuple[float, float]:
    """Kinetic energy (J, translation + rotation) of all particles but the n_excluded
    most energetic ones, and the horizontal drift |sum m v_xy| / sum m (m/s) of the whole
    bed (the floor is the only horizontal external force: a drift that grows means
    momentum is being made).  Velocities are gathered over all ranks in atom-ID order; the
    masses and radii (constant, ID k+1 = entry k) are passed in, not gathered each check."""
    v = np.ctypeslib.as_array(lmp.gather_atoms("v", 1, 3)).reshape(-1, 3)
    w = np.ctypeslib.as_array(lmp.gather_atoms("omega", 1, 3)).reshape(-1, 3)
    m, r = masses_kg, radii_m
    per_atom = 0.5 * m * (v * v).sum(axis=1) + 0.2 * m * r * r * (w * w).sum(axis=1)
    drift = float(np.hypot(*(m[:, None] * v[:, :2]).sum(axis=0)) / m.sum())
    if n_excluded >= len(per_atom):
        return 0.0, drift
    keep = len(per_atom) - n_excluded
    return float(np.partition(per_atom, keep - 1)[:keep].sum()), drift


def _packing_frozen(history: list, preset: Preset) -> bool:
    """history rows [t, phi, z_max, ke, ke_bulk, bed_lift] every half fall time.

    Only rows measured in the bed's own frame (with the bed_lift column) are compared:
    rows without it were measured from the floor, where a hopping cake moves z_max."""
    if len(history) < 3 or any(len(row) < 6 for row in history[-3:]):
        return False
    last = np.array(history[-3:], dtype=float)
    dphi = np.ptp(last[:, 1])
    dz = np.ptp(last[:, 2]) / last[:, 2].mean()
    return bool(dphi < preset.frozen_tolerance and dz < preset.frozen_tolerance
                and last[-1, 4] <= 1.5 * last[0, 4])


def _contacts_frozen(history: list, preset: Preset) -> bool:
    """history rows [t, n_contacts, n_changed] every half fall time; n_changed is the
    number of contacts made or broken since the row before (-1: not known).

    Frozen when, over each of the last two half fall times (a whole fall time), at most
    frozen_tolerance of the contacts changed: the packing has not rearranged, though a
    rigid cake may still hop and slide on the floor and vibrate (docs/notes/2026-12-17-hopping-cake.md)."""
    if len(history) < 2:
        return False
    last = history[-2:]
    return all(n > 0 and 0 <= changed <= preset.frozen_tolerance * n for _, n, changed in last)


def _network_to_state(pairs: np.ndarray) -> str:
    """A contact network (M, 2) as one line of checkpoint.json: "i j i j ..." (a list of
    pairs would take four lines per contact in the indented JSON)."""
    return " ".join(map(str, np.asarray(pairs, dtype=np.int64).ravel().tolist()))


def _network_from_state(value) -> np.ndarray:
    """The (M, 2) network of _network_to_state, or of a list of pairs (older checkpoints)."""
    if isinstance(value, str):
        return np.array(value.split(), dtype=np.int64).reshape(-1, 2)
    return np.asarray(value, dtype=np.int64).reshape(-1, 2)


def effective_time_limit_s(cfg: RunConfig, s: Setup) -> float:
    """Simulated-time limit (s): time_limit_s, else the (resolved) preset's fall times."""
    if cfg.time_limit_s is not None:
        return cfg.time_limit_s
    return s.preset.time_limit_falls * s.fall_time_s


def mpi_rank() -> int:
    """This process's rank under mpiexec (MPICH/Hydra or Open MPI), 0 when serial.  Every
    rank runs the same Python driver (LAMMPS is collective); only rank 0 writes files."""
    for var in ("PMI_RANK", "OMPI_COMM_WORLD_RANK"):
        if var in os.environ:
            return int(os.environ[var])
    return 0


class Interrupted(Exception):
    """SIGINT/SIGTERM arrived; a checkpoint was written."""


def _config_to_json(cfg: RunConfig) -> dict:
    d = dataclasses.asdict(cfg)
    d["material"] = dataclasses.asdict(cfg.material)
    return d


def _config_from_json(d: dict) -> RunConfig:
    d = dict(d)
    d["material"] = Material(**d["material"])
    # a checkpoint written before these choices existed ran with what they were then
    d.setdefault("adhesion_scaling", "none")
    d.setdefault("vdw_contact", "on")
    return RunConfig(**d)


def _lammps_setup(s: Setup, source: str, skin: float) -> str:
    mat, law = s.material, s.law
    return f"""
{HEADER}
{source}
{pair_style_command(mat, law)}
pair_coeff * *
{neighbor_commands(skin, s.diameters_m)}
fix floor all powder/floor zplane 0.0
{LID}
fix gravity all gravity {mat.gravity_m_s2:.17g} vector 0 0 -1
fix integrate all nve/sphere
compute ke all ke
compute rot all erotate/sphere
variable ekin equal c_ke+c_rot
thermo_style custom step time v_ekin
thermo_modify norm no lost error
thermo 100000
timestep {s.dt_s:.17g}
"""


def _spring_energy_j(lmp) -> tuple[list[float], float]:
    """The tangential springs' energy ledger (J) of this LAMMPS instance, pair and floor
    contacts together: ([gained by pair contacts, gained by floor contacts, removed by
    sliding], held now). "Gained" is the energy from stiffness changes at a fixed history
    (positive only in the displacement form of Eq. 5, which is not conservative:
    laws/powder_law.h tangential_step); held is the sum of k_t |zeta|^2 / 2 (incremental
    form: |F_s|^2 / (2 k_t)). The first three count from this instance's start. A
    diagnostic; collective under MPI."""
    pair = [float(lmp.extract_fix("POWDER_HISTORY", 0, 1, k)) for k in range(3)]
    floor = [float(lmp.extract_fix("floor", 0, 1, k)) for k in range(3)]
    return [pair[0], floor[0], pair[2] + floor[2]], pair[1] + floor[1]


def spring_net_work_j(gained_pair_j, gained_floor_j, slide_loss_j, held_j):
    """Net work (J) the tangential springs have done on the particles since t = 0:
    gained - held - removed by sliding. A conservative spring that starts unloaded can
    only take energy (<= 0); what is positive came from the stiffness changes."""
    return gained_pair_j + gained_floor_j - held_j - slide_loss_j


def _write_json_atomic(path: Path, data: dict):
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def _check_state(lmp, steps: int, n: int, ke: float, ke_runaway: float):
    """Numerical guards: NaN, runaway kinetic energy, particles lost or outside the box."""
    natoms = int(lmp.get_natoms())
    if natoms != n:
        raise RuntimeError(f"step {steps}: {n - natoms} particles left the box")
    if math.isfinite(ke) and ke < ke_runaway:
        return
    x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
    v = np.ctypeslib.as_array(lmp.gather_atoms("v", 1, 3)).reshape(-1, 3)
    bad = ~np.isfinite(v).all(axis=1) | ~np.isfinite(x).all(axis=1)
    k = int(np.argmax(bad)) if bad.any() else int(np.argmax((v * v).sum(axis=1)))
    cause = "NaN position/velocity" if bad.any() else (
        f"runaway kinetic energy {ke:.3e} J (> {ke_runaway:.3e} J, ten times the potential "
        f"energy of the column)")
    raise RuntimeError(f"step {steps}: {cause}; particle id {k + 1} at x = {x[k].tolist()} m, "
                       f"v = {v[k].tolist()} m/s: time step too large or parameters unphysical")


def run(cfg: RunConfig | None, out_dir: Path, progress=True, resume=False,
        checkpoint_minutes: float = 10.0, time_limit_s: float | None = None,
        time_limit_falls: float | None = None) -> dict:
    """Run (or, with resume=True, continue from its checkpoint) one deposition.

    ``time_limit_s`` (s of simulated time) or ``time_limit_falls`` (free-fall times of the
    column top) on resume replaces the interrupted run's time limit (recorded in
    ``time_limit_changes``, in s); a limit already passed ends the run at once.

    Writes under out_dir: particles.data (initial state), log.lammps, snapshots/,
    checkpoint.restart + checkpoint.json (every checkpoint_minutes of wall time and on
    SIGINT/SIGTERM, which then raises Interrupted), and at the end final.dump (OVITO),
    final.vtk (ParaView) and result.json (written last, atomically)."""
    import signal

    from powderpack.engine import LAMMPS_VERSION, ChunkRunner, new_lammps

    out_dir = Path(out_dir)
    if (out_dir / "result.json").exists():
        raise ParameterError(f"{out_dir / 'result.json'} exists: not overwriting a finished run")
    state = {"steps": 0, "below": 0, "snap_k": 0, "next_snap": 0.0, "wall_before_s": 0.0,
             "phi_history": []}
    if resume:
        ck = out_dir / "checkpoint.json"
        if not ck.exists():
            raise ParameterError(f"--resume {out_dir}: no checkpoint.json there")
        saved = json.loads(ck.read_text())
        cfg = _config_from_json(saved["config"])
        cfg.dt_s = saved["dt_s"]    # the step chosen at the start (skips the capture check)
        state.update(saved["state"])
        if "code_versions" not in state and saved.get("code_version"):
            state["code_versions"] = [saved["code_version"]]    # checkpoints before the list
        _check_time_limits(time_limit_s, time_limit_falls, ("--time-limit-s", "--time-limit-falls"))
    elif cfg is None:
        raise ParameterError("run needs a configuration or resume=True")
    s = prepare(cfg)    # bad parameters fail here, before anything is written
    if resume and (time_limit_s is not None or time_limit_falls is not None):
        old_s = effective_time_limit_s(cfg, s)
        new_s = time_limit_s if time_limit_s is not None else time_limit_falls * s.fall_time_s
        if new_s != old_s:
            state.setdefault("time_limit_changes", []).append(
                {"at_sim_time_s": state["steps"] * saved["dt_s"], "from_s": old_s, "to_s": new_s})
        cfg.time_limit_s, cfg.time_limit_falls = new_s, None    # the checkpoint keeps seconds
    out_dir.mkdir(parents=True, exist_ok=True)
    if resume:
        s.dt_capture_s = saved.get("dt_capture_s")
        s.dt_eq13_s = saved.get("dt_eq13_s", s.dt_eq13_s)
    n = len(s.diameters_m)
    root = mpi_rank() == 0
    if not resume and root:
        write_data_file(out_dir / "particles.data", s)
    if not resume and not root:    # wait for rank 0's data file
        for _ in range(6000):
            if (out_dir / "particles.data").exists():
                break
            time.sleep(0.05)
        time.sleep(0.5)
    (out_dir / "snapshots").mkdir(exist_ok=True)

    mat, law, preset = s.material, s.law, s.preset
    radii = s.diameters_m / 2    # atom ID k+1 has diameters_m[k] (write_data_file)
    masses = npforces.sphere_mass(radii, mat)
    ke_target = preset.ke_relative * float(masses.mean()) * n * mat.gravity_m_s2 * s.mean_d_m
    ke_runaway = 10.0 * float(masses.sum()) * mat.gravity_m_s2 * s.fill_height_m
    time_limit = effective_time_limit_s(cfg, s)
    skin = neighbor_skin_m(mat, law, float(s.diameters_m.min()))
    n_rattlers = max(1, int(math.ceil(preset.rattler_fraction * n)))

    lmp = new_lammps(log=str(out_dir / "log.lammps"))
    source = (f"read_restart {out_dir / 'checkpoint.restart'}" if resume
              else f"read_data {out_dir / 'particles.data'}")
    lmp.commands_string(_lammps_setup(s, source, skin))
    if resume:
        lmp.command(f"reset_timestep {state['steps']}")

    runner = ChunkRunner(lmp)    # the chunk after a restart is written does its setup

    def checkpoint():
        runner.write_restart(out_dir / 'checkpoint.restart.tmp')    # collective
        if not root:
            return
        os.replace(out_dir / "checkpoint.restart.tmp", out_dir / "checkpoint.restart")
        _write_json_atomic(out_dir / "checkpoint.json", {
            "config": _config_to_json(cfg), "dt_s": s.dt_s, "dt_eq13_s": s.dt_eq13_s,
            "dt_capture_s": s.dt_capture_s, "state": dict(state, wall_before_s=state_wall()),
            "written": time.strftime("%Y-%m-%d %H:%M:%S"), "code_version": code_version()})

    wall_start, wall_base = time.time(), float(state["wall_before_s"])
    # this process's LAMMPS counts the springs' energy from 0; earlier segments' in state
    spring_base = [float(v) for v in state.get("spring_energy_j", (0.0, 0.0, 0.0))]
    spring_held = 0.0
    if "spring_energy_j" not in state:    # a checkpoint older than the ledger counts from here
        state["spring_ledger_from_s"] = state["steps"] * s.dt_s
    # every code version that advanced this run (a resume may use a newer plugin)
    state.setdefault("code_versions", [])
    if not state["code_versions"] or state["code_versions"][-1] != code_version():
        state["code_versions"].append(code_version())

    def state_wall():
        """wall time of this run over all its segments (s)"""
        return wall_base + (time.time() - wall_start)

    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum

    old_handlers = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    # check interval: 1/200 of the fall time, at least 200 steps
    chunk = max(200, int(s.fall_time_s / 200 / s.dt_s))
    snap_every_s = s.fall_time_s * 2 / max(1, cfg.snapshots - 1)
    relaxed, relaxed_by, ke, ke_bulk, drift = False, None, 0.0, 0.0, 0.0
    tick = last_ck = time.time()
    nranks = int(lmp.extract_setting("world_size"))
    request = out_dir / ".checkpoint_request.json"
    n_chunk, due, stop_now = 0, None, False
    steps = state["steps"]
    t = t_start = steps * s.dt_s
    try:
        while t < time_limit:
            if t >= state["next_snap"] and state["snap_k"] < cfg.snapshots:
                lmp.command(f"write_dump all custom {out_dir / 'snapshots' / ('snap_%03d.dump' % state['snap_k'])} "
                            "id type radius x y z")
                state["snap_k"] += 1
                state["next_snap"] += snap_every_s
            runner.run(chunk)
            steps += chunk
            state["steps"] = steps
            t = steps * s.dt_s
            ke = float(lmp.extract_variable("ekin"))
            _check_state(lmp, steps, n, ke, ke_runaway)
            ke_bulk, drift = _bulk_kinetic_energy(lmp, n_rattlers, masses, radii)
            counted, spring_held = _spring_energy_j(lmp)
            state["spring_energy_j"] = [b + e for b, e in zip(spring_base, counted)]
            state["max_drift_m_s"] = max(state.get("max_drift_m_s", 0.0), drift)
            if t > s.fall_time_s and ke_bulk < ke_target:
                state["below"] += 1
                if state["below"] >= 3:    # three consecutive checks, 3/200 of a fall time
                    relaxed, relaxed_by = True, "kinetic energy"
                    break
            else:
                state["below"] = 0
            if len(state["phi_history"]) < int(t / (0.5 * s.fall_time_s)):
                pos = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
                # particles in flight left out; heights from the bed's bottom (a hopping cake)
                bed_now = packing.bed_packing(pos, radii, s.lx_m, s.lx_m, with_contacts=True)
                ph = bed_now["eq11"]
                state["phi_history"].append([t, float(ph["phi_mean"]), float(ph["z_max_m"]), ke, ke_bulk,
                                             bed_now["bed_lift_m"]])
                # the contact network, rows in atom-ID order (gather_atoms), and its changes
                network = bed_now["contact_pairs"]
                changed = (packing.contact_changes(_network_from_state(state["last_contacts"]), network)
                           if "last_contacts" in state else -1)
                state["last_contacts"] = _network_to_state(network)
                state.setdefault("contact_history", []).append([t, len(network), changed])
                gp, gf, loss = state["spring_energy_j"]
                state.setdefault("spring_energy_history", []).append([t, gp, gf, spring_held, loss])
                if t > 2.0 * s.fall_time_s and _packing_frozen(state["phi_history"], preset):
                    relaxed, relaxed_by = True, "frozen packing"
                    break
                if t > 2.0 * s.fall_time_s and _contacts_frozen(state["contact_history"], preset):
                    relaxed, relaxed_by = True, "frozen contacts"
                    break
            # rank 0 decides when to checkpoint; under MPI it announces the chunk through a
            # file, a few chunks ahead, so that every rank calls write_restart together
            n_chunk += 1
            if root and due is None and (stop["signal"] is not None
                                         or time.time() - last_ck > 60.0 * checkpoint_minutes):
                due = n_chunk + (0 if nranks == 1 else 5)
                if nranks > 1:
                    _write_json_atomic(request, {"chunk": due, "stop": stop["signal"] is not None})
            if not root and request.exists():
                ask = json.loads(request.read_text())
                due, stop_now = ask["chunk"], ask["stop"]
            if due is not None and n_chunk >= due:
                stopping = stop["signal"] is not None if root else stop_now
                checkpoint()
                due, last_ck = None, time.time()
                if root and request.exists():
                    request.unlink()
                if stopping:
                    raise Interrupted(f"signal at step {steps}: checkpoint written to "
                                      f"{out_dir}; continue with powderpack run --resume {out_dir}")
            if root and time.time() - tick > (2.0 if progress else 60.0):
                # a live line on a terminal; a line a minute in a batch row's log
                tick = time.time()
                wall = state_wall()
                t_est = max(2.0 * s.fall_time_s, 1.2 * t)
                rate = (time.time() - wall_start) / max(t - t_start, 1e-30)    # wall s per sim s
                eta = rate * (t_est - t)
                print(f"{chr(13) if progress else ''}[{cfg.sample or 'file'} {cfg.model} {cfg.preset}] t = {t * 1e3:.3f} ms "
                      f"(fall {s.fall_time_s * 1e3:.2f} ms, limit {time_limit * 1e3:.0f} ms)  "
                      f"KE = {ke:.3e} J, w/o {n_rattlers} rattlers {ke_bulk:.3e} J (target {ke_target:.1e})  "
                      f"drift {drift:.1e} m/s  springs' net work {spring_net_work_j(*state['spring_energy_j'], spring_held):+.1e} J  "
                      f"wall {_fmt_time(wall)}  ETA ~{_fmt_time(eta)}   ",
                      end="" if progress else "\n", file=sys.stderr, flush=True)
    except Interrupted:
        raise
    except Exception:
        # keep the state that failed (velocities and spins too), for a post-mortem; an
        # earlier failure's dump (before a resume) is kept too
        failed = out_dir / "failure.dump"
        if failed.exists():
            failed = out_dir / f"failure_step{steps}.dump"
        try:
            lmp.command(f"write_dump all custom {failed} id type radius x y z "
                        "vx vy vz omegax omegay omegaz modify format float %.17g")
        except Exception:    # pragma: no cover - LAMMPS may be past writing anything
            pass
        raise
    finally:
        for sig, h in old_handlers.items():
            signal.signal(sig, h)
    if progress and root:
        print(file=sys.stderr)
    lmp.command(f"write_dump all custom {out_dir / 'final.dump'} id type radius x y z vx vy vz "
                "modify format float %.17g")
    lmp.command(f"write_dump all custom {out_dir / 'snapshots' / 'snap_final.dump'} id type radius x y z")
    pos = np.array(lmp.gather_atoms("x", 1, 3), dtype=float).reshape(-1, 3)
    rad = np.array(lmp.gather_atoms("radius", 1, 1), dtype=float)
    lmp.close()

    # Eq. 11 of the bed: particles still in flight (bouncing on the surface, e(v) -> 1 as
    # v -> 0) are not part of the packing and would set z_max (docs/protocol.md)
    bed = packing.bed_packing(pos, rad, s.lx_m, s.lx_m)
    eq11, exact = bed["eq11"], bed["exact"]
    if not root:
        return {}
    write_vtk(out_dir / "final.vtk", pos, rad)
    springs = state.get("spring_energy_j", [0.0] * 3)    # gained pair, gained floor, slid
    summary = psdmod.psd_summary(s.psd)
    result = {
        "sample": cfg.sample, "psd_file": cfg.psd_file, "psd_shape": cfg.psd_shape, "model": cfg.model, "preset": cfg.preset,
        "seed": int(cfg.seed), "mean_d_um": s.mean_d_m / UM, "n_particles": n,
        "phi_mean": float(eq11["phi_mean"]), "phi_std": float(eq11["phi_std"]),
        "phi_exact_mean": float(exact["phi_mean"]), "phi_exact_std": float(exact["phi_std"]),
        "z_max_m": float(eq11["z_max_m"]), "n_airborne": bed["n_airborne"],
        "n_floor_contacts": bed["n_floor_contacts"], "bed_lift_m": bed["bed_lift_m"],
        "z_top_all_m": bed["z_top_all_m"], "sim_time_s": t, "steps": steps,
        "wall_s": state_wall(), "relaxed": relaxed, "relaxed_by": relaxed_by or "time limit",
        "resumed": bool(resume), "frozen_tolerance": preset.frozen_tolerance,
        "phi_history": json.dumps(state["phi_history"]),
        "n_contacts": bed["n_contacts"],
        "contact_history": json.dumps(state.get("contact_history", [])),
        "ke_final_j": ke, "ke_bulk_final_j": ke_bulk,
        # the tangential springs' ledger (docs/model.md, "The tangential springs' energy ledger");
        # history rows [t, gained by pair contacts, gained by floor contacts, held now,
        # removed by sliding] (J)
        **dict(zip(("spring_stiffening_energy_j", "spring_stiffening_energy_floor_j",
                    "spring_slide_loss_j"), springs)),
        "spring_energy_held_j": spring_held,
        "spring_net_work_j": spring_net_work_j(*springs, spring_held),
        "spring_energy_history": json.dumps(state.get("spring_energy_history", [])),
        "spring_ledger_from_s": state.get("spring_ledger_from_s", 0.0),
        "max_drift_velocity_m_s": state.get("max_drift_m_s"),
        # explicit-damping margin of the smallest particle with 6 adhesive contacts (< 2)
        **{f"damping_step_ratio_{k}": v for k, v in collision.damping_step_ratio(
            float(s.diameters_m.min()) / 2, law.damping_time_s, s.dt_s, mat).items()
           if k != "overlap_m"}, "n_rattlers_excluded": n_rattlers,
        "rattler_fraction": preset.rattler_fraction, "ke_target_j": ke_target, "time_limit_s": time_limit,
        "dt_s": s.dt_s, "dt_eq13_s": s.dt_eq13_s, "dt_capture_s": s.dt_capture_s,
        "dt_damping_s": s.dt_damping_s, "fall_time_s": s.fall_time_s, "fill_height_m": s.fill_height_m,
        "phi0": float(s.diameters_m.__pow__(3).sum() * math.pi / 6 / (s.lx_m ** 2 * s.fill_height_m)),
        "box_lx_m": s.lx_m, "box_factor": preset.box_factor, "bed_depth_factor": preset.bed_depth_factor,
        "stiffness_scale": preset.stiffness_scale, "ke_relative": preset.ke_relative,
        "youngs_pa": mat.youngs_pa, "poisson": mat.poisson, "friction": mat.friction,
        "surface_energy_j_m2": mat.surface_energy_j_m2, "hamaker_j": mat.hamaker_j,
        "d_min_m": mat.d_min_m, "d_max_m": mat.d_max_m, "density_kg_m3": mat.density_kg_m3,
        "gravity_m_s2": mat.gravity_m_s2, "damping_time_s": law.damping_time_s,
        "restitution": cfg.restitution, "tension_damping": law.tension_damping,
        "friction_normal": law.friction_normal, "tangential_form": law.tangential_form,
        "vdw_contact": law.vdw_contact, "material_file": cfg.material_file or "data/glass.csv",
        "adhesion_scaling": cfg.adhesion_scaling,
        "d_small_um": float(s.diameters_m.min() / UM),
        "d_large_um": float(s.diameters_m.max() / UM), "d_cut_um": summary.get("d_cut_um"),
        "lost_mass_fraction": summary.get("lost_mass_fraction"),
        "code_version": code_version(), "code_versions": "+".join(state["code_versions"]),
        "time_limit_changes": json.dumps(state.get("time_limit_changes", [])),
        "engine_version": f"LAMMPS {LAMMPS_VERSION}", "mpi_ranks": nranks,
        "python": platform.python_version(), "host": platform.node(),
    }
    _write_json_atomic(out_dir / "result.json", result)
    for f in ("checkpoint.restart", "checkpoint.json"):
        if (out_dir / f).exists():
            os.replace(out_dir / f, out_dir / (f + ".done"))
    return result
