"""The non-contact attraction, NumPy twin of laws/noncontact_hamaker.h: the Hamaker
sphere-sphere van der Waals force (Hamaker 1937; docs/study.md item 4, Eq. 10), acting for
h <= D_max with h* = max(h, D_min).  Range D_max, no history slots.  SI units."""
from __future__ import annotations

import numpy as np

from analysis.model.contact_pair import _out, validate_radius
from analysis.model.material import Material

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("hamaker", "dmin", "dmax", "vdw_contact")
HISTORY_SLOTS = 0


# ---------------------------------------------------------------------------
# van der Waals (Hamaker 1937), STUDY.md item 4, Eq. 10
# ---------------------------------------------------------------------------
def _hamaker_xy(h, r1, r2):
    x = h * (h + 2.0 * (r1 + r2))          # h^2 + 2 R1 h + 2 R2 h = r^2 - (R1 + R2)^2
    y = x + 4.0 * r1 * r2                  # r^2 - (R1 - R2)^2
    return x, y


def hamaker_energy(h_m, r1_m, r2_m, hamaker_j):
    """Hamaker (1937) sphere-sphere interaction energy (unclamped, no cut-off).

    U = -(A_H/6) [2 R1 R2 / x + 2 R1 R2 / y + ln(x / y)],
    x = h^2 + 2 R1 h + 2 R2 h, y = x + 4 R1 R2.

    Parameters
    ----------
    h_m : array_like
        Surface separation h > 0, m.
    r1_m, r2_m : array_like
        Radii, m.
    hamaker_j : float
        Hamaker constant A_H, J.

    Returns
    -------
    energy_j : ndarray or scalar
        J, negative; -dU/dh is :func:`hamaker_sphere_force`.  Small-h limit
        -A_H R_eff / (6 h).
    """
    r1 = validate_radius("r1_m", r1_m)
    r2 = validate_radius("r2_m", r2_m)
    h = np.asarray(h_m, dtype=float)
    x, y = _hamaker_xy(h, r1, r2)
    p2 = 2.0 * r1 * r2
    # ln(x/y) = -log1p(4 R1 R2 / x), accurate for all h
    return _out(-hamaker_j / 6.0 * (p2 / x + p2 / y - np.log1p(2.0 * p2 / x)))


def hamaker_sphere_force(h_m, r1_m, r2_m, hamaker_j):
    """Hamaker sphere-sphere force at separation h (unclamped, no cut-off), = -dU/dh.

    F = -(A_H/6) 64 R1^3 R2^3 (h + R1 + R2) / (x^2 y^2), x, y as in :func:`hamaker_energy`
    (STUDY.md item 4 with h* replaced by h).

    Returns
    -------
    force_n : ndarray or scalar
        N, negative (attractive).  Small-h limit -A_H R_eff / (6 h^2) (1 - h/R_eff + ...).
    """
    r1 = validate_radius("r1_m", r1_m)
    r2 = validate_radius("r2_m", r2_m)
    h = np.asarray(h_m, dtype=float)
    x, y = _hamaker_xy(h, r1, r2)
    p = r1 * r2
    return _out(-hamaker_j / 6.0 * 64.0 * p**3 * (h + r1 + r2) / (x * x * y * y))


def hamaker_force(h_m, r1_m, r2_m, mat: Material):
    """Non-bonded van der Waals force of the model (STUDY.md item 4, Eq. 10).

    F_vdW = Hamaker force at h* = max(h, D_min) for h <= D_max, 0 for h > D_max.

    Parameters
    ----------
    h_m : array_like
        Surface separation h = -xi, m (any sign; h <= 0 means overlapping).
    r1_m, r2_m : array_like
        Radii, m.
    mat : Material
        Supplies ``hamaker_j`` (A_H), ``d_min_m``, ``d_max_m``.

    Returns
    -------
    force_n : ndarray or scalar
        N along e_n, <= 0 (attractive); constant = F(D_min) for h <= D_min, exactly 0
        for h > D_max.
    """
    h = np.asarray(h_m, dtype=float)
    h_star = np.maximum(h, mat.d_min_m)                      # h* = max(h, D_min)
    f = np.asarray(hamaker_sphere_force(h_star, r1_m, r2_m, mat.hamaker_j))
    return _out(np.where(h <= mat.d_max_m, f, 0.0))          # cut-off at D_max


