"""The pure pieces of yade_scripts/ppyade.py, which need only NumPy and always run: the
restitution <-> damping ratio, the floor's stiffness, the dump writer."""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.model.material import GLASS
from analysis.sample import packing

import ppyade  # noqa: E402  (yade_scripts/ is on sys.path: tests/conftest.py)


@pytest.mark.slow
def test_damping_ratio_matches_thornton_fit():
    """beta_n from our solution of YADE's damped-Hertz ODE agrees with the fit of
    Thornton et al. (2013, Eqs. B6-B7) that YADE itself uses for `en`, to 0.2 % over
    e = 0.3-0.9, where that fit is accurate; and e(beta_n) returns e to 1e-5."""
    h = [-6.918798, -16.41105, 146.8049, -796.4559, 2928.711, -7206.864, 11494.29,
         -11342.18, 6276.757, -1489.915]
    es = (0.3, 0.5, 0.7, 0.9)
    betas = [ppyade.beta_for_restitution(e) for e in es]
    for e, beta in zip(es, betas):
        alpha = sum(c * e ** (k + 1) for k, c in enumerate(h))
        thornton = math.sqrt(1.0 / (1.0 - (1.0 + e) ** 2 * math.exp(alpha)) - 1.0)
        assert beta == pytest.approx(thornton, rel=2e-3)
    np.testing.assert_allclose(ppyade.restitution_of_beta(betas, h=2.5e-4), es, rtol=0, atol=1e-5)


def test_damping_ratios_match_our_tangential_damping():
    """Ours: the tangential damping coefficient A_t sqrt(R xi) equals the normal one
    (3/2) A_n rho_el sqrt(xi).  YADE's are 2 beta sqrt(m k); with beta_s / beta_n =
    sqrt(k_n / k_s) they are equal too (k_n = 3/2 kno sqrt(xi), k_s = kso sqrt(xi))."""
    nu = GLASS.poisson
    estar, gstar = GLASS.youngs_pa / (2 * (1 - nu ** 2)), GLASS.youngs_pa / (2 * (1 + nu)) / (2 * (2 - nu))
    kn, ks = 1.5 * 4 / 3 * estar, 8 * gstar
    assert ppyade.shear_beta_factor(nu) == pytest.approx(math.sqrt(kn / ks), rel=1e-12)


def test_floor_youngs_gives_our_floor_stiffness():
    """YADE's box-sphere contact has R_eff = R/2 (refR1 = refR2 = R); with the floor's E
    raised to Y/(sqrt 2 - 1), its E* sqrt(R_eff) equals our floor's E* sqrt(R) (R2 -> oo)."""
    y, nu = 1e9, 0.24
    yf = ppyade.floor_youngs(y)
    estar_yade = y * yf / ((1 - nu ** 2) * yf + (1 - nu ** 2) * y)
    assert estar_yade * math.sqrt(0.5) == pytest.approx(y / (2 * (1 - nu ** 2)), rel=1e-12)


def test_dump_is_measured_as_a_lammps_dump(tmp_path):
    """ppyade.write_dump is read by analysis.sample.packing like a LAMMPS dump: same particles,
    same Eq. 11 of the bed as measuring the arrays directly."""
    rng = np.random.default_rng(0)
    n, lx = 200, 1e-4
    pos = rng.uniform(0, lx, (n, 3))
    rad = rng.uniform(2e-6, 5e-6, n)
    vel = rng.normal(size=(n, 3))
    f = tmp_path / "final.dump"
    ppyade.write_dump(f, 7, lx, lx, lx, np.arange(1, n + 1), rad, pos, vel)
    frame = packing.read_lammps_dump(f)
    np.testing.assert_array_equal(frame["positions"], pos)
    np.testing.assert_array_equal(frame["radii"], rad)
    direct = packing.bed_packing(pos, rad, lx, lx)["eq11"]    # the same definition (in flight left out)
    via = packing.phi_of_dump(f)["eq11"]
    assert via["phi_mean"] == direct["phi_mean"] and via["phi_std"] == direct["phi_std"]
