"""The energy scale of adhesion against gravity, per sample (docs/protocol.md, "Presets").

For each sample of data/samples.csv: a d1 fine snapping into adhesive contact (jkr+vdw)
with a d50 particle, at the real Y, at the quick preset's stiffness with its adhesion
scaling (analysis.model.material.DEFAULT_ADHESION_SCALING) and at the quick rule's
stiffness with gamma and A_H kept (`none`): the energy released
(analysis.model.collision.snap_in_energy, J), the relative speed it would give the pair
undamped (m/s), and that speed over the free-fall speed sqrt(2 g 22.5 <d>) of a quick column
(fill height about 22.5 <d> for a 10 <d> bed at Phi(0) = 0.2).  Usage:

    python -m benchmarks.energy_scale
"""
from __future__ import annotations

import numpy as np

from analysis.model import collision, forces as F
from analysis.model.material import DEFAULT_ADHESION_SCALING, GLASS, scaled_material
from analysis.sample.psd import load_samples
from powderpack.deposit import auto_stiffness_scale

FILL_HEIGHT_PER_MEAN_D = 22.5    # a 10 <d> bed at Phi ~ 0.45 poured from Phi(0) = 0.2


def snap_in(d_fine_m: float, d_partner_m: float, scale: float, rule: str):
    """(energy J, undamped relative speed m/s) of the jkr+vdw snap-in at Y * scale, the
    adhesion scaled by ``rule``."""
    mat = scaled_material(GLASS, scale, rule)
    energy = float(collision.snap_in_energy(d_fine_m / 2, d_partner_m / 2, "jkr+vdw", mat))
    m1, m2 = (float(F.sphere_mass(d / 2, mat)) for d in (d_fine_m, d_partner_m))
    return energy, float(np.sqrt(2.0 * energy * (m1 + m2) / (m1 * m2)))


def main() -> int:
    rule = DEFAULT_ADHESION_SCALING
    print(f"sample  <d>/um  d1/um  S ({rule}) S (none)  snap-in real Y/J  {rule}/J  none/J  "
          f"speed real Y/{rule}/none m/s  free fall m/s  ratio real Y/{rule}/none")
    for name, row in load_samples().iterrows():
        d1, d50, mean_d = (row[k] * 1e-6 for k in ("d1_3_um", "d50_3_um", "mean_d_um"))
        scale_scaled, scale_kept = (auto_stiffness_scale(d1, GLASS, r) for r in (rule, "none"))
        wr, vr = snap_in(d1, d50, 1.0, rule)
        wq, vq = snap_in(d1, d50, scale_scaled, rule)
        wn, vn = snap_in(d1, d50, scale_kept, "none")
        v_fall = float(np.sqrt(2.0 * GLASS.gravity_m_s2 * FILL_HEIGHT_PER_MEAN_D * mean_d))
        print(f"{name:>6} {row['mean_d_um']:7.2f} {row['d1_3_um']:6.2f} {1 / scale_scaled:8.0f} "
              f"{1 / scale_kept:8.0f} {wr:17.2e} {wq:9.2e} {wn:8.2e} {vr:10.2f} / {vq:.2f} / {vn:.2f} "
              f"{v_fall:14.3f} {vr / v_fall:10.1f} / {vq / v_fall:.1f} / {vn / v_fall:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
