"""The paper's JKR as a contact-adhesion aspect, NumPy twin of laws/adhesion_jkr_paper.h:
Eq. 6 of the contact radius of the quartic Eq. 8 (solved in closed form), added to Eq. 2;
it acts for xi > 0 and switches on with its finite value at a0 = a(0+) (docs/study.md
item 3).  No history slots, range 0.  SI units; conventions: analysis.model.forces."""
from __future__ import annotations

import numpy as np

from analysis.model.contact_pair import _out, validate_radius
from analysis.model.material import Material

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("youngs", "poisson", "surface_energy")
HISTORY_SLOTS = 0


# ---------------------------------------------------------------------------
# JKR (Eqs. 6, 8)
# ---------------------------------------------------------------------------
def jkr_stiffness_constant(r_eff_m, mat: Material):
    """K = 8 (1 - nu^2) pi gamma R_eff^2 / Y, m^3: minus the linear coefficient of Eq. 8.

    Eq. 8 reads (a^2 - R_eff xi)^2 = K a because its constant term equals the square of
    half its quadratic coefficient.
    """
    r = validate_radius("r_eff_m", r_eff_m)
    return _out(8.0 * (1.0 - mat.poisson**2) * np.pi * mat.surface_energy_j_m2 * r**2
                / mat.youngs_pa)


def jkr_touch_radius(r_eff_m, mat: Material):
    """Contact radius at first touch, a0 = a(xi -> 0+) = K^(1/3), m (Eq. 8 at xi = 0).

    a0 = (8 (1 - nu^2) pi gamma R_eff^2 / Y)^(1/3).
    """
    return _out(np.cbrt(jkr_stiffness_constant(r_eff_m, mat)))


def _jkr_alpha(sigma):
    """Larger real root alpha of (alpha^2 - sigma)^2 = alpha for sigma >= 0 (scaled Eq. 8).

    With a = a0 alpha and sigma = R_eff xi / a0^2, Eq. 8 becomes
    (alpha^2 - sigma)^2 = alpha.  The larger root (alpha > sqrt(sigma)) lies on the
    branch alpha^2 - sigma = +sqrt(alpha); with u = sqrt(alpha) this is the depressed
    quartic u^4 - u - sigma = 0, solved by Ferrari's method.  Its resolvent cubic
    m^3 + sigma m - 1/8 = 0 has a single real root (P = sigma >= 0), obtained by
    Cardano in the cancellation-free form m = (1/8) / (A^2 + A B + B^2),
    A = cbrt(1/16 + sqrt(1/256 + sigma^3/27)), B = sigma / (3 A).  Then
    u^4 - u - sigma = (u^2 + m)^2 - (sqrt(2m) u + 1/(2 sqrt(2m)))^2 and
    u = [sqrt(2m) + sqrt(2/sqrt(2m) - 2m)] / 2.  Every step adds positive terms, so the
    result has full relative accuracy for any sigma >= 0 (sigma = 0 gives alpha = 1).
    """
    sigma = np.asarray(sigma, dtype=float)
    big = sigma > 1e100   # avoid overflow of sigma^3; asymptote alpha = sqrt(sigma) + ...
    s = np.where(big, 0.0, sigma)
    a_c = np.cbrt(0.0625 + np.sqrt(0.00390625 + s**3 / 27.0))
    b_c = s / (3.0 * a_c)
    m = 0.125 / (a_c * a_c + a_c * b_c + b_c * b_c)      # resolvent cubic root
    q = np.sqrt(2.0 * m)
    u = 0.5 * (q + np.sqrt(2.0 / q - 2.0 * m))
    alpha = u * u
    huge = np.where(big, sigma, 1.0)
    return np.where(big, np.sqrt(huge) + 0.5 * huge**-0.25, alpha)


def jkr_contact_radius(overlap_m, r_eff_m, mat: Material):
    """JKR contact radius a(xi): the larger real root of Eq. 8, in closed form.

    a^4 - 2 R_eff xi a^2 - 8 (1 - nu^2) pi gamma R_eff^2 a / Y + R_eff^2 xi^2 = 0

    Parameters
    ----------
    overlap_m : array_like
        Overlap xi >= 0, m.  NaN is returned where xi < 0 (no contact).
    r_eff_m : array_like
        Effective radius, m.
    mat : Material

    Returns
    -------
    contact_radius_m : ndarray or scalar
        a, m; a > sqrt(R_eff xi) and a -> a0 = :func:`jkr_touch_radius` as xi -> 0+.
        For gamma = 0 the Hertz value sqrt(R_eff xi) is returned.

    Notes
    -----
    Because the constant coefficient of Eq. 8 equals the square of half the quadratic
    one, Eq. 8 is (a^2 - R_eff xi)^2 = K a with K = 8 (1 - nu^2) pi gamma R_eff^2 / Y.
    Scaling by a0 = K^(1/3) leaves the one-parameter quartic solved by Ferrari/Cardano in
    a form free of cancellation (see ``_jkr_alpha``); no iteration, no polynomial roots.
    """
    r = validate_radius("r_eff_m", r_eff_m)
    xi = np.asarray(overlap_m, dtype=float)
    k = np.asarray(jkr_stiffness_constant(r, mat))
    a0 = np.cbrt(k)
    s = r * np.maximum(xi, 0.0)                              # R_eff xi
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma = np.where(a0 > 0.0, s / np.where(a0 > 0.0, a0, 1.0) ** 2, 0.0)
        a = np.where(a0 > 0.0, a0 * _jkr_alpha(sigma), np.sqrt(s))  # Eq. 8
    return _out(np.where(xi >= 0.0, a, np.nan))


def jkr_force(contact_radius_m, mat: Material):
    """JKR adhesive force for a given contact radius (Eq. 6).

    F_JKR = -4 sqrt(pi a^3 gamma Y / (2 (1 - nu^2))).

    Parameters
    ----------
    contact_radius_m : array_like
        a, m (>= 0).
    mat : Material

    Returns
    -------
    force_n : ndarray or scalar
        N, negative (attractive) along e_n.
    """
    a = np.asarray(contact_radius_m, dtype=float)
    return _out(-4.0 * np.sqrt(np.pi * a**3 * mat.surface_energy_j_m2 * mat.youngs_pa
                               / (2.0 * (1.0 - mat.poisson**2))))   # Eq. 6


def jkr_normal_force(overlap_m, r_eff_m, mat: Material):
    """JKR adhesion as a function of overlap: Eq. 6 with a(xi) from Eq. 8, 0 for xi <= 0.

    Parameters
    ----------
    overlap_m : array_like
        xi, m.
    r_eff_m : array_like
        Effective radius, m.
    mat : Material

    Returns
    -------
    force_n : ndarray or scalar
        N, <= 0.  Jumps from 0 to F_JKR(a0) at xi = 0+ (STUDY.md item 3).
    """
    xi = np.asarray(overlap_m, dtype=float)
    a = np.asarray(jkr_contact_radius(np.maximum(xi, 0.0), r_eff_m, mat))
    return _out(np.where(xi > 0.0, jkr_force(a, mat), 0.0))


