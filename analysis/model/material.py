"""Material and interaction constants (SI units), read from ``data/glass.csv``.

The repository carries a copy of ``../shared/data/glass.csv`` in ``data/`` so that a
clean clone is self-contained.  All quantities are SI; micrometres appear only at the
user-facing edge (command line, tables).
"""
from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

from analysis.errors import ParameterError
from analysis.model import parameters
from analysis.paths import GLASS_CSV


@dataclasses.dataclass(frozen=True, kw_only=True)
@parameters.declare_fields(parameters.MATERIAL)
class Material:
    """Constants of one particle material and its interaction: the material parameters of
    analysis.model.parameters (SI; name, symbol, unit, default and range there), e.g.
    youngs_pa (Y), surface_energy_j_m2 (gamma), d_min_m (D_min)."""

    def __post_init__(self):
        parameters.validate(self, parameters.MATERIAL)

    @property
    def shear_modulus_pa(self) -> float:
        """G = Y / (2 (1 + nu))."""
        return self.youngs_pa / (2.0 * (1.0 + self.poisson))

    def replace(self, **changes) -> "Material":
        return dataclasses.replace(self, **changes)


# How the adhesion follows a softened Young's modulus Y' = S Y (docs/model.md, "Softening").
# Hertz + Eq. 2 + JKR (Eqs. 6, 8) are self-similar under Y -> S Y, gamma -> S^(2/5) gamma,
# A_n -> S^(-2/5) A_n: overlaps and times scale as S^(-2/5), forces as S^(2/5), energies and
# velocities not at all (Haervig et al., Powder Technol. 319 (2017) 472).
#   none:    gamma and A_H kept (an adhesive contact then holds S^(-2/3) times the energy)
#   energy:  gamma and A_H times S^(2/5), D_min and D_max kept: the JKR part exact, the
#            Hamaker force at contact scaled like every other force (Gu, Ozel, Sundaresan,
#            Powder Technol. 296 (2016) 17), its work across the gap by S^(2/5) too
#   similar: gamma times S^(2/5), D_min times S^(-2/5) and A_H = 24 pi D_min^2 gamma (Eq. 10,
#            i.e. A_H times S^(-2/5)); D_max kept: the Hamaker force of the contact, its
#            clamp and its work from D_min outwards scale as the rest of the law, up to the
#            tail beyond S^(2/5) D_max, which holds D_min S^(-2/5) / D_max (< 0.3 %) of it
ADHESION_SCALING = ("none", "energy", "similar")
DEFAULT_ADHESION_SCALING = "similar"    # validated at the real Y (docs/results.md)


def scaled_material(mat: "Material", stiffness_scale: float,
                    adhesion_scaling: str = DEFAULT_ADHESION_SCALING) -> "Material":
    """The material with Y' = S Y and the adhesion scaled by the rule ``adhesion_scaling``
    (one of ADHESION_SCALING, see above).  S = 1 returns ``mat`` unchanged.

    Raises ParameterError naming ``stiffness_scale`` (S must be finite and > 0) or
    ``adhesion_scaling``."""
    if adhesion_scaling not in ADHESION_SCALING:
        raise ParameterError(f"adhesion_scaling={adhesion_scaling!r} is unknown "
                             f"(choose from {', '.join(ADHESION_SCALING)})")
    s = float(stiffness_scale)
    if not (s > 0 and math.isfinite(s)):
        raise ParameterError(f"stiffness_scale={s} must be a positive number")
    if s == 1.0:
        return mat
    changes = {"youngs_pa": mat.youngs_pa * s}
    force_scale = s ** 0.4          # S^(2/5): forces; lengths and times go as 1/force_scale
    if adhesion_scaling == "energy":
        changes.update(surface_energy_j_m2=mat.surface_energy_j_m2 * force_scale,
                       hamaker_j=mat.hamaker_j * force_scale)
    elif adhesion_scaling == "similar":
        changes.update(surface_energy_j_m2=mat.surface_energy_j_m2 * force_scale,
                       d_min_m=mat.d_min_m / force_scale, hamaker_j=mat.hamaker_j / force_scale)
    return mat.replace(**changes)


def load_material(path: str | Path = GLASS_CSV) -> Material:
    """Read a parameter table with columns ``parameter,symbol,value,unit`` (glass.csv); a
    symbol is that of analysis.model.parameters, other rows are ignored."""
    by_symbol = parameters.material_by_symbol()
    values = {}
    with open(path, newline="") as fh:
        rows = [line for line in fh if not line.lstrip().startswith("#")]
    for row in csv.DictReader(rows):
        symbol = row["symbol"].strip()
        if symbol in by_symbol:
            values[by_symbol[symbol].attribute] = float(row["value"])
    return Material(**values)


GLASS = load_material()
