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

from analysis.model.adhesion_jkr_paper import (_jkr_alpha, jkr_contact_radius, jkr_force, jkr_normal_force,
                                               jkr_stiffness_constant, jkr_touch_radius)
from analysis.model.contact_pair import (_out, effective_mass, effective_modulus, effective_radius,
                                         hertz_coefficient, sphere_mass, validate_nonnegative,
                                         validate_radius)
from analysis.model.elastic_damping import (COLLISION_TIME_PREFACTOR, collision_time,
                                            viscoelastic_normal_force, wall_normal_force)
from analysis.model.material import Material
from analysis.model.noncontact_hamaker import (hamaker_energy, hamaker_force,
                                               hamaker_sphere_force)
from analysis.model.parameters import MODELS, check
from analysis.model.tangential import (spring_stiffening_energy, tangential_damping,
                                       tangential_damping_coefficient, tangential_step,
                                       tangential_stiffness)

# MODELS: the model sets I "none" (Eq. 2, 5), II "jkr" (+ Eq. 6), III "jkr+vdw" (+ item 4),
# declared with the other switches in analysis.model.parameters
# the rows of analysis.model.parameters the composition reads: the model alias and the
# aspects' choices (each aspect's own rows are beside it, in its module's PARAMETERS)
PARAMETERS = ("model", "adhesion", "noncontact")
ASPECTS = ("elastic_damping", "adhesion_jkr_paper", "adhesion_jkr", "adhesion_dmt",
           "noncontact_hamaker", "tangential", "friction_cap", "rolling_sds")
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
