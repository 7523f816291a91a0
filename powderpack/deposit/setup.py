"""Set-up of one deposition, before any LAMMPS instance: the sizes (mass fractions follow
q3, or one size), the random non-overlapping placement at Phi(0) (0.2 by default) in a
periodic Lx x Ly column, the release speed, the material at the stiffness used and the
time step (Eq. 13, the damping bound and the capture check).

Pure: the capture check is a two-particle LAMMPS run, so it is passed in
(``prepare(capture_step=...)``); powderpack.deposit.prepare passes
powderpack.two_body.capture_time_step.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path

import numpy as np

from analysis.errors import ParameterError, plain
from analysis.model import collision, drag, fall
from analysis.model.material import (ADHESION_SCALING, DEFAULT_ADHESION_SCALING, GLASS, Material,
                                     scaled_material)
from analysis.model.presets import PRESETS, Preset, auto_stiffness_scale
from analysis.model.variants import DEFAULT_VARIANT, VARIANT_SWITCHES, resolve_switches
from analysis.sample import psd as psdmod
from analysis.sample import monodisperse, placement
from powderpack.lammps_input import LawSettings, interaction_range_m

UM = 1e-6
PHI_RCP = 0.64    # random close packing: sizes the bed so it is deep enough at any Phi
PHI0_MAX = 0.45   # the densest column random sequential insertion fills (analysis.sample.placement)


def _check_positive(name: str, value):
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise ParameterError(f"{name}={plain(value)!r} must be a positive number")


def check_time_limits(limit_s, limit_falls, names=("time_limit_s", "time_limit_falls")):
    """Each limit positive if given, and at most one of them (seconds or fall times)."""
    for name, value in zip(names, (limit_s, limit_falls)):
        _check_positive(name, value)
    if limit_s is not None and limit_falls is not None:
        raise ParameterError(f"{names[0]}={plain(limit_s)!r} and {names[1]}={plain(limit_falls)!r}: "
                             "give one time limit, not both")


def _check_release(cfg: "RunConfig"):
    """The release speed (or rule), the initial filling and the air drag of a run."""
    if not (math.isfinite(cfg.release_velocity_m_s) and cfg.release_velocity_m_s >= 0):
        raise ParameterError(f"release_velocity={plain(cfg.release_velocity_m_s)!r} must be a finite "
                             "speed >= 0 (m/s, downward)")
    if cfg.phi0 is not None and not (0 < cfg.phi0 <= PHI0_MAX):
        raise ParameterError(f"phi0={plain(cfg.phi0)!r} must lie in (0, {PHI0_MAX:g}]")
    drag.check_law(cfg.air_drag)
    if cfg.release_terminal and (cfg.air_drag == "off" or cfg.release_velocity_m_s != 0):
        raise ParameterError("release_velocity='terminal' needs an air drag (air_drag stokes or "
                             "schiller-naumann) and no release speed besides")
    if cfg.air_file is not None and cfg.air_drag == "off":
        raise ParameterError(f"air_file={cfg.air_file!r} is read only with an air drag "
                             "(air_drag stokes or schiller-naumann)")


@dataclasses.dataclass
class RunConfig:
    sample: str | None = "i"
    psd_file: str | None = None
    diameter_um: float | None = None    # one size instead of a sample or a PSD file
    model: str = "jkr+vdw"
    preset: str = "quick"
    seed: int = 1
    stiffness_scale: float | None = None
    box_factor: float | None = None
    bed_depth_factor: float | None = None
    restitution: float = collision.DEFAULT_RESTITUTION
    variant: str = DEFAULT_VARIANT    # analysis.model.variants: sets the switches left None
    adhesion: str | None = None      # the contact-adhesion aspect (None: the model's)
    noncontact: str | None = None    # the non-contact aspect (None: the model's)
    jkr_hysteresis: str | None = None
    tension_damping: str | None = None
    friction_normal: str | None = None
    tangential_form: str | None = None
    vdw_contact: str | None = None
    rolling: str | None = None       # the rolling aspect (None: the variant's, none)
    adhesion_scaling: str = DEFAULT_ADHESION_SCALING    # how gamma, A_H, D_min follow Y' = S Y
    d_cut_um: float | None = None
    psd_shape: str = "exact"    # analysis.sample.psd.PSD_SHAPES: exact | unimodal (samples only)
    release_velocity_m_s: float = 0.0    # every particle's downward speed at t = 0
    release_terminal: bool = False       # instead: each particle at its own terminal speed (drag on)
    phi0: float | None = None            # the column's initial filling (None: the preset's)
    air_drag: str = "off"                # analysis.model.drag.AIR_DRAG_LAWS
    air_file: str | None = None          # the air's table (None: data/air.csv)
    time_limit_s: float | None = None
    time_limit_falls: float | None = None    # the limit in fall times; not with time_limit_s
    ke_relative: float | None = None
    dt_s: float | None = None
    capture_check: bool = True
    force_dt: bool = False      # accept a time step above T_col/20 (numerically unsafe)
    snapshots: int = 12
    material: Material = GLASS
    material_file: str | None = None         # where `material` was read from (None: data/glass.csv)

    def __post_init__(self):
        given = {name: getattr(self, name) for name in VARIANT_SWITCHES}
        for name, value in resolve_switches(self.variant, given).items():
            setattr(self, name, value)

    def switches(self) -> dict[str, str]:
        """The switches a variant sets, as this run has them."""
        return {name: getattr(self, name) for name in VARIANT_SWITCHES}

    def validate(self):
        if self.preset not in PRESETS:
            raise ParameterError(f"unknown preset {self.preset!r} (choose from {', '.join(PRESETS)})")
        if sum(x is not None for x in (self.sample, self.psd_file, self.diameter_um)) != 1:
            raise ParameterError("give exactly one of --sample, --psd-file or --diameter-um")
        for name in ("stiffness_scale", "box_factor", "bed_depth_factor", "ke_relative", "dt_s",
                     "d_cut_um", "diameter_um"):
            _check_positive(name, getattr(self, name))
        _check_release(self)
        if self.diameter_um is not None and self.d_cut_um is not None:
            raise ParameterError(f"d_cut_um={plain(self.d_cut_um)!r} truncates a distribution: "
                                 "a bed of one size (diameter_um) has none")
        check_time_limits(self.time_limit_s, self.time_limit_falls)
        psdmod.shape_options(self.psd_shape)
        if self.adhesion_scaling not in ADHESION_SCALING:
            raise ParameterError(f"adhesion_scaling={self.adhesion_scaling!r} is unknown "
                                 f"(choose from {', '.join(ADHESION_SCALING)})")
        if self.sample is None and self.psd_shape != "exact":
            raise ParameterError(f"psd_shape={self.psd_shape!r} applies to --sample only: "
                                 "a PSD file or one size is used as it is")
        if not (0 < self.restitution <= 1):
            raise ParameterError(f"restitution={plain(self.restitution)!r} must lie in (0, 1]")
        if not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ParameterError(f"seed={self.seed!r} must be a non-negative integer")
        LawSettings(model=self.model, **self.switches())

    def resolved_preset(self) -> Preset:
        p = PRESETS[self.preset]
        changes = {k: getattr(self, k) for k in ("stiffness_scale", "box_factor", "bed_depth_factor")
                   if getattr(self, k) is not None}
        for k in ("ke_relative", "time_limit_falls", "phi0"):
            if getattr(self, k) is not None:
                changes[k] = getattr(self, k)
        return dataclasses.replace(p, **changes)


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
    fall_time_s: float          # the clock: the column top's arrival, at least its free fall from rest
    rest_fall_time_s: float     # the time limit's unit: the column top's fall from rest
    reference_impact_m_s: float     # the impact speed of Eq. 13's T_col
    impact_speed_m_s: float         # the column top's arrival speed (the adhesion number's)
    release_speeds_m_s: np.ndarray  # (N,) each particle's downward speed at t = 0
    air: drag.Air | None = None     # the still air of the drag (None: no drag)


def source_name(cfg: RunConfig) -> str:
    """The run's size source in a name: the sample, the PSD file's stem or d<D>um."""
    if cfg.sample is not None:
        return cfg.sample
    if cfg.psd_file is not None:
        return Path(cfg.psd_file).stem
    return f"d{cfg.diameter_um:g}um"


def build_psd(cfg: RunConfig):
    """The size distribution: a sample's reconstruction, a PSD table or one size."""
    if cfg.diameter_um is not None:
        return monodisperse.OneSize(cfg.diameter_um * UM)
    cut = None if cfg.d_cut_um is None else cfg.d_cut_um * UM
    if cfg.sample is not None:
        return psdmod.reconstruct(cfg.sample, d_cut_m=cut, **psdmod.shape_options(cfg.psd_shape))
    table = psdmod.read_psd_csv(cfg.psd_file)
    return table.truncated(cut) if cut is not None else table


def _column(cfg: RunConfig, preset: Preset, rng: np.random.Generator):
    """The PSD, <d> (m, of the untruncated sample), Lx (m), the (N,) diameters (m), their
    (N, 3) positions (m) and the fill height (m) of the poured column."""
    dist = build_psd(cfg)
    mean_d = float(dist.untruncated().mean_d_m)    # the sample's <d>, not the truncated one
    lx = preset.box_factor * mean_d
    solid_volume = PHI_RCP * preset.bed_depth_factor * mean_d * lx * lx
    if isinstance(dist, monodisperse.OneSize):
        diameters = dist.diameters(solid_volume)
    else:
        diameters = psdmod.sample_diameters(dist, total_solid_volume_m3=solid_volume, rng=rng)
    # a pair must not touch twice, directly and through a periodic image: the contact
    # history is kept per partner atom and could not tell the two contacts apart
    law = LawSettings(model=cfg.model, **cfg.switches())
    reach = 2.0 * (float(diameters.max()) + interaction_range_m(cfg.material, law, float(diameters.max())))
    if lx < reach:
        raise ParameterError(
            f"box_factor={preset.box_factor:g}: Lx = {lx / UM:.1f} um is smaller than "
            f"2 (d_max + interaction range) = {reach / UM:.1f} um, so two particles could touch "
            f"directly and through a periodic image; use box_factor >= {reach / mean_d:.2f}")
    positions, fill_height = placement.random_placement(diameters, lx, lx, phi0=preset.phi0, rng=rng)
    return dist, mean_d, lx, diameters, positions, fill_height


def _material_and_law(cfg: RunConfig, preset: Preset, d_small_m: float):
    """The preset with its stiffness scale resolved, the material at that stiffness and the
    law with the damping time A_n (s) that gives cfg.restitution at the reference impact."""
    # reduced stiffness: Y -> S Y, the adhesion scaled by cfg.adhesion_scaling (docs/model.md)
    if preset.stiffness_scale is None:
        preset = dataclasses.replace(
            preset, stiffness_scale=auto_stiffness_scale(d_small_m, cfg.material, cfg.adhesion_scaling))
    mat = scaled_material(cfg.material, preset.stiffness_scale, cfg.adhesion_scaling)
    damping = float(collision.damping_time_from_restitution(
        cfg.restitution, collision.REFERENCE_DIAMETER_M / 2, collision.REFERENCE_VELOCITY_M_S,
        mat, cfg.tension_damping))
    law = LawSettings(model=cfg.model, damping_time_s=damping, **cfg.switches())
    return preset, mat, law


def _time_steps(cfg: RunConfig, preset: Preset, d_small: float, mat: Material, law: LawSettings,
                capture_step, impact_m_s: float):
    """(dt_eq13, dt_damping, dt_capture or None, dt) in s for the smallest diameter d_small (m),
    Eq. 13 at the reference impact speed impact_m_s."""
    from powderpack.two_body import pair_collision_time

    t_col = pair_collision_time(d_small, d_small, mat, impact_m_s)    # Eq. 13
    dt_eq13 = t_col / preset.dt_fraction
    # explicit-damping stability of the smallest particle, adhered to 12 neighbours
    # (Eq. 2, Eq. 5; analysis.model.collision.damping_limited_dt): binds for samples a, b at quick
    dt_damping = collision.damping_limited_dt(d_small / 2, law.damping_time_s, mat)
    dt_capture = None
    if cfg.dt_s is not None:
        dt = cfg.dt_s
    else:
        dt = min(dt_eq13, dt_damping)
        if cfg.capture_check and cfg.model != "none":
            if capture_step is None:
                raise ParameterError("capture_check=True needs a capture_step (e.g. "
                                     "powderpack.two_body.capture_time_step), or capture_check=False")
            # the capture from 20 nm needs the Hamaker pull: run it with jkr+vdw for both
            # adhesive models, so sets II and III share one time step
            capture_law = dataclasses.replace(law, model="jkr+vdw")
            dt_capture, _ = capture_step(d_small, d_small, mat, capture_law, dt_start_s=dt)
            dt = min(dt, dt_capture)
    if dt > t_col / 20 and not cfg.force_dt:
        raise ParameterError(f"time step dt={dt:.4g} s exceeds T_col/20 = {t_col / 20:.4g} s of the "
                             f"smallest pair (d = {d_small / UM:.3g} um); --force-dt to run anyway")
    return dt_eq13, dt_damping, dt_capture, dt


def prepare(cfg: RunConfig, capture_step=None, log=print) -> Setup:
    """Everything before LAMMPS starts: sizes, placement, material, time step.

    capture_step: the capture check, a function like powderpack.two_body.capture_time_step,
    (d1_m, d2_m, mat, law, dt_start_s=) -> (dt_s, details), called when cfg.capture_check
    is on, the model adhesive and no dt_s given; None refuses such a configuration."""
    cfg.validate()
    preset = cfg.resolved_preset()
    rng = np.random.default_rng(cfg.seed)
    dist, mean_d, lx, diameters, positions, fill_height = _column(cfg, preset, rng)
    d_small = float(diameters.min())
    preset, mat, law = _material_and_law(cfg, preset, d_small)
    from powderpack.two_body import reference_impact_speed

    air = None if cfg.air_drag == "off" else drag.load_air(cfg.air_file or drag.AIR_CSV)
    speeds = release_speeds_m_s(cfg, diameters, mat, air)
    impact = reference_impact_speed(float(speeds.max()), fill_height, mat.gravity_m_s2)
    dt_eq13, dt_damping, dt_capture, dt = _time_steps(cfg, preset, d_small, mat, law, capture_step,
                                                      impact)
    clock, rest, arrival_speed = _fall(cfg, mat, air, fill_height, mean_d)
    return Setup(cfg, preset, dist, mat, law, mean_d, lx, diameters, positions, fill_height,
                 dt_eq13, dt_capture, dt_damping, dt, clock, rest, impact, arrival_speed, speeds, air)


def release_speeds_m_s(cfg: RunConfig, diameters_m: np.ndarray, mat: Material, air) -> np.ndarray:
    """(N,) downward speeds (m/s) at t = 0: U0 for every particle, or with release_terminal
    each particle's own terminal speed in the air (analysis.model.drag.terminal_speed)."""
    if not cfg.release_terminal:
        return np.full(len(diameters_m), float(cfg.release_velocity_m_s))
    return np.array([drag.terminal_speed(float(d), mat.density_kg_m3, mat.gravity_m_s2, air, cfg.air_drag)
                     for d in diameters_m])


def _fall(cfg: RunConfig, mat: Material, air, height_m: float, mean_d_m: float):
    """(the clock, the time limit's unit, the arrival speed) of the column top (s, s, m/s).

    The arrival is its fall over height_m released at U0 (with release_terminal: a <d>
    sphere's terminal speed), in free fall or with drag as a sphere of <d>; the limit's
    unit is that fall from rest.  The clock is the arrival, but never shorter than the free
    fall from rest, sqrt(2 H / g): the bed settles on that time whatever the speed it was
    poured at, and windows of the arrival time let a bed still moving look frozen (a 50 um
    bed released at 3 m/s: Phi steady to 1e-4 over three half-arrival rows while its bulk
    E_kin was 1.8e4 times the target; docs/protocol.md, "Release speed", "Air drag")."""
    g, u0 = mat.gravity_m_s2, cfg.release_velocity_m_s
    if cfg.release_terminal:
        u0 = drag.terminal_speed(mean_d_m, mat.density_kg_m3, g, air, cfg.air_drag)
    free_rest = fall.fall_time_s(height_m, g)
    if air is None:
        return free_rest, free_rest, fall.arrival_speed_m_s(u0, height_m, g)
    falling = functools.partial(drag.arrival, height_m, mean_d_m, mat.density_kg_m3, g, air, cfg.air_drag)
    (arrival, speed), (rest, _) = falling(u0), falling(0.0)
    return max(arrival, free_rest), rest, speed


def falls_to_s(s: Setup, falls: float) -> float:
    """A time limit of ``falls`` fall times from rest of the column top, in s: the unit of
    the limit whatever the release speed (docs/protocol.md, "Release speed")."""
    return falls * s.rest_fall_time_s


def effective_time_limit_s(cfg: RunConfig, s: Setup) -> float:
    """Simulated-time limit (s): time_limit_s, else the (resolved) preset's fall times."""
    if cfg.time_limit_s is not None:
        return cfg.time_limit_s
    return falls_to_s(s, s.preset.time_limit_falls)


def write_data_file(path: Path, s: Setup):
    """LAMMPS data file (atom_style sphere: id type diameter density x y z), with a
    Velocities section (id vx vy vz wx wy wz) when the column is released at a speed."""
    n = len(s.diameters_m)
    zhi = 1.05 * s.fill_height_m + s.diameters_m.max()
    with open(path, "w") as fh:
        fh.write(f"powderpack particles: sample {s.config.sample or s.config.psd_file or source_name(s.config)} seed {s.config.seed}\n\n")
        fh.write(f"{n} atoms\n1 atom types\n\n")
        fh.write(f"0 {s.lx_m:.17g} xlo xhi\n0 {s.lx_m:.17g} ylo yhi\n0 {zhi:.17g} zlo zhi\n\nAtoms # sphere\n\n")
        rho = s.material.density_kg_m3
        for k, (d, x) in enumerate(zip(s.diameters_m, s.positions_m), start=1):
            fh.write(f"{k} 1 {d:.17g} {rho:.17g} {x[0]:.17g} {x[1]:.17g} {x[2]:.17g}\n")
        if s.release_speeds_m_s.any():    # the release from rest has no section
            fh.write("\nVelocities\n\n")
            for k, u in enumerate(s.release_speeds_m_s, start=1):
                fh.write(f"{k} 0 0 {-u:.17g} 0 0 0\n")
