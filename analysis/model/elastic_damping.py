"""The elastic + damping aspect, NumPy twin of laws/elastic_damping.h: Hertz with
Brilliantov damping (docs/study.md Eq. 2, Eq. 4), the floor's normal force (item 5) and the
collision time of Eq. 13.  SI units; conventions: analysis.model.forces."""
from __future__ import annotations

import numpy as np

from analysis.errors import ParameterError, plain
from analysis.model.contact_pair import (_out, hertz_coefficient, validate_nonnegative,
                                         validate_radius)
from analysis.model.material import Material
from analysis.model.parameters import check

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("youngs", "poisson", "damping_time", "tension_damping")

#: Prefactor of Eq. 13 (collision time); the exact Hertz integral gives 3.218.
COLLISION_TIME_PREFACTOR = 3.21
HISTORY_SLOTS = 0


# ---------------------------------------------------------------------------
# normal viscoelastic force (Eq. 2)
# ---------------------------------------------------------------------------
def viscoelastic_normal_force(overlap_m, overlap_rate_m_s, r_eff_m, mat: Material,
                              damping_time_s, tension_damping="allow"):
    """Hertz force with Brilliantov damping (Eq. 2).

    F_n = rho_el xi^(3/2) + (3/2) A_n rho_el sqrt(xi) dxi/dt for xi > 0, else 0.

    Parameters
    ----------
    overlap_m : array_like
        Overlap xi, m.  Zero force where xi <= 0.
    overlap_rate_m_s : array_like
        d(xi)/dt, m/s (> 0 approaching, < 0 separating).
    r_eff_m : array_like
        Effective radius, m.
    mat : Material
    damping_time_s : array_like
        Damping constant A_n, s (>= 0); see
        :func:`analysis.model.collision.damping_time_from_restitution`.
    tension_damping : {"allow", "clip"}
        "allow": Eq. 2 as written (may be attractive while separating);
        "clip": the result is clipped at 0 (never attractive).

    Returns
    -------
    force_n : ndarray or scalar
        Normal force on particle 1 along e_n, N (positive = repulsive).
    """
    check("tension_damping", tension_damping)
    a_n = validate_nonnegative("damping_time_s", damping_time_s)
    rho = np.asarray(hertz_coefficient(r_eff_m, mat))
    xi = np.asarray(overlap_m, dtype=float)
    rate = np.asarray(overlap_rate_m_s, dtype=float)
    sq = np.sqrt(np.maximum(xi, 0.0))
    force = rho * sq * (xi + 1.5 * a_n * rate)          # Eq. 2
    force = np.where(xi > 0.0, force, 0.0)
    if tension_damping == "clip":
        force = np.maximum(force, 0.0)
    return _out(force)


def wall_normal_force(overlap_m, overlap_rate_m_s, r_m, mat: Material, damping_time_s,
                      tension_damping="allow"):
    """Particle-floor normal force (STUDY.md item 5): Eq. 2 with R2, m2 -> infinity.

    R_eff = R, and no attractive (JKR, vdW) term acts at walls.

    Parameters
    ----------
    overlap_m : array_like
        Penetration of the sphere into the wall, xi = R - z, m.
    overlap_rate_m_s : array_like
        d(xi)/dt, m/s.
    r_m : array_like
        Sphere radius, m.
    mat : Material
    damping_time_s : array_like
        A_n, s.
    tension_damping : {"allow", "clip"}
        As in :func:`viscoelastic_normal_force`.

    Returns
    -------
    force_n : ndarray or scalar
        Force on the particle along the wall normal, N (positive = away from wall).
    """
    r = validate_radius("r_m", r_m)
    return viscoelastic_normal_force(overlap_m, overlap_rate_m_s, r, mat, damping_time_s,
                                     tension_damping)




# ---------------------------------------------------------------------------
# time step (Eq. 13)
# ---------------------------------------------------------------------------
def collision_time(m_eff_kg, r_eff_m, mat: Material, impact_velocity_m_s=1.0):
    """Hertz collision time T_col = 3.21 (M_eff / rho_el)^(2/5) v^(-1/5) (Eq. 13), s.

    Parameters
    ----------
    m_eff_kg : array_like
        Effective mass, kg.
    r_eff_m : array_like
        Effective radius, m.
    mat : Material
    impact_velocity_m_s : array_like, optional
        Impact velocity v_imp, m/s (default 1, as in STUDY.md).

    Returns
    -------
    t_col_s : ndarray or scalar
        s.  d = 20 um glass pair: about 62 ns.  The exact undamped Hertz value has the
        prefactor 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) = 3.218.
    """
    m = np.asarray(m_eff_kg, dtype=float)
    if not np.all(np.isfinite(m) & (m > 0)):
        raise ParameterError(f"parameter m_eff_kg={plain(m_eff_kg)!r} must be finite and > 0 (kg)")
    v = np.asarray(impact_velocity_m_s, dtype=float)
    if not np.all(np.isfinite(v) & (v > 0)):
        raise ParameterError(
            f"parameter impact_velocity_m_s={plain(impact_velocity_m_s)!r} must be finite and > 0")
    rho = np.asarray(hertz_coefficient(r_eff_m, mat))
    return _out(COLLISION_TIME_PREFACTOR * (m / rho) ** 0.4 * v**-0.2)   # Eq. 13
