"""The |F_n| that caps the tangential force of Eq. 5 (mu |F_n|), in the three readings of
the ``friction_normal`` switch: ``ve`` the viscoelastic force of Eq. 2, ``total`` the net
normal force with adhesion, ``pulloff`` |F_ne + 2 F_po| (Thornton & Yin 1991; LAMMPS
granular), F_ne the contact force without damping and F_po the pull-off force of the
contact adhesion.  The NumPy twin of laws/powder_law.h friction_cap_force."""
from __future__ import annotations

import functools

import numpy as np

from analysis.model.material import Material

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("friction_normal",)


@functools.lru_cache(maxsize=None)
def _paper_jkr_scale() -> float:
    """F_po/(pi gamma R) of the paper's additive JKR: minus the minimum over sigma >= 0 of
    (16/3) sigma^(3/2) - 8 alpha(sigma)^(3/2) (Hertz + Eq. 6 in the scaled variables of
    analysis.model.adhesion_jkr), by a bounded scalar minimisation."""
    from scipy.optimize import minimize_scalar

    from analysis.model.forces import _jkr_alpha

    def f(sigma):
        return 16.0 / 3.0 * sigma ** 1.5 - 8.0 * float(_jkr_alpha(sigma)) ** 1.5

    res = minimize_scalar(f, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12})
    return -float(res.fun)


def pulloff_scale(adhesion: str) -> float:
    """F_po/(pi gamma R_eff) of a contact adhesion: jkr-paper ~9.7, jkr 3, dmt 4, none 0."""
    if adhesion == "jkr-paper":
        return _paper_jkr_scale()
    return {"jkr": 3.0, "dmt": 4.0, "none": 0.0}[adhesion]


def cap_force(reading: str, viscoelastic_n, total_n, elastic_n, adhesion: str, r_eff_m,
              mat: Material):
    """|F_n| of the Coulomb cap (N) under ``reading`` (ve, total, pulloff)."""
    if reading == "ve":
        return np.asarray(viscoelastic_n, dtype=float)
    if reading == "total":
        return np.asarray(total_n, dtype=float)
    f_po = pulloff_scale(adhesion) * np.pi * mat.surface_energy_j_m2 * np.asarray(r_eff_m, dtype=float)
    return np.abs(np.asarray(elastic_n, dtype=float) + 2.0 * f_po)
