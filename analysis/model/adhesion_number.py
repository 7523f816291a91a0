"""The adhesion number of a deposition: how the adhesion of a contact compares with the
kinetic energy a particle brings to it (Liu, Li, Baule, Makse, Soft Matter 11 (2015)
6492; docs/protocol.md, "Release speed"):

    Ad = w / (2 rho_p U^2 R),

w the work of adhesion per area of two surfaces (J/m^2), rho_p the particle density, U
the impact speed and R the particle radius. Above Ad ~ 20 the packing fraction does not
depend on Ad (Liu et al.'s saturated regime); towards Ad ~ 1 and below it approaches the packings without adhesion.

w of each model of the law (docs/model.md):
- ``none``: 0;
- ``jkr``: the JKR (Dupre) work of adhesion of two surfaces of energy gamma, w = 2 gamma
  (Eqs. 6 and 8 take gamma);
- ``jkr+vdw``: 2 gamma plus the Hamaker work of adhesion of two flat surfaces brought from
  infinity to D_min, A_H / (12 pi D_min^2) (the flat-plate limit of the Hamaker force of
  docs/study.md, which is felt at D_min in contact). With Eq. 10, A_H = 24 pi D_min^2
  gamma, it equals 2 gamma, so w = 4 gamma.

NumPy only; SI.
"""
from __future__ import annotations

import math

from analysis.errors import ParameterError
from analysis.model.material import Material

WORK_MODELS = ("none", "jkr", "jkr+vdw")


def hamaker_work_j_m2(mat: Material) -> float:
    """The Hamaker work of adhesion of two flat surfaces at D_min, A_H / (12 pi D_min^2)
    (J/m^2); 2 gamma when Eq. 10 holds."""
    return mat.hamaker_j / (12.0 * math.pi * mat.d_min_m ** 2)


def work_of_adhesion_j_m2(mat: Material, model: str) -> float:
    """w (J/m^2) of the law's ``model`` (none | jkr | jkr+vdw) for the material ``mat``
    (the material as used in a run: softened, its adhesion scaled; see the module)."""
    if model not in WORK_MODELS:
        raise ParameterError(f"model={model!r} has no work of adhesion (choose from {', '.join(WORK_MODELS)})")
    if model == "none":
        return 0.0
    jkr = 2.0 * mat.surface_energy_j_m2
    return jkr + (hamaker_work_j_m2(mat) if model == "jkr+vdw" else 0.0)


def adhesion_number(work_j_m2: float, density_kg_m3: float, speed_m_s: float, radius_m: float) -> float:
    """Ad = w / (2 rho_p U^2 R) (Liu et al. 2015), dimensionless; U and R > 0."""
    if not (speed_m_s > 0 and radius_m > 0):
        raise ParameterError(f"adhesion number: speed {speed_m_s!r} m/s and radius {radius_m!r} m "
                             "must be positive")
    return work_j_m2 / (2.0 * density_kg_m3 * speed_m_s ** 2 * radius_m)


def run_adhesion_numbers(used: Material, unscaled: Material, model: str, speed_m_s: float,
                         radius_m: float) -> dict:
    """The adhesion numbers of a deposition whose particles of radius R (that of <d>)
    arrive at speed U (m/s; free fall: analysis.model.fall.arrival_speed_m_s of the column top over
    its fill height, the fastest arrival; with drag, its arrival speed then).
    ``adhesion_number``: w of the material as used (under the quick preset's softening
    gamma is scaled by S^(2/5)); ``adhesion_number_material``: w of the unscaled material,
    the number of the real-Y run that the `similar` softening reproduces (it keeps the
    adhesive energies, not gamma). Also ``impact_speed_m_s``: U."""
    ad = {name: adhesion_number(work_of_adhesion_j_m2(mat, model), mat.density_kg_m3, speed_m_s, radius_m)
          for name, mat in (("adhesion_number", used), ("adhesion_number_material", unscaled))}
    return {**ad, "impact_speed_m_s": speed_m_s}
