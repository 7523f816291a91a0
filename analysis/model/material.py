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
from analysis.table_file import table_lines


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


# the units a material table may give, each as (the SI unit of analysis.model.parameters,
# the factor to it); a parameter in any other unit is refused
UNITS = {
    "Pa": ("Pa", 1.0), "kPa": ("Pa", 1e3), "MPa": ("Pa", 1e6), "GPa": ("Pa", 1e9),
    "m": ("m", 1.0), "mm": ("m", 1e-3), "um": ("m", 1e-6), "\u00b5m": ("m", 1e-6), "nm": ("m", 1e-9),
    "J": ("J", 1.0), "zJ": ("J", 1e-21),
    "kg/m^3": ("kg/m^3", 1.0), "kg/m3": ("kg/m^3", 1.0), "g/cm^3": ("kg/m^3", 1e3), "g/cm3": ("kg/m^3", 1e3),
    "J/m^2": ("J/m^2", 1.0), "J/m2": ("J/m^2", 1.0), "mJ/m^2": ("J/m^2", 1e-3), "N/m": ("J/m^2", 1.0),
    "m/s^2": ("m/s^2", 1.0), "m/s2": ("m/s^2", 1.0), "1": ("1", 1.0), "": ("1", 1.0), "-": ("1", 1.0),
}
MATERIAL_COLUMNS = ("symbol", "value", "unit")


def _si_value(path: Path, k: int, row: dict, param) -> float:
    """Row ``k``'s value of ``param`` in SI, converted from its unit column."""
    where = f"material file {path}, row {k} ({param.symbol})"
    text, unit = (row.get("value") or "").strip(), (row.get("unit") or "").strip()
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"{where}: value {text!r} is not a number") from None
    si, factor = UNITS.get(unit, (None, None))
    if si != param.unit:
        raise ParameterError(f"{where}: unit {unit!r} is not one of {param.unit} "
                             f"({', '.join(u for u, (v, _) in UNITS.items() if v == param.unit and u)})")
    return value * factor


def load_material(path: str | Path = GLASS_CSV) -> Material:
    """Read a parameter table with columns ``parameter,symbol,value,unit`` (glass.csv): every
    symbol of analysis.model.parameters once (an optional one, the rolling resistance's,
    may be left out: its default), its value converted from its unit to SI; rows of other
    symbols are ignored.  Anything else is refused naming the file and row."""
    path = Path(path)
    by_symbol = parameters.material_by_symbol()
    reader = csv.DictReader(table_lines(path, "material file"))
    missing_columns = [c for c in MATERIAL_COLUMNS if c not in (reader.fieldnames or ())]
    if missing_columns:
        raise ParameterError(f"material file {path}: no column {', '.join(missing_columns)} "
                             f"(columns: parameter, symbol, value, unit)")
    values = {}
    for k, row in enumerate(reader, start=1):
        if None in row or None in row.values():
            raise ParameterError(f"material file {path}, row {k}: {len(reader.fieldnames)} fields expected")
        param = by_symbol.get(row["symbol"].strip())
        if param is None:
            continue
        if param.attribute in values:
            raise ParameterError(f"material file {path}, row {k}: {param.symbol} given twice")
        values[param.attribute] = _si_value(path, k, row, param)
    absent = [p.symbol for p in by_symbol.values() if p.attribute not in values and not p.optional]
    if absent:
        raise ParameterError(f"material file {path}: no value for {', '.join(absent)}")
    return Material(**values)


GLASS = load_material()
