"""The pair's properties and the argument checks the aspects share (NumPy side of
laws/law_constants.h's derived constants): effective radius and mass, E*, the Hertz
coefficient rho_el (Eq. 4); SI units.  Conventions: analysis.model.forces."""
from __future__ import annotations

import numpy as np

from analysis.errors import ParameterError, plain
from analysis.model.material import Material

# the rows of analysis.model.parameters this module reads
PARAMETERS = ("youngs", "poisson", "density")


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


