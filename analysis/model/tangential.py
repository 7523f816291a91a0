"""The tangential aspect, NumPy twin of laws/tangential.h: the modified Cundall-Strack
spring and dashpot of docs/study.md Eq. 5 in its two forms (displacement, incremental),
the Coulomb cap and the springs' energy gain.  Three history slots, sign -1 on transfer.
SI units; conventions: analysis.model.forces."""
from __future__ import annotations

import numpy as np

from analysis.model.contact_pair import _out, validate_nonnegative, validate_radius
from analysis.model.material import Material
from analysis.model.parameters import check

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("youngs", "poisson", "friction", "damping_time", "tangential_form")
HISTORY_SLOTS = 3
HISTORY_SIGN = -1.0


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


