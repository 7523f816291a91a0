"""Two-particle checks run in LAMMPS with the powderpack plugin.

- quasi-static normal force curve (``powderpack forces --engine lammps``),
- head-on collision: coefficient of restitution (``powderpack restitution``),
- attractive capture from rest 20 nm apart (``powderpack capture``), the time-step
  convergence check of STUDY.md's caution.

Particle 1 sits at the origin, particle 2 on the +x axis, so e_n = (r1 - r2)/|r1 - r2|
= -x and the normal force on 1 along e_n is -f1_x.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from analysis.errors import ParameterError, plain
from analysis.model import forces as npforces
from analysis.model.material import GLASS, Material
from analysis.sample.psd import UM
from powderpack.engine import new_lammps
from powderpack.lammps_input import (LawSettings, header, interaction_range_m, neighbor_skin_m,
                                     pair_style_command)

TIME_STEP_FRACTION = 50.0       # Eq. 13: dt = T_col / 50
REFERENCE_IMPACT_M_S = 1.0      # Eq. 13: v_imp = 1 m/s, the least reference impact speed


def reference_impact_speed(release_velocity_m_s: float, fill_height_m: float,
                           gravity_m_s2: float) -> float:
    """The impact speed (m/s) of Eq. 13's T_col for a column of height H released at U0:
    max(1 m/s, U0 + sqrt(2 g H)), a bound on any arrival speed (sqrt(U0^2 + 2 g H) at
    most), so that the fastest impact is resolved; 1 m/s for every release from rest."""
    return max(REFERENCE_IMPACT_M_S, release_velocity_m_s + math.sqrt(2 * gravity_m_s2 * fill_height_m))


def _check_diameter(name: str, d_m: float) -> None:
    if not (d_m > 0 and math.isfinite(d_m)):
        raise ParameterError(f"{name}={d_m!r}: a particle diameter must be a positive number")


def eq13_time_step(d_small_m: float, mat: Material = GLASS) -> float:
    """Eq. 13 time step T_col/50 for two particles of the smallest diameter at 1 m/s (s)."""
    _check_diameter("d_small", d_small_m)
    r = 0.5 * d_small_m
    m = npforces.sphere_mass(r, mat)
    t_col = npforces.collision_time(0.5 * m, 0.5 * r, mat, REFERENCE_IMPACT_M_S)
    return float(t_col) / TIME_STEP_FRACTION


def pair_collision_time(d1_m: float, d2_m: float, mat: Material, v_m_s: float) -> float:
    r1, r2 = 0.5 * d1_m, 0.5 * d2_m
    m1, m2 = npforces.sphere_mass(r1, mat), npforces.sphere_mass(r2, mat)
    return float(npforces.collision_time(m1 * m2 / (m1 + m2), r1 * r2 / (r1 + r2), mat, v_m_s))


class TwoParticles:
    """Two spheres in a LAMMPS box (no gravity, no floor), particle 2 on the +x axis."""

    def __init__(self, d1_m: float, d2_m: float, mat: Material, law: LawSettings,
                 separation_m: float, dt_s: float | None = None, nprocs_comm=None):
        _check_diameter("d1", d1_m)
        _check_diameter("d2", d2_m)
        self.d1, self.d2, self.mat, self.law = d1_m, d2_m, mat, law
        self.lmp = new_lammps()
        half = 2.0 * (d1_m + d2_m) + 4.0 * mat.d_max_m
        x2 = 0.5 * (d1_m + d2_m) + separation_m
        skin = neighbor_skin_m(mat, law, min(d1_m, d2_m), max(d1_m, d2_m))
        cmds = f"""
{_held_pair(half, x2, d1_m, d2_m, mat)}
{pair_style_command(mat, law)}
pair_coeff * *
comm_modify vel yes
neighbor {skin:.17g} bin
neigh_modify every 1 delay 0 check yes
fix integrate all nve/sphere
compute ke all ke
compute rot all erotate/sphere
variable ekin equal c_ke+c_rot
thermo_style custom step v_ekin
thermo 0
"""
        if dt_s is not None:
            cmds += f"timestep {dt_s:.17g}\n"
        self.lmp.commands_string(cmds)

    def close(self):
        self.lmp.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- state access (by tag, independent of local order) --
    def _by_tag(self, name):
        ids = self.lmp.numpy.extract_atom("id")
        arr = np.array(self.lmp.numpy.extract_atom(name), dtype=float)
        order = np.argsort(ids[: len(arr)])
        return arr[order]

    def positions(self):
        return self._by_tag("x")

    def velocities(self):
        return self._by_tag("v")

    def spins(self):
        return self._by_tag("omega")

    def forces(self):
        return self._by_tag("f")

    def place(self, separation_m: float) -> float:
        """Put particle 2 at surface separation h; returns the realised h (exact in double)."""
        x2 = 0.5 * (self.d1 + self.d2) + separation_m
        self.lmp.command(f"set atom 2 x {x2:.17g} y 0 z 0")
        return x2 - 0.5 * (self.d1 + self.d2)

    def set_velocity(self, tag: int, vx: float, vy: float = 0.0, vz: float = 0.0):
        self.lmp.command(f"set atom {tag} vx {vx:.17g} vy {vy:.17g} vz {vz:.17g}")

    def overlap(self) -> float:
        x = self.positions()
        return 0.5 * (self.d1 + self.d2) - float(np.linalg.norm(x[0] - x[1]))

    def kinetic_energy(self) -> float:
        return float(self.lmp.extract_variable("ekin"))

    def run(self, steps: int):
        self.lmp.command(f"run {int(steps)} pre no post no")


def lammps_normal_force_curve(d1_m: float, d2_m: float, h_m: np.ndarray, mat: Material,
                              law: LawSettings):
    """Normal force on particle 1 along e_n (N, positive repulsive) computed by the plugin
    at rest for each surface separation h (m).  Returns (h_realised_m, fn_N)."""
    h_m = np.asarray(h_m, dtype=float)
    h_real = np.empty_like(h_m)
    fn = np.empty_like(h_m)
    with TwoParticles(d1_m, d2_m, mat, law, separation_m=float(h_m[0])) as sys2:
        sys2.lmp.command("run 0")
        for k, h in enumerate(h_m):
            h_real[k] = sys2.place(float(h))
            sys2.lmp.command("run 0 post no")
            fn[k] = -sys2.forces()[0, 0]
    return h_real, fn


def force_grid(d1_m: float, d2_m: float, mat: Material, n: int = 400) -> np.ndarray:
    """Surface separations from 1.2 D_max down to an overlap of 1 % of R_eff (m), dense
    near contact: geometric in h on each side of h = 0, plus points bracketing D_max
    and D_min.  Sorted descending."""
    r_eff = 0.25 * d1_m * d2_m / (0.5 * (d1_m + d2_m))
    n_sep = n // 2
    n_ovl = n - n_sep
    sep = np.geomspace(1.2 * mat.d_max_m, 1e-3 * mat.d_min_m, n_sep)
    ovl = -np.geomspace(1e-3 * mat.d_min_m, 0.01 * r_eff, n_ovl)
    extra = np.array([mat.d_max_m * (1 + 1e-6), mat.d_max_m * (1 - 1e-6),
                      mat.d_min_m * (1 + 1e-6), mat.d_min_m * (1 - 1e-6)])
    return np.unique(np.concatenate([sep, ovl, extra]))[::-1]


@dataclasses.dataclass
class CollisionResult:
    e_measured: float
    e_target: float | None
    v_in_m_s: float
    v_out_m_s: float
    contact_time_s: float
    steps: int
    dt_s: float
    ke_ratio: float


def head_on_collision(d_m: float, v_m_s: float, mat: Material, law: LawSettings,
                      dt_s: float | None = None, e_target: float | None = None,
                      d2_m: float | None = None) -> CollisionResult:
    """Head-on collision at relative speed v (m/s); measures e = v_out/v_in in LAMMPS."""
    d2_m = d_m if d2_m is None else d2_m
    if not (v_m_s > 0 and math.isfinite(v_m_s)):
        raise ParameterError(f"v={v_m_s!r}: the impact velocity must be > 0 m/s")
    t_col = pair_collision_time(d_m, d2_m, mat, v_m_s)
    if dt_s is None:
        dt_s = eq13_time_step(min(d_m, d2_m), mat)
    gap = 0.02 * t_col * v_m_s    # touch after ~1 % of a collision time
    with TwoParticles(d_m, d2_m, mat, law, separation_m=gap, dt_s=dt_s) as s:
        m1 = npforces.sphere_mass(0.5 * d_m, mat)
        m2 = npforces.sphere_mass(0.5 * d2_m, mat)
        # centre-of-mass frame: total momentum zero
        s.set_velocity(1, v_m_s * m2 / (m1 + m2))
        s.set_velocity(2, -v_m_s * m1 / (m1 + m2))
        s.lmp.command("run 0")
        ke0 = s.kinetic_energy()
        chunk = max(10, int(0.05 * t_col / dt_s))
        steps, touched, t_touch, t_sep = 0, False, None, None
        max_steps = int(50 * t_col / dt_s) + 1000
        while steps < max_steps:
            s.run(chunk)
            steps += chunk
            ov = s.overlap()
            if ov > 0 and not touched:
                touched, t_touch = True, steps * dt_s
            if touched and ov < 0:
                v = s.velocities()
                if v[1, 0] - v[0, 0] > 0:    # separating
                    t_sep = steps * dt_s
                    break
        v = s.velocities()
        v_out = float(v[1, 0] - v[0, 0])
        ke1 = s.kinetic_energy()
    e = v_out / v_m_s if t_sep is not None else 0.0
    return CollisionResult(e, e_target, v_m_s, v_out, (t_sep or 0) - (t_touch or 0), steps, dt_s,
                           ke1 / ke0)


@dataclasses.dataclass
class CaptureResult:
    at_rest: bool
    dt_s: float
    sim_time_s: float
    steps: int
    final_overlap_m: float
    peak_ke_j: float
    final_ke_j: float
    equilibrium_overlap_m: float | None = None


def capture(d1_m: float, d2_m: float, dt_s: float, mat: Material, law: LawSettings,
            gap_m: float = 20e-9, rest_fraction: float = 1e-3,
            max_time_s: float = 1e-3) -> CaptureResult:
    """Release two particles at rest gap_m apart and follow them until the kinetic energy
    averaged over a window of several contact periods stays below rest_fraction of its
    peak (window average, so the oscillation's turning points do not count as rest).
    A pair in a shallow well (weak adhesion on a soft contact: 25 um, gamma = 0.003 J/m^2,
    Y/200) rings down with a kinetic-energy decay time of about 50 us, hence max_time_s."""
    if not (dt_s > 0 and math.isfinite(dt_s)):
        raise ParameterError(f"dt={dt_s!r}: the time step must be > 0 s")
    t_col = pair_collision_time(d1_m, d2_m, mat, 0.1)
    window = max(20, int(math.ceil(4.0 * t_col / dt_s)))
    with TwoParticles(d1_m, d2_m, mat, law, separation_m=gap_m, dt_s=dt_s) as s:
        s.lmp.command(f"fix keavg all ave/time 1 {window} {window} v_ekin")
        s.lmp.command("run 0")
        peak, steps, at_rest, ke = 0.0, 0, False, 0.0
        max_steps = int(max_time_s / dt_s)
        while steps < max_steps:
            s.run(window)
            steps += window
            ke = float(s.lmp.extract_fix("keavg", 0, 0))
            peak = max(peak, ke)
            if peak > 0 and s.overlap() > 0 and ke < rest_fraction * peak:
                at_rest = True
                break
        ov = s.overlap()
    return CaptureResult(at_rest, dt_s, steps * dt_s, steps, ov, peak, ke)


def capture_time_step(d1_m: float, d2_m: float, mat: Material, law: LawSettings,
                      tolerance: float = 0.01, max_halvings: int = 8, dt_start_s: float | None = None):
    """Largest dt = dt_start/2^k at which the capture of (d1, d2) comes to rest and its final
    overlap changes by less than `tolerance` (relative) when dt is halved.
    Returns (dt, list of (dt, CaptureResult))."""
    dt = eq13_time_step(min(d1_m, d2_m), mat) if dt_start_s is None else dt_start_s
    tried = []
    prev = capture(d1_m, d2_m, dt, mat, law)
    tried.append((dt, prev))
    for _ in range(max_halvings):
        half = capture(d1_m, d2_m, 0.5 * dt, mat, law)
        tried.append((0.5 * dt, half))
        if (prev.at_rest and half.at_rest and half.final_overlap_m > 0
                and abs(prev.final_overlap_m - half.final_overlap_m) < tolerance * half.final_overlap_m):
            return dt, tried
        dt, prev = 0.5 * dt, half
    raise ParameterError(f"the capture check of d1={d1_m / UM:.3g} um, d2={d2_m / UM:.3g} um did not "
                         f"come to rest with a converged overlap down to dt={dt:.3g} s; "
                         f"give the time step (--dt-s)")


@dataclasses.dataclass
class ObliqueResult:
    """Outcome of a collision from beyond the interaction range to beyond it again.

    e_normal = -v_n,out / v_n,in and e_tangential = v_t,out / v_t,in of the relative
    velocity of the centres (0 and NaN if the pair stays together: stuck); spin_rad_s =
    the y-component of particle 1's angular velocity afterwards (rad/s); steps, dt_s."""

    stuck: bool
    e_normal: float
    e_tangential: float
    spin_rad_s: float
    steps: int
    dt_s: float


def oblique_collision(d_m: float, v_normal_m_s: float, v_tangential_m_s: float, mat: Material,
                      law: LawSettings, dt_fraction: float = TIME_STEP_FRACTION,
                      max_contact_times: float = 400.0) -> ObliqueResult:
    """Two equal spheres approach along x at relative speed v_normal with a relative
    sliding velocity v_tangential along z, from a surface gap just beyond the interaction
    range (D_max for jkr+vdw, so the Hamaker pull of the approach and the separation is
    in), and are followed until they have separated beyond that range again, or for
    ``max_contact_times`` collision times of Eq. 13 (then: stuck).  dt = T_col /
    dt_fraction with T_col of Eq. 13 at the impact speed (50: the study's Eq. 13 step; the
    force jump at touch, JKR's 8 pi gamma R_eff, costs an energy error up to about
    F_jump v dt / 2 at the step it falls in, so e near the sticking velocity converges
    only as dt -> 0)."""
    for name, value in (("v_normal", v_normal_m_s), ("v_tangential", v_tangential_m_s)):
        if not (value >= 0 and math.isfinite(value)):
            raise ParameterError(f"{name}={plain(value)!r}: a speed must be a number >= 0 m/s")
    if not v_normal_m_s > 0:
        raise ParameterError(f"v_normal={plain(v_normal_m_s)!r}: the approach speed must be > 0 m/s")
    t_col = pair_collision_time(d_m, d_m, mat, v_normal_m_s)
    if not (dt_fraction > 0 and math.isfinite(dt_fraction)):
        raise ParameterError(f"dt_fraction={plain(dt_fraction)!r} must be a positive number")
    dt_s = t_col / dt_fraction
    reach = interaction_range_m(mat, law, d_m)
    # the first touch 0.3 of a step into the run: away from a step boundary, where round-off
    # would decide in which step the force jump at touch falls
    gap = reach * (1.0 + 1e-6) + 0.3 * v_normal_m_s * dt_s
    approach_steps = int(gap / v_normal_m_s / dt_s)
    with TwoParticles(d_m, d_m, mat, law, separation_m=gap, dt_s=dt_s) as s:
        s.set_velocity(1, 0.5 * v_normal_m_s, 0.0, 0.5 * v_tangential_m_s)
        s.set_velocity(2, -0.5 * v_normal_m_s, 0.0, -0.5 * v_tangential_m_s)
        s.lmp.command("run 0")
        chunk = max(10, int(0.25 * t_col / dt_s))
        steps, touched, separated = 0, False, False
        max_steps = approach_steps * 4 + int(max_contact_times * t_col / dt_s)
        while steps < max_steps:
            s.run(chunk)
            steps += chunk
            x = s.positions()
            h = float(np.linalg.norm(x[1] - x[0])) - d_m
            touched = touched or h < 0
            if touched and h > reach:
                separated = True
                break
        x, v = s.positions(), s.velocities()
        n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
        dv = v[1] - v[0]
        omega = s.spins()
    if not separated:
        return ObliqueResult(True, 0.0, math.nan, float(omega[0, 1]), steps, dt_s)
    v_n = float(dv @ n)
    v_t = dv - v_n * n
    e_t = float(-v_t[2] / v_tangential_m_s) if v_tangential_m_s > 0 else math.nan
    return ObliqueResult(False, v_n / v_normal_m_s, e_t, float(omega[0, 1]), steps, dt_s)


def _held_pair(half_m: float, x2_m: float, d1_m: float, d2_m: float, mat: Material) -> str:
    """The input of two spheres in a closed box of half-width ``half_m``, particle 1 at the
    origin and particle 2 at x = ``x2_m``, not sorted (so that tags keep their order)."""
    return f"""{header("f f f", atom_modify="map array sort 0 0")}
region box block {-half_m:.17g} {half_m:.17g} {-half_m:.17g} {half_m:.17g} {-half_m:.17g} {half_m:.17g}
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {x2_m:.17g} 0 0 units box
set atom 1 diameter {d1_m:.17g}
set atom 2 diameter {d2_m:.17g}
set type 1 density {mat.density_kg_m3:.17g}"""


def prescribed_path_forces(d1_m: float, d2_m: float, h_path_m: np.ndarray, mat: Material,
                           pair_commands: str, skin_m: float):
    """Normal force on particle 1 along e_n (N) as particle 2 is carried along the surface
    separations ``h_path_m`` (m) at rest, one force step per point, so that contact
    histories (a touching flag, a tangential spring) follow the path.  ``pair_commands``
    set the pair style (ours, or LAMMPS's native ``pair_style granular``).  No integrator:
    the particles are where they are put.  Returns (h_realised_m, fn_N)."""
    _check_diameter("d1", d1_m)
    _check_diameter("d2", d2_m)
    half = 2.0 * (d1_m + d2_m) + 4.0 * mat.d_max_m
    lmp = new_lammps()
    h_real, fn = np.empty(len(h_path_m)), np.empty(len(h_path_m))
    try:
        lmp.commands_string(f"""
{_held_pair(half, 0.5 * (d1_m + d2_m) + float(h_path_m[0]), d1_m, d2_m, mat)}
{pair_commands}
comm_modify vel yes
neighbor {skin_m:.17g} bin
neigh_modify every 1 delay 0 check yes
timestep 1e-12
thermo 0
""")
        for k, h in enumerate(np.asarray(h_path_m, dtype=float)):
            x2 = 0.5 * (d1_m + d2_m) + h
            lmp.command(f"set atom 2 x {x2:.17g} y 0 z 0")
            lmp.command("run 1")
            ids = lmp.numpy.extract_atom("id")
            f = lmp.numpy.extract_atom("f")
            h_real[k] = x2 - 0.5 * (d1_m + d2_m)
            fn[k] = -f[list(ids[:2]).index(1), 0]
    finally:
        lmp.close()
    return h_real, fn


def rolling_pair_torques(d_m: float, overlap_m: float, spin_rad_s: float, steps: int, dt_s: float,
                         mat: Material, pair_commands: str, swap_at: int | None = None) -> np.ndarray:
    """Torques (N m) on both particles, one row per step (shape steps x 2 x 3), of two
    spheres of diameter ``d_m`` held at ``overlap_m`` on the x axis and spun about z as a
    rolling pair: w1 = +spin, w2 = -spin, so that the contact point does not slide (the
    tangential force stays 0) and w1 - w2 = 2 spin drives the rolling history.  No
    integrator: positions and spins stay as set.  ``pair_commands`` set the pair style
    (ours, or LAMMPS's native ``pair_style granular``).  ``swap_at`` (a step, or None):
    particle 2 on the -x side instead, and after that step the atoms are sorted in space,
    which reverses their local order: the contact passes from particle 1's neighbour list
    to particle 2's, and its history is read from the other side (the sign on transfer)."""
    _check_diameter("d", d_m)
    half = 4.0 * d_m + 4.0 * mat.d_max_m
    lmp = new_lammps()
    out = np.empty((steps, 2, 3))
    try:
        lmp.commands_string(f"""
{_held_pair(half, (d_m - overlap_m) * (1 if swap_at is None else -1), d_m, d_m, mat)}
set atom 1 omega 0 0 {spin_rad_s:.17g}
set atom 2 omega 0 0 {-spin_rad_s:.17g}
{pair_commands}
comm_modify vel yes
neighbor {0.1 * d_m:.17g} bin
neigh_modify every 1 delay 0 check yes
timestep {dt_s:.17g}
thermo 0
run 0 post no
""")
        for k in range(steps):
            if k == swap_at:
                lmp.command(f"atom_modify sort 1 {0.5 * d_m:.17g}")
            lmp.command("run 1 post no" + (" pre no" if k != swap_at else ""))
            ids = lmp.numpy.extract_atom("id")
            torque = np.array(lmp.numpy.extract_atom("torque"), dtype=float)[:2]
            out[k] = torque[np.argsort(ids[:2])]
    finally:
        lmp.close()
    return out


def incline_run(d_m: float, theta_rad: float, times_s, mat: Material, law: LawSettings,
                dt_s: float) -> np.ndarray:
    """A sphere of diameter ``d_m`` released at rest on the floor (fix powder/floor) under
    gravity tilted by ``theta_rad`` (down the slope along +x): the sphere on an incline.
    It starts at the overlap where Hertz carries m g cos(theta).  Returns the downhill
    displacement (m) at each of ``times_s`` (increasing)."""
    _check_diameter("d", d_m)
    r = 0.5 * d_m
    mass = mat.density_kg_m3 * np.pi / 6.0 * d_m ** 3
    e_star = mat.youngs_pa / (2.0 * (1.0 - mat.poisson ** 2))
    weight_n = mass * mat.gravity_m_s2 * np.cos(theta_rad)
    overlap = (weight_n / (4.0 / 3.0 * e_star * np.sqrt(r))) ** (2.0 / 3.0)
    half = 4.0 * d_m
    lmp = new_lammps()
    out = np.empty(len(times_s))
    try:
        lmp.commands_string(f"""
{header("p p f", atom_modify="map array")}
region box block {-half:.17g} {half:.17g} {-half:.17g} {half:.17g} 0 {2 * d_m:.17g}
create_box 1 box
create_atoms 1 single 0 0 {r - overlap:.17g} units box
set atom 1 diameter {d_m:.17g}
set type 1 density {mat.density_kg_m3:.17g}
{pair_style_command(mat, law)}
pair_coeff * *
fix floor all powder/floor zplane 0.0
fix g all gravity {mat.gravity_m_s2:.17g} vector {np.sin(theta_rad):.17g} 0 {-np.cos(theta_rad):.17g}
fix integrate all nve/sphere
comm_modify vel yes
neighbor {0.1 * d_m:.17g} bin
timestep {dt_s:.17g}
thermo 0
""")
        done = 0
        for k, t in enumerate(times_s):
            steps = int(round(t / dt_s)) - done
            lmp.command(f"run {steps} pre no post no")
            done += steps
            out[k] = float(lmp.numpy.extract_atom("x")[0, 0])
    finally:
        lmp.close()
    return out
