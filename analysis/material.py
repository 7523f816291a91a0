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

REPO_ROOT = Path(__file__).resolve().parent.parent
DATA_DIR = REPO_ROOT / "data"
GLASS_CSV = DATA_DIR / "glass.csv"
SAMPLES_CSV = DATA_DIR / "samples.csv"


class ParameterError(ValueError):
    """A physical parameter is out of its allowed range; the message names it."""


def plain(value):
    """A number for a message, as Python prints it: a NumPy scalar becomes its Python value
    (np.float64(-1.0) -> -1.0); anything else is returned as it is."""
    return value.item() if type(value).__module__ == "numpy" and hasattr(value, "item") else value


@dataclasses.dataclass(frozen=True)
class Material:
    """Constants of one particle material and its interaction (STUDY.md, data/glass.csv).

    Attributes (SI): density_kg_m3, youngs_pa (Y), poisson (nu), friction (mu),
    surface_energy_j_m2 (gamma), hamaker_j (A_H), d_min_m (D_min), d_max_m (D_max),
    gravity_m_s2 (g).
    """

    density_kg_m3: float = 2500.0
    youngs_pa: float = 63e9
    poisson: float = 0.24
    friction: float = 0.50
    surface_energy_j_m2: float = 0.05
    hamaker_j: float = 1.0e-19
    d_min_m: float = 1.65e-10
    d_max_m: float = 1.0e-6
    gravity_m_s2: float = 9.81

    def __post_init__(self):
        validate_material(self)

    @property
    def shear_modulus_pa(self) -> float:
        """G = Y / (2 (1 + nu))."""
        return self.youngs_pa / (2.0 * (1.0 + self.poisson))

    def replace(self, **changes) -> "Material":
        return dataclasses.replace(self, **changes)


def validate_material(mat: Material) -> None:
    """Raise ParameterError naming the first parameter outside its physical range."""
    checks = [
        ("density_kg_m3", mat.density_kg_m3 > 0, "must be > 0"),
        ("youngs_pa", mat.youngs_pa > 0, "must be > 0"),
        ("poisson", 0.0 < mat.poisson < 0.5, "must lie in (0, 0.5)"),
        ("friction", mat.friction >= 0, "must be >= 0"),
        ("surface_energy_j_m2", mat.surface_energy_j_m2 >= 0, "must be >= 0"),
        ("hamaker_j", mat.hamaker_j >= 0, "must be >= 0"),
        ("d_min_m", mat.d_min_m > 0, "must be > 0"),
        ("d_max_m", mat.d_max_m > mat.d_min_m, "must exceed D_min (D_min >= D_max)"),
        ("gravity_m_s2", mat.gravity_m_s2 >= 0, "must be >= 0"),
    ]
    for name, ok, why in checks:
        value = getattr(mat, name)
        if not (ok and math.isfinite(value)):
            raise ParameterError(f"parameter {name}={plain(value)!r} {why}")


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
DEFAULT_ADHESION_SCALING = "none"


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


_SYMBOLS = {
    "rho_p": "density_kg_m3",
    "Y": "youngs_pa",
    "nu": "poisson",
    "mu": "friction",
    "gamma": "surface_energy_j_m2",
    "A_H": "hamaker_j",
    "D_min": "d_min_m",
    "D_max": "d_max_m",
    "g": "gravity_m_s2",
}


def load_material(path: str | Path = GLASS_CSV) -> Material:
    """Read a parameter table with columns ``parameter,symbol,value,unit`` (glass.csv)."""
    values = {}
    with open(path, newline="") as fh:
        rows = [line for line in fh if not line.lstrip().startswith("#")]
    for row in csv.DictReader(rows):
        symbol = row["symbol"].strip()
        if symbol in _SYMBOLS:
            values[_SYMBOLS[symbol]] = float(row["value"])
    return Material(**values)


GLASS = load_material()
