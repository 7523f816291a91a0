"""Pair force law of the study (STUDY.md, Eqs. 2-10, 13), vectorised NumPy reference.

This module is an independent implementation of the force model written down in
``STUDY.md``: viscoelastic Hertz normal force with Brilliantov damping (Eq. 2), the
modified Cundall-Strack tangential coefficients (Eq. 5), JKR adhesion with the contact
radius from the quartic Eq. 8 solved in closed form (Eq. 6, 8), and the non-bonded
Hamaker sphere-sphere van der Waals force (STUDY.md item 4, Eq. 10).  It is meant as the
ground truth that the engine's force law is tested against, not as a simulation kernel.

Conventions
-----------
* SI units throughout (m, s, kg, N, J, Pa).
* ``overlap_m`` is xi = R1 + R2 - |r1 - r2| (> 0 in contact); ``h_m`` = -xi is the
  surface separation.  ``overlap_rate_m_s`` is d(xi)/dt (> 0 while approaching).
* Normal forces are the component along e_n = (r1 - r2)/|r1 - r2| of the force on
  particle 1: **positive = repulsive, negative = attractive**.
* All functions broadcast over their array arguments and return NumPy scalars for
  scalar input.

Documented modelling choices (STUDY.md asks for them to be explicit and switchable)
-----------------------------------------------------------------------------------
* ``tension_damping``: "allow" applies Eq. 2 as written (the damping term may make the
  viscoelastic force attractive while the pair separates); "clip" clips the
  viscoelastic force at zero, so it is never attractive.  Adhesive terms (JKR, vdW) are
  never clipped.
* JKR (Eq. 6) acts for xi > 0 only and switches on with its finite value at
  a0 = a(0+): the force jumps at xi = 0 (the paper's model, STUDY.md item 3).
* van der Waals (item 4) acts for h <= D_max with h* = max(h, D_min), so it also acts,
  constant, on touching and overlapping pairs; it is exactly zero for h > D_max.
* Walls (item 5): R2, m2 -> infinity, so R_eff = R; no attractive terms.
"""
from __future__ import annotations

import numpy as np

from analysis.errors import ParameterError, plain
from analysis.model.material import Material
from analysis.model.parameters import MODELS, check

# MODELS: the model sets I "none" (Eq. 2, 5), II "jkr" (+ Eq. 6), III "jkr+vdw" (+ item 4),
# declared with the other switches in analysis.model.parameters
__all__ = [
    "MODELS",
    "validate_radius",
    "validate_nonnegative",
    "effective_radius",
    "effective_mass",
    "sphere_mass",
    "hertz_coefficient",
    "effective_modulus",
    "viscoelastic_normal_force",
    "jkr_stiffness_constant",
    "jkr_touch_radius",
    "jkr_contact_radius",
    "jkr_force",
    "jkr_normal_force",
    "hamaker_energy",
    "hamaker_sphere_force",
    "hamaker_force",
    "normal_force",
    "wall_normal_force",
    "tangential_stiffness",
    "tangential_damping_coefficient",
    "tangential_damping",
    "spring_stiffening_energy",
    "tangential_step",
    "collision_time",
    "COLLISION_TIME_PREFACTOR",
]

#: Prefactor of Eq. 13 (collision time); the exact Hertz integral gives 3.218.
COLLISION_TIME_PREFACTOR = 3.21


# ---------------------------------------------------------------------------
# helpers and validation
# ---------------------------------------------------------------------------
def _out(x):
    """Return a NumPy scalar for 0-d results, the array otherwise."""
    x = np.asarray(x)
    return x[()] if x.ndim == 0 else x


def validate_radius(name, value):
    """Check that a radius (or radius array) is finite and strictly positive.

    Parameters
    ----------
    name : str
        Parameter name used in the error message (e.g. ``"r1_m"``).
    value : array_like
        Radius or radii, m.

    Returns
    -------
    ndarray
        ``value`` as a float array.

    Raises
    ------
    ParameterError
        If any element is zero, negative, NaN or infinite; the message names ``name``.
    """
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr) & (arr > 0.0)):
        bad = arr[~(np.isfinite(arr) & (arr > 0.0))] if arr.ndim else arr
        raise ParameterError(
            f"parameter {name}={plain(np.ravel(bad)[0])!r} must be a finite radius > 0 (m)"
        )
    return arr


def validate_nonnegative(name, value):
    """Check that a quantity (e.g. a damping time A_n, s) is finite and >= 0.

    Raises
    ------
    ParameterError
        Naming ``name`` if any element is negative or non-finite.
    """
    arr = np.asarray(value, dtype=float)
    ok = np.isfinite(arr) & (arr >= 0.0)
    if not np.all(ok):
        bad = arr[~ok] if arr.ndim else arr
        raise ParameterError(f"parameter {name}={plain(np.ravel(bad)[0])!r} must be finite and >= 0")
    return arr


# ---------------------------------------------------------------------------
# pair properties
# ---------------------------------------------------------------------------
def effective_radius(r1_m, r2_m):
    """Effective radius R_eff = R1 R2 / (R1 + R2) (STUDY.md notation).

    Parameters
    ----------
    r1_m, r2_m : array_like
        Sphere radii, m (finite, > 0); broadcast together.

    Returns
    -------
    r_eff_m : ndarray or scalar
        Effective radius, m.
    """
    r1 = validate_radius("r1_m", r1_m)
    r2 = validate_radius("r2_m", r2_m)
    return _out(r1 * r2 / (r1 + r2))


def effective_mass(m1_kg, m2_kg):
    """Effective (reduced) mass M_eff = m1 m2 / (m1 + m2), kg.

    Parameters
    ----------
    m1_kg, m2_kg : array_like
        Masses, kg (> 0; ``np.inf`` for a wall gives M_eff = m1).
    """
    m1 = np.asarray(m1_kg, dtype=float)
    m2 = np.asarray(m2_kg, dtype=float)
    for name, m in (("m1_kg", m1), ("m2_kg", m2)):
        if not np.all(m > 0):                       # also rejects NaN
            raise ParameterError(f"parameter {name}={plain(np.ravel(m)[np.argmin(np.ravel(m) > 0)])!r} "
                                 "must be > 0 (kg)")
    with np.errstate(invalid="ignore"):
        m = np.where(np.isinf(m1), m2, np.where(np.isinf(m2), m1, m1 * m2 / (m1 + m2)))
    return _out(m)


def sphere_mass(r_m, mat: Material):
    """Mass of a sphere, m = (4/3) pi R^3 rho_p, kg.

    Parameters
    ----------
    r_m : array_like
        Radius, m.
    mat : Material
        Supplies ``density_kg_m3``.
    """
    r = validate_radius("r_m", r_m)
    return _out(4.0 / 3.0 * np.pi * r**3 * mat.density_kg_m3)


def effective_modulus(mat: Material):
    """Hertz effective modulus E* = Y / (2 (1 - nu^2)) of two identical materials, Pa."""
    return mat.youngs_pa / (2.0 * (1.0 - mat.poisson**2))


def hertz_coefficient(r_eff_m, mat: Material):
    """Elastic constant rho_el = 2Y / (3 (1 - nu^2)) sqrt(R_eff) (Eq. 4).

    Parameters
    ----------
    r_eff_m : array_like
        Effective radius, m.
    mat : Material

    Returns
    -------
    rho_el : ndarray or scalar
        N m^(-3/2); the Hertz force is rho_el xi^(3/2) (= (4/3) E* sqrt(R_eff) xi^(3/2)).
    """
    r = validate_radius("r_eff_m", r_eff_m)
    return _out(2.0 * mat.youngs_pa / (3.0 * (1.0 - mat.poisson**2)) * np.sqrt(r))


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


# ---------------------------------------------------------------------------
# total normal force of the model sets I, II, III
# ---------------------------------------------------------------------------
def normal_force(h_m, r1_m, r2_m, model, mat: Material, overlap_rate_m_s=0.0,
                 damping_time_s=0.0, tension_damping="allow", vdw_contact="on",
                 adhesion="from-model", noncontact="from-model", touching=False):
    """Total normal pair force of model set I, II or III.

    Parameters
    ----------
    h_m : array_like
        Surface separation h = -xi, m.
    r1_m, r2_m : array_like
        Radii, m.
    model : {"none", "jkr", "jkr+vdw"}
        "none" (set I): Eq. 2; "jkr" (set II): Eq. 2 + Eq. 6 for xi > 0;
        "jkr+vdw" (set III): additionally the Hamaker force for h <= D_max, clamped at
        h* = D_min (so it also acts while overlapping).
    mat : Material
    overlap_rate_m_s : array_like, optional
        d(xi)/dt = -dh/dt, m/s (default 0: quasi-static).
    damping_time_s : array_like, optional
        A_n of Eq. 2, s (default 0).
    tension_damping : {"allow", "clip"}
        See :func:`viscoelastic_normal_force`.
    vdw_contact : {"on", "off"}
        "on": the Hamaker force also acts while touching (xi > 0), clamped at D_min, as
        STUDY.md item 4 reads; "off": only across a gap (xi <= 0), so that at touch the
        force jumps by JKR's Eq. 6 alone.
    adhesion, noncontact : str, optional
        The aspects of analysis.model.parameters; "from-model" (default) takes the
        model's: jkr-paper and hamaker as above, jkr (analysis.model.adhesion_jkr), dmt
        (analysis.model.adhesion_dmt), none.
    touching : array_like of bool, optional
        Classic JKR only: whether the pair was in contact before (the unloading branch,
        held into tension down to xi_c) or not (the loading branch, contact at xi > 0).

    Returns
    -------
    force_n : ndarray or scalar
        Normal force on particle 1 along e_n, N (positive = repulsive).

    Raises
    ------
    ParameterError
        (a ``ValueError``) for an unknown ``model`` / ``tension_damping`` or a radius
        that is not finite and > 0; the message names the parameter.
    """
    from analysis.model import adhesion_dmt, adhesion_jkr
    from analysis.model.parameters import MODEL_ASPECTS, FROM_MODEL

    for name, value in (("model", model), ("vdw_contact", vdw_contact), ("adhesion", adhesion),
                        ("noncontact", noncontact)):
        check(name, value)
    adhesion = MODEL_ASPECTS[model][0] if adhesion == FROM_MODEL else adhesion
    noncontact = MODEL_ASPECTS[model][1] if noncontact == FROM_MODEL else noncontact
    r1 = validate_radius("r1_m", r1_m)
    r2 = validate_radius("r2_m", r2_m)
    r_eff = r1 * r2 / (r1 + r2)
    xi = -np.asarray(h_m, dtype=float)
    if adhesion == "jkr":
        force = np.asarray(adhesion_jkr.normal_force(xi, r_eff, mat, touching, overlap_rate_m_s,
                                                     damping_time_s, tension_damping))
        contact = np.asarray(adhesion_jkr.in_contact(touching, xi, r_eff, mat))
    else:
        force = np.asarray(viscoelastic_normal_force(xi, overlap_rate_m_s, r_eff, mat,
                                                     damping_time_s, tension_damping))  # Eq. 2
        contact = xi > 0
    if adhesion == "jkr-paper":
        force = force + np.asarray(jkr_normal_force(xi, r_eff, mat))                # Eq. 6, 8
    elif adhesion == "dmt":
        force = force - np.where(xi > 0, np.asarray(adhesion_dmt.pulloff_force(r_eff, mat)), 0.0)
    if noncontact == "hamaker":
        vdw = np.asarray(hamaker_force(-xi, r1, r2, mat))                           # item 4
        force = force + (vdw if vdw_contact == "on" else np.where(contact, 0.0, vdw))
    return _out(force)


# ---------------------------------------------------------------------------
# tangential coefficients (Eq. 5)
# ---------------------------------------------------------------------------
def tangential_stiffness(overlap_m, r_eff_m, mat: Material):
    """Tangential spring stiffness k_t = 4G / (2 - nu) sqrt(R_eff xi) (Eq. 5), N/m.

    Zero where xi <= 0.  G = Y / (2 (1 + nu)).
    """
    r = validate_radius("r_eff_m", r_eff_m)
    xi = np.asarray(overlap_m, dtype=float)
    g = mat.shear_modulus_pa
    return _out(4.0 * g / (2.0 - mat.poisson) * np.sqrt(r * np.maximum(xi, 0.0)))


def tangential_damping_coefficient(damping_time_s, mat: Material):
    """A_t = A_n Y / (1 - nu^2) (Eq. 5), Pa s."""
    a_n = validate_nonnegative("damping_time_s", damping_time_s)
    return _out(a_n * mat.youngs_pa / (1.0 - mat.poisson**2))


def tangential_damping(overlap_m, r_eff_m, mat: Material, damping_time_s):
    """Tangential damping coefficient gamma_t = A_t sqrt(R_eff xi) (Eq. 5), N s/m.

    The tangential trial force is -(k_t zeta + gamma_t v_t); zero where xi <= 0.
    """
    r = validate_radius("r_eff_m", r_eff_m)
    xi = np.asarray(overlap_m, dtype=float)
    a_t = np.asarray(tangential_damping_coefficient(damping_time_s, mat))
    return _out(a_t * np.sqrt(r * np.maximum(xi, 0.0)))


def tangential_step(form, overlap_m, overlap_rate_m_s, r_eff_m, fn_cap_n, vt_m_s, dt_s,
                    history, mat: Material, damping_time_s=0.0):
    """One time step of the tangential law (Eq. 5) for n touching contacts, with the
    springs' energy ledger.  The NumPy twin of ``powder_law.h`` ``tangential_step``.

    Parameters
    ----------
    form : {'displacement', 'incremental'}
        What the history holds. ``displacement`` (Eq. 5 as the paper writes it): the
        tangential displacement zeta (m), force ``-k_t zeta``. ``incremental``: the elastic
        force F_s (N) itself, ``F_s += -k_t v_t dt``, scaled by ``k_t(xi)/k_t(xi_before)``
        while the contact unloads (Thornton et al. 2013; LAMMPS ``mindlin_rescale/force``),
        so that no stiffness change adds energy.
    overlap_m, overlap_rate_m_s, r_eff_m, fn_cap_n : array_like, shape (n,)
        Overlap xi > 0 (m), its rate (m/s; the overlap one step earlier is
        ``xi - rate dt``), effective radius (m) and the |F_n| of the Coulomb cap (N).
    vt_m_s : array_like, shape (n, 3)
        Relative tangential velocity at the contact point (m/s).
    dt_s : float
        Time step (s); 0 leaves the history unchanged (setup).
    history : array_like, shape (n, 3)
        Previous history, already rotated into the tangent plane.
    damping_time_s : float
        A_n (s), for the damping term ``-A_t sqrt(R_eff xi) v_t``.

    Returns
    -------
    history, ft : ndarray, shape (n, 3)
        New history and the tangential force on particle 1 (N), capped at
        ``mu |F_n|``; a sliding contact's spring carries the capped force.
    ledger : dict of ndarray, shape (n,)
        ``gained`` (J, from stiffness changes at fixed history), ``slide_loss`` (J,
        removed by the truncation), ``held`` (J, held after the step), and ``sliding``
        (bool).
    """
    check("tangential_form", form)
    xi = np.atleast_1d(np.asarray(overlap_m, dtype=float))
    rate = np.broadcast_to(np.asarray(overlap_rate_m_s, dtype=float), xi.shape)
    r = np.broadcast_to(np.asarray(r_eff_m, dtype=float), xi.shape)
    vt = np.asarray(vt_m_s, dtype=float).reshape(-1, 3)
    h = np.array(history, dtype=float).reshape(-1, 3)
    kt = np.asarray(tangential_stiffness(xi, r, mat)).reshape(xi.shape)
    ct = np.asarray(tangential_damping(xi, r, mat, damping_time_s)).reshape(xi.shape)
    before = xi - rate * dt_s
    kb = np.asarray(tangential_stiffness(before, r, mat)).reshape(xi.shape)
    h2 = np.sum(h * h, axis=1)
    gained = np.zeros_like(xi)
    if form == "displacement":
        if dt_s > 0:
            gained = np.asarray(spring_stiffening_energy(xi, before, h, r, mat)).reshape(xi.shape)
        h = h + vt * dt_s
        ft = -(kt[:, None] * h + ct[:, None] * vt)
    else:
        if dt_s > 0:
            act = (h2 > 0) & (kt > 0) & (kb > 0)
            unload = act & (kt < kb)
            ratio = np.where(unload, kt / np.where(kb > 0, kb, 1.0), 1.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                gained = np.where(unload, 0.5 * h2 / kb * (ratio - 1.0),
                                  np.where(act, 0.5 * h2 * (1.0 / kt - 1.0 / kb), 0.0))
            h = h * ratio[:, None]
        h = h - kt[:, None] * vt * dt_s
        ft = h - ct[:, None] * vt
    limit = mat.friction * np.abs(np.broadcast_to(np.asarray(fn_cap_n, dtype=float), xi.shape))
    fmag = np.sqrt(np.sum(ft * ft, axis=1))
    sliding = fmag > limit
    scale = np.where(sliding, limit / np.where(fmag > 0, fmag, 1.0), 1.0)
    ft = ft * scale[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_kt = np.where(kt > 0, 1.0 / kt, 0.0)
    # energy a spring holds: k_t |zeta|^2 / 2, or |F_s|^2 / (2 k_t)
    stiffness = kt if form == "displacement" else inv_kt
    spring_before = 0.5 * stiffness * np.sum(h * h, axis=1)
    h = np.where(sliding[:, None], -ft * inv_kt[:, None] if form == "displacement" else ft, h)
    held = 0.5 * stiffness * np.sum(h * h, axis=1)
    slide_loss = np.where(sliding, spring_before - held, 0.0)
    return h, ft, {"gained": gained, "slide_loss": slide_loss, "held": held, "sliding": sliding}


def spring_stiffening_energy(overlap_m, overlap_before_m, zeta_m, r_eff_m, mat: Material):
    """Energy the Mindlin spring of Eq. 5 gains, without work, as its stiffness changes.

    The stored energy of the spring is ``U = k_t |zeta|^2 / 2`` with
    ``k_t = 4G/(2 - nu) sqrt(R_eff xi)``.  Work done on the spring changes it by
    ``k_t zeta . dzeta``; the rest, ``dU_stiff = |zeta|^2 dk_t / 2``, comes from nowhere
    (positive as the contact loads, negative as it unloads).  Over a closed cycle in
    ``(xi, zeta)`` it need not vanish: the displacement form of Eq. 5 is not
    conservative.  This is the diagnostic the plugin sums (``powder_law.h``
    ``spring_stiffening_energy``).

    Parameters
    ----------
    overlap_m, overlap_before_m : array_like
        Overlap after and before the step (m); a negative value counts as 0 (k_t = 0).
    zeta_m : array_like, shape (..., 3) or (...)
        Tangential displacement held over the step (m): vectors (last axis of length
        3; a 1-D array of length 3 is one vector) or lengths.
    r_eff_m : float or array_like
        Effective radius (m).

    Returns
    -------
    ndarray or float
        ``|zeta|^2 (k_t(xi) - k_t(xi_before)) / 2`` (J), broadcast over the inputs.
    """
    z = np.asarray(zeta_m, dtype=float)
    z2 = np.sum(z * z, axis=-1) if z.ndim and z.shape[-1] == 3 else z * z
    dk = (np.asarray(tangential_stiffness(overlap_m, r_eff_m, mat))
          - np.asarray(tangential_stiffness(overlap_before_m, r_eff_m, mat)))
    return _out(0.5 * z2 * dk)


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
