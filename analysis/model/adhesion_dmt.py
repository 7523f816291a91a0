"""DMT (Derjaguin, Muller & Toporov 1975) as a contact-adhesion sub-model, as LAMMPS
``pair_style granular ... dmt`` writes it: Eq. 2 (Hertz with its damping) plus the constant
attraction -4 pi gamma R (= -2 pi w R, w = 2 gamma) while the surfaces overlap.  The NumPy
twin of laws/adhesion_dmt.h; docs/model.md, "DMT".

Touch and separation at xi = 0 (no hysteresis), pull-off force 4 pi gamma R, range 0, no
history slots; friction cap mu |F_ne + 2 F_po| with F_ne = Hertz - 4 pi gamma R.
"""
from __future__ import annotations

import numpy as np

from analysis.model import forces
from analysis.model.material import Material

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("surface_energy",)

HISTORY_SLOTS = 0


def pulloff_force(r_eff_m, mat: Material):
    """4 pi gamma R_eff (N, > 0)."""
    return forces._out(4.0 * np.pi * mat.surface_energy_j_m2 * np.asarray(r_eff_m, dtype=float))


def normal_force(overlap_m, r_eff_m, mat: Material, overlap_rate_m_s=0.0, damping_time_s=0.0,
                 tension_damping="allow"):
    """Eq. 2 minus 4 pi gamma R_eff for xi > 0, 0 otherwise (N)."""
    xi = np.asarray(overlap_m, dtype=float)
    ve = np.asarray(forces.viscoelastic_normal_force(xi, overlap_rate_m_s, r_eff_m, mat, damping_time_s,
                                                     tension_damping))
    return forces._out(np.where(xi > 0.0, ve - np.asarray(pulloff_force(r_eff_m, mat)), 0.0))
