"""Classic JKR (Johnson, Kendall & Roberts 1971) as a contact-adhesion sub-model: the total
JKR force with its hysteresis, as LAMMPS ``pair_style granular ... jkr`` and EDEM's JKR v2
use it.  The NumPy twin of laws/adhesion_jkr.h; docs/model.md, "Classic JKR".

With w = 2 gamma the work of adhesion, E* = Y/(2(1 - nu^2)) and a0^3 = K = 4 pi gamma R^2/E*
(:func:`analysis.model.forces.jkr_touch_radius`):

* overlap   xi = a^2/R - sqrt(2 pi w a/E*)  (the paper's Eq. 8 is its square),
* force     F  = 4 E* a^3/(3R) - 4 sqrt(pi gamma E* a^3)  (Hertz of a, plus Eq. 6 of a),
* contact forms at xi = 0 (F = -(8/3) pi gamma R) and holds into tension down to the end
  of the stable branch, xi_c = -(3/4) (pi^2 w^2 R/E*^2)^(1/3) (F = -(5/3) pi gamma R),
* pull-off force under load control 3 pi gamma R = 1.5 pi w R, at a = (3/4)^(2/3) a0,
* one history slot, the touching flag (sign +1 on transfer),
* friction cap mu |F_ne + 2 F_po| with F_po = 3 pi gamma R, F_ne the force without damping,
* damping 2 E* a A_n dxi/dt: Eq. 2's with the JKR contact radius a for sqrt(R xi).

SI units; normal forces positive repulsive, on particle 1 along e_n.
"""
from __future__ import annotations

import numpy as np

from analysis.model import forces
from analysis.model.material import Material

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("surface_energy", "jkr_hysteresis")

#: sigma_c = -(3/4) 4^(-1/3): the end of the stable branch in scaled overlap R xi/a0^2
SIGMA_SEPARATE = -0.75 * 4.0 ** (-1.0 / 3.0)
HISTORY_SLOTS = 1
HISTORY_SIGN = 1.0


def separation_overlap(r_eff_m, mat: Material):
    """xi_c < 0 (m): a contact once made holds while xi > xi_c."""
    a0 = np.asarray(forces.jkr_touch_radius(r_eff_m, mat))
    return forces._out(SIGMA_SEPARATE * a0 * a0 / np.asarray(r_eff_m, dtype=float))


def in_contact(was_touching, overlap_m, r_eff_m, mat: Material):
    """The touch/separate rule: in contact at xi > 0, or at xi > xi_c if it was."""
    xi = np.asarray(overlap_m, dtype=float)
    held = np.asarray(was_touching, dtype=bool) & (xi > np.asarray(separation_overlap(r_eff_m, mat)))
    return forces._out((xi > 0.0) | held)


def contact_radius(overlap_m, r_eff_m, mat: Material):
    """a (m) on the stable branch at overlap xi >= xi_c (NaN below xi_c): Eq. 8's larger
    root, from the scaled quartic of :func:`analysis.model.forces._jkr_alpha`, whose
    closed form holds down to sigma_c (its discriminant 1/256 + sigma^3/27 >= 0)."""
    r = forces.validate_radius("r_eff_m", r_eff_m)
    xi = np.asarray(overlap_m, dtype=float)
    a0 = np.asarray(forces.jkr_touch_radius(r, mat))
    if not np.all(a0 > 0):    # gamma = 0: Hertz's sqrt(R xi)
        return forces._out(np.where(xi >= 0, np.sqrt(r * np.maximum(xi, 0.0)), np.nan))
    sigma = r * xi / (a0 * a0)
    ok = sigma >= SIGMA_SEPARATE
    alpha = forces._jkr_alpha(np.where(ok, sigma, 0.0))
    return forces._out(np.where(ok, a0 * alpha, np.nan))


def contact_force(contact_radius_m, r_eff_m, mat: Material, overlap_rate_m_s=0.0,
                  damping_time_s=0.0, tension_damping="allow"):
    """F (N) of a contact of radius a: 4 E* a^3/(3R) + 2 E* a A_n dxi/dt (clipped at 0 under
    ``clip``) + Eq. 6's -4 sqrt(pi gamma E* a^3)."""
    a = np.asarray(contact_radius_m, dtype=float)
    r = np.asarray(r_eff_m, dtype=float)
    e_star = forces.effective_modulus(mat)
    viscoelastic = 4.0 * e_star * a**3 / (3.0 * r) + 2.0 * e_star * a * damping_time_s * np.asarray(
        overlap_rate_m_s, dtype=float)
    if tension_damping == "clip":
        viscoelastic = np.maximum(viscoelastic, 0.0)
    return forces._out(viscoelastic + np.asarray(forces.jkr_force(a, mat)))


def normal_force(overlap_m, r_eff_m, mat: Material, touching, overlap_rate_m_s=0.0,
                 damping_time_s=0.0, tension_damping="allow"):
    """Classic JKR's normal force (N) at overlap xi for pairs that were (``touching``
    True: the unloading branch, down to xi_c) or were not (the loading branch, xi > 0)
    in contact before; 0 out of contact."""
    xi = np.asarray(overlap_m, dtype=float)
    contact = np.asarray(in_contact(touching, xi, r_eff_m, mat))
    a = np.asarray(contact_radius(np.where(contact, xi, 0.0), r_eff_m, mat))
    f = np.asarray(contact_force(a, r_eff_m, mat, overlap_rate_m_s, damping_time_s, tension_damping))
    return forces._out(np.where(contact, f, 0.0))


def pulloff_force(r_eff_m, mat: Material):
    """3 pi gamma R_eff (N, > 0): the largest tension under load control."""
    return forces._out(3.0 * np.pi * mat.surface_energy_j_m2 * np.asarray(r_eff_m, dtype=float))


def interaction_range_m(r_eff_m, mat: Material) -> float:
    """|xi_c| of the pair (m): how far beyond touch a contact holds."""
    return float(-separation_overlap(r_eff_m, mat))
