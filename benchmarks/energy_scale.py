"""The energy scale of adhesion against gravity, per sample (docs/protocol.md, "Presets").

For each sample of data/samples.csv: a d1 fine snapping into adhesive contact (jkr+vdw)
with a d50 particle, at the quick preset's stiffness and at the real Y: the energy
released (analysis.model.collision.snap_in_energy, J), the relative speed it would give the pair
undamped (m/s), and that speed over the free-fall speed sqrt(2 g 22.5 <d>) of a quick column
(fill height about 22.5 <d> for a 10 <d> bed at Phi(0) = 0.2).  Usage:

    python -m benchmarks.energy_scale
"""
from __future__ import annotations

import numpy as np

from analysis.model import collision, forces as F
from analysis.model.material import GLASS
from analysis.sample.psd import load_samples
from powderpack.deposit import auto_stiffness_scale

FILL_HEIGHT_PER_MEAN_D = 22.5    # a 10 <d> bed at Phi ~ 0.45 poured from Phi(0) = 0.2


def snap_in(d_fine_m: float, d_partner_m: float, scale: float):
    """(energy J, undamped relative speed m/s) of the jkr+vdw snap-in at Y * scale."""
    mat = GLASS.replace(youngs_pa=GLASS.youngs_pa * scale)
    energy = float(collision.snap_in_energy(d_fine_m / 2, d_partner_m / 2, "jkr+vdw", mat))
    m1, m2 = (float(F.sphere_mass(d / 2, mat)) for d in (d_fine_m, d_partner_m))
    return energy, float(np.sqrt(2.0 * energy * (m1 + m2) / (m1 * m2)))


def main() -> int:
    print("sample  <d>/um  d1/um  Y_used/Y  snap-in quick/J  real Y/J  speed quick/real m/s  "
          "free fall m/s  ratio quick  real Y")
    for name, row in load_samples().iterrows():
        d1, d50, mean_d = (row[k] * 1e-6 for k in ("d1_3_um", "d50_3_um", "mean_d_um"))
        scale = auto_stiffness_scale(d1, GLASS)
        (wq, vq), (wr, vr) = snap_in(d1, d50, scale), snap_in(d1, d50, 1.0)
        v_fall = float(np.sqrt(2.0 * GLASS.gravity_m_s2 * FILL_HEIGHT_PER_MEAN_D * mean_d))
        print(f"{name:>6} {row['mean_d_um']:7.2f} {row['d1_3_um']:6.2f} {scale:9.3g} {wq:16.2e} "
              f"{wr:9.2e} {vq:11.2f} / {vr:.2f} {v_fall:14.3f} {vq / v_fall:12.1f} {vr / v_fall:7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
