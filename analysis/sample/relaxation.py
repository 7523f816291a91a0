"""When a deposition has relaxed: the three criteria of docs/protocol.md ("End of a run"),
for any engine (powderpack.deposit with LAMMPS, yade_scripts/deposit.py with YADE).

Checked every 1/200 of the fall time T_fall of the column top (its arrival time when the
column is released at a speed U0, analysis.model.fall.fall_time_s):

1. kinetic energy: after T_fall, E_kin of all but the most energetic particles (rattlers)
   below the target at ``KE_CHECKS`` consecutive checks;
2. frozen packing: after 2 T_fall, Phi and z_max of the bed (rows every T_fall / 2) change
   by less than the tolerance over a whole fall time, with E_kin not growing;
3. frozen contacts: after 2 T_fall, at most the tolerance fraction of the contacts made or
   broken in each of the last two half fall times.

With U0 > 0 or an air drag none of them holds while a particle is in flight
(``flight_blocks``).

NumPy only (YADE's Python imports it): no SciPy, no LAMMPS, no powderpack.
"""
from __future__ import annotations

import math

import numpy as np

KE_CHECKS = 3            # consecutive checks below the target: 3/200 of a fall time
HISTORY_INTERVAL = 0.5   # a history row every half fall time
FROZEN_AFTER = 2.0       # the frozen rules apply after two fall times
KE_GROWTH = 1.5          # frozen packing: E_kin of the bulk at most this factor up over the rows


def flight_blocks(release_velocity_m_s: float, n_airborne: int, air_drag: bool = False) -> bool:
    """Whether particles in flight keep a run from relaxing: one released at a speed, or
    falling through air.  With U0 > 0 a rebound lasts up to ~2 e U0 / g (under the lid,
    up to ~2 fall times from rest), far longer than the arrival time that sets the
    criteria's windows; with drag the fines fall far slower than the <d> sphere that sets
    the clock.  So no criterion may hold while a particle is in flight.  From rest in
    vacuum a flight lasts at most about the two fall times the frozen rules wait, and
    particles left bouncing on the surface are the rattlers of criterion 1: the rules stay
    as they are (docs/protocol.md, "Release speed")."""
    return flights_matter(release_velocity_m_s, air_drag) and n_airborne > 0


def flights_matter(release_velocity_m_s: float, air_drag: bool = False) -> bool:
    """Whether particles in flight can keep the run from relaxing (``flight_blocks``)."""
    return release_velocity_m_s > 0 or air_drag


def kinetic_energies(v_m_s: np.ndarray, omega_rad_s: np.ndarray, radii_m: np.ndarray,
                     masses_kg: np.ndarray) -> np.ndarray:
    """Kinetic energy (J) of each solid sphere, translation + rotation:
    E_i = m_i |v_i|^2 / 2 + m_i r_i^2 |omega_i|^2 / 5.

    v_m_s, omega_rad_s: (N, 3); radii_m, masses_kg: (N,).  Returns (N,)."""
    m, r = masses_kg, radii_m
    return 0.5 * m * (v_m_s * v_m_s).sum(axis=1) + 0.2 * m * r * r * (omega_rad_s * omega_rad_s).sum(axis=1)


def bulk_kinetic_energy(per_particle_j: np.ndarray, n_excluded: int) -> float:
    """Sum (J) of the (N,) kinetic energies without the ``n_excluded`` largest (the rattlers:
    loose particles whose e(v) -> 1 as v -> 0 keep moving long after the packing is fixed);
    0 when all are excluded."""
    keep = len(per_particle_j) - n_excluded
    if keep <= 0:
        return 0.0
    return float(np.partition(per_particle_j, keep - 1)[:keep].sum())


def drift_speed(v_m_s: np.ndarray, masses_kg: np.ndarray) -> float:
    """Horizontal drift |sum m v_xy| / sum m (m/s) of the whole bed, v_m_s (N, 3).  The floor
    is the only horizontal external force: a drift that grows means momentum is being made."""
    m = masses_kg
    return float(np.hypot(*(m[:, None] * v_m_s[:, :2]).sum(axis=0)) / m.sum())


def ke_target_j(ke_relative: float, masses_kg: np.ndarray, gravity_m_s2: float,
                mean_d_m: float) -> float:
    """Kinetic-energy target (J): ke_relative N <m> g <d>."""
    return ke_relative * float(masses_kg.mean()) * len(masses_kg) * gravity_m_s2 * mean_d_m


def n_rattlers(rattler_fraction: float, n_particles: int) -> int:
    """How many of the most energetic particles the kinetic-energy criterion leaves out
    (at least one)."""
    return max(1, int(math.ceil(rattler_fraction * n_particles)))


def checks_below(below: int, t_s: float, fall_time_s: float, ke_bulk_j: float,
                 target_j: float) -> int:
    """The count of consecutive checks below the target after this one (criterion 1): one
    more if t > T_fall and ke_bulk < target, else 0.  Relaxed at ``KE_CHECKS``."""
    return below + 1 if t_s > fall_time_s and ke_bulk_j < target_j else 0


def history_due(n_rows: int, t_s: float, fall_time_s: float) -> bool:
    """Whether a history row is due at t: one row per ``HISTORY_INTERVAL`` fall times."""
    return n_rows < int(t_s / (HISTORY_INTERVAL * fall_time_s))


def packing_row(t_s: float, bed: dict, ke_j: float, ke_bulk_j: float) -> list:
    """The history row [t, phi, z_max, ke, ke_bulk, bed_lift] (s, -, m, J, J, m) of the bed
    ``bed`` of analysis.sample.packing.bed_packing (Eq. 11 in the bed's own frame)."""
    eq11 = bed["eq11"]
    return [t_s, float(eq11["phi_mean"]), float(eq11["z_max_m"]), ke_j, ke_bulk_j, bed["bed_lift_m"]]


def frozen_rules_apply(t_s: float, fall_time_s: float) -> bool:
    """Criteria 2 and 3 are tried only after ``FROZEN_AFTER`` fall times."""
    return t_s > FROZEN_AFTER * fall_time_s


def packing_frozen(history, tolerance: float) -> bool:
    """Criterion 2 on history rows [t, phi, z_max, ke, ke_bulk, bed_lift] (every half fall
    time): over the last three rows ptp(phi) < tolerance, ptp(z_max) / mean(z_max) <
    tolerance and ke_bulk at most ``KE_GROWTH`` times its first value.

    Only rows measured in the bed's own frame (with the bed_lift column) are compared:
    rows without it were measured from the floor, where a hopping cake moves z_max."""
    if len(history) < 3 or any(len(row) < 6 for row in history[-3:]):
        return False
    last = np.array(history[-3:], dtype=float)
    dphi = np.ptp(last[:, 1])
    dz = np.ptp(last[:, 2]) / last[:, 2].mean()
    return bool(dphi < tolerance and dz < tolerance and last[-1, 4] <= KE_GROWTH * last[0, 4])


def contacts_frozen(history, tolerance: float) -> bool:
    """Criterion 3 on history rows [t, n_contacts, n_changed] (every half fall time);
    n_changed is the number of contacts made or broken since the row before (-1: not known).

    Frozen when, over each of the last two half fall times (a whole fall time), at most
    ``tolerance`` of the contacts changed: the packing has not rearranged, though a rigid
    cake may still hop and slide on the floor and vibrate
    (docs/notes/2026-12-17-hopping-cake.md)."""
    if len(history) < 2:
        return False
    return all(n > 0 and 0 <= changed <= tolerance * n for _, n, changed in history[-2:])
