"""The presets of a deposition and the quick preset's stiffness rule (docs/protocol.md,
"Presets"): run settings that are not physics parameters of the material, and the
softening S the quick preset takes for a bed's smallest particles. NumPy only."""
from __future__ import annotations

import dataclasses

from analysis.model import collision
from analysis.model.material import DEFAULT_ADHESION_SCALING, Material, scaled_material


@dataclasses.dataclass(frozen=True)
class Preset:
    """Run settings that are not physics parameters of the material.

    box_factor: Lx = Ly = box_factor <d>;  bed_depth_factor: the solid volume is
    PHI_RCP * bed_depth_factor <d> Lx Ly, so the settled bed is deeper than
    bed_depth_factor <d> at any Phi <= PHI_RCP;  stiffness_scale: Y used = scale * Y
    (None: the automatic rule of `auto_stiffness_scale`);
    ke_relative: relaxed when the kinetic energy (translation + rotation) of all but the
    rattler_fraction most energetic particles is < ke_relative * N m_mean g <d>, at three
    consecutive checks after the fall time (rattlers: loose particles under an adhesive
    arch or bouncing on the non-adhesive floor, whose e(v) -> 1 as v -> 0, keep moving
    long after the packing is fixed; their number is reported);
    frozen_tolerance: after two fall times, also relaxed when over a whole fall time Phi
    and z_max of the bed change by less than this (relative for z_max), or when at most
    this fraction of the contacts is made or broken per half fall time;
    time_limit_falls: stop after this many free-fall times of the column top (RunConfig's
    time_limit_falls or time_limit_s override it).
    """

    name: str
    box_factor: float
    bed_depth_factor: float
    stiffness_scale: float | None
    phi0: float = 0.2
    ke_relative: float = 1e-6
    rattler_fraction: float = 0.01
    frozen_tolerance: float = 1e-3
    time_limit_falls: float = 20.0
    dt_fraction: float = 50.0


PRESETS = {
    # STUDY.md protocol, Y = 63 GPa
    "paper": Preset("paper", box_factor=12.0, bed_depth_factor=30.0, stiffness_scale=1.0),
    # the embedded default of `make study` (docs/protocol.md, "Presets").  Its time limit is
    # 5 fall times: the quick and convergence runs that relax do so by 3.74, and a bed that
    # does not (a hopping cake of sample a) would run 20 for nothing
    "quick": Preset("quick", box_factor=6.0, bed_depth_factor=10.0, stiffness_scale=None,
                    time_limit_falls=5.0),
}


MAX_SOFTENING = 1000.0          # quick preset: Y is never reduced by more than this
MAX_OVERLAP_FRACTION = 0.01     # ... nor so far that the smallest pair's adhesive overlap > 1 % of d


def auto_stiffness_scale(d_small_m: float, mat: Material,
                         adhesion_scaling: str = DEFAULT_ADHESION_SCALING) -> float:
    """Quick-preset rule: the smallest Y/S (S from the 1-2-5 series, S <= MAX_SOFTENING) at
    which two of the smallest particles, adhered at rest (jkr+vdw equilibrium), overlap by
    at most MAX_OVERLAP_FRACTION of their diameter, with the adhesion scaled by the rule
    (analysis.model.material.scaled_material).  Softening raises the adhesive overlap, roughly
    as S^(-2/3) with the adhesion kept and as S^(-2/5) with it scaled; this bounds the
    overlap.  The same S is used for all three models of a sample, so they stay comparable."""
    series = [s * 10.0 ** k for k in range(4) for s in (1.0, 2.0, 5.0)]
    for softening in sorted((x for x in series if x <= MAX_SOFTENING), reverse=True):
        trial = scaled_material(mat, 1.0 / softening, adhesion_scaling)
        xi = float(collision.equilibrium_overlap(d_small_m / 2, d_small_m / 2, "jkr+vdw", trial))
        if xi <= MAX_OVERLAP_FRACTION * d_small_m:
            return 1.0 / softening
    return 1.0


# ------------------------------------------------------------ set-up ----
