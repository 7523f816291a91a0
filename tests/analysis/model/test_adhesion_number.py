"""The adhesion number Ad = w / (2 rho_p U^2 R) (analysis.model.adhesion_number): the work
of adhesion of each model against the closed forms, the free-fall impact speed, the
numbers the published sizes give at 1 m/s, and how the quick softening scales them."""
from __future__ import annotations

import math

import pytest

from analysis.errors import ParameterError
from analysis.model import adhesion_number as adn
from analysis.model import fall, forces
from analysis.model.material import GLASS, scaled_material

GAMMA = GLASS.surface_energy_j_m2


def test_work_of_adhesion_of_each_model():
    """none: 0; jkr: 2 gamma (0.1 J/m^2 for glass); jkr+vdw: 2 gamma plus the flat-plate
    Hamaker work A_H / (12 pi D_min^2) = 1e-19 / (12 pi (0.165 nm)^2) = 0.09743 J/m^2."""
    assert adn.work_of_adhesion_j_m2(GLASS, "none") == 0.0
    assert adn.work_of_adhesion_j_m2(GLASS, "jkr") == pytest.approx(0.1, rel=1e-15)
    assert adn.work_of_adhesion_j_m2(GLASS, "jkr+vdw") == pytest.approx(0.1 + 0.0974318, rel=1e-6)
    with pytest.raises(ParameterError, match="model='dmt'"):
        adn.work_of_adhesion_j_m2(GLASS, "dmt")


def test_hamaker_work_is_the_flat_limit_of_the_sphere_force():
    """Derjaguin: two spheres of radius R >> D feel F(D) = 2 pi R_eff W_flat(D), so the
    sphere-sphere Hamaker force of docs/study.md at D_min over 2 pi R_eff (R = 1 cm) is the
    flat-plate work A_H / (12 pi D_min^2); with Eq. 10 it is 2 gamma, and w = 4 gamma."""
    r = 1e-2
    flat = -float(forces.hamaker_sphere_force(GLASS.d_min_m, r, r, GLASS.hamaker_j)) / (2 * math.pi * r / 2)
    assert adn.hamaker_work_j_m2(GLASS) == pytest.approx(flat, rel=1e-6)
    eq10 = GLASS.replace(hamaker_j=24 * math.pi * GLASS.d_min_m ** 2 * GAMMA)
    assert adn.hamaker_work_j_m2(eq10) == pytest.approx(2 * GAMMA, rel=1e-14)
    assert adn.work_of_adhesion_j_m2(eq10, "jkr+vdw") == pytest.approx(4 * GAMMA, rel=1e-14)


def test_impact_speed_is_free_fall():
    """U^2 / 2 = U0^2 / 2 + g h: the experiment's 12 cm outlet gives 1.534 m/s from rest;
    a 1.2 mm column released at 1 m/s arrives at 1.0117 m/s."""
    assert fall.arrival_speed_m_s(0.0, 0.12, 9.81) == pytest.approx(1.53440, rel=1e-5)
    assert fall.arrival_speed_m_s(1.0, 1.2e-3, 9.81) == pytest.approx(1.0117035, rel=1e-7)
    assert fall.arrival_speed_m_s(3.0, 0.0, 9.81) == 3.0


@pytest.mark.parametrize("mean_d_um,ad", [(52.04, 0.7686), (13.96, 2.865), (3.88, 10.31)])
def test_adhesion_numbers_at_one_metre_per_second(mean_d_um, ad):
    """Ad = 0.1 / (2 x 2500 x 1^2 x <d>/2) for set II of the real material at 1 m/s:
    0.77 for sample i, 2.9 for d, 10.3 for a (the regimes where Liu et al.'s Phi depends
    on Ad)."""
    w = adn.work_of_adhesion_j_m2(GLASS, "jkr")
    assert adn.adhesion_number(w, GLASS.density_kg_m3, 1.0, mean_d_um * 1e-6 / 2) == pytest.approx(ad, rel=1e-3)


def test_run_numbers_under_softening():
    """The similar rule scales gamma and A_H / D_min^2 by S^(2/5): the number of the
    material as used is S^(2/5) times that of the unscaled material, for both adhesive
    models, at U = sqrt(U0^2 + 2 g H)."""
    s = 1e-3
    used = scaled_material(GLASS, s, "similar")
    for model in ("jkr", "jkr+vdw"):
        out = adn.run_adhesion_numbers(used, GLASS, model, 0.4, 10e-6)
        assert out["impact_speed_m_s"] == 0.4
        assert out["adhesion_number"] / out["adhesion_number_material"] == pytest.approx(s ** 0.4, rel=1e-12)
    none = adn.run_adhesion_numbers(used, GLASS, "none", 0.4, 10e-6)
    assert none["adhesion_number"] == none["adhesion_number_material"] == 0.0


@pytest.mark.parametrize("speed,radius", [(0.0, 1e-6), (1.0, 0.0), (-1.0, 1e-6)])
def test_bad_speed_or_radius(speed, radius):
    with pytest.raises(ParameterError, match="must be positive"):
        adn.adhesion_number(0.1, 2500.0, speed, radius)
