"""LAMMPS input fragments shared by the two-body checks and the depositions."""
from __future__ import annotations

import dataclasses

from analysis.material import Material, ParameterError

MODELS = ("none", "jkr", "jkr+vdw")
TENSION_DAMPING = ("allow", "clip")
FRICTION_NORMAL = ("ve", "total")


@dataclasses.dataclass(frozen=True)
class LawSettings:
    """Everything the pair style needs besides the material: the model set (I, II, III
    of STUDY.md), the damping time A_n (s) and the two open modelling choices."""

    model: str = "jkr+vdw"
    damping_time_s: float = 0.0
    tension_damping: str = "allow"
    friction_normal: str = "ve"

    def __post_init__(self):
        if self.model not in MODELS:
            raise ParameterError(f"unknown model {self.model!r} (choose from {', '.join(MODELS)})")
        if self.tension_damping not in TENSION_DAMPING:
            raise ParameterError(f"tension_damping={self.tension_damping!r} is not allow or clip")
        if self.friction_normal not in FRICTION_NORMAL:
            raise ParameterError(f"friction_normal={self.friction_normal!r} is not ve or total")
        if not self.damping_time_s >= 0:
            raise ParameterError(f"damping_time_s={self.damping_time_s!r} must be >= 0")


def pair_style_command(mat: Material, law: LawSettings) -> str:
    """``pair_style powder ...`` with every parameter spelled out (%.17g: no rounding)."""
    return (
        "pair_style powder model {model} youngs {Y:.17g} poisson {nu:.17g} friction {mu:.17g} "
        "surface_energy {g:.17g} hamaker {A:.17g} dmin {dmin:.17g} dmax {dmax:.17g} "
        "damping_time {An:.17g} tension_damping {td} friction_normal {fnc}"
    ).format(
        model=law.model, Y=mat.youngs_pa, nu=mat.poisson, mu=mat.friction,
        g=mat.surface_energy_j_m2, A=mat.hamaker_j, dmin=mat.d_min_m, dmax=mat.d_max_m,
        An=law.damping_time_s, td=law.tension_damping, fnc=law.friction_normal,
    )


def interaction_range_m(mat: Material, law: LawSettings) -> float:
    """Surface separation up to which a pair interacts (D_max with vdW, else contact)."""
    return mat.d_max_m if law.model == "jkr+vdw" else 0.0


def neighbor_skin_m(mat: Material, law: LawSettings, d_small_m: float) -> float:
    """Neighbour skin: the interaction range plus a travel margin (the plugin rebuilds the
    list as soon as an atom has used up half the margin).  The margin is 10 % of the
    smallest diameter, but never less than the range itself: with D_max = 1 um and 1 um
    fines a 0.1 um margin made jkr+vdw rebuild its list almost every step (measured:
    249 builds in 300 steps, 74 % of the time in Neigh)."""
    rng = interaction_range_m(mat, law)
    return rng + max(0.1 * d_small_m, rng)
