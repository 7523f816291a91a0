"""The contact-adhesion sub-models of analysis.model (classic JKR, DMT) and the readings
of the friction cap, against closed forms derived independently of the code's route."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from analysis.errors import ParameterError
from analysis.model import adhesion_dmt, adhesion_jkr, friction_cap
from analysis.model import forces as F
from analysis.model.material import GLASS
from powderpack.lammps_input import LawSettings

R_EFF = 1e-6
GAMMA = GLASS.surface_energy_j_m2
W = 2 * GAMMA                                            # work of adhesion
E_STAR = GLASS.youngs_pa / (2 * (1 - GLASS.poisson ** 2))


def _classic_overlap(a):
    """JKR (1971): xi = a^2/R - sqrt(2 pi w a/E*)."""
    return a * a / R_EFF - np.sqrt(2 * np.pi * W * a / E_STAR)


def _classic_force(a):
    """JKR (1971): F = 4 E* a^3/(3R) - sqrt(8 pi w E* a^3)."""
    return 4 * E_STAR * a ** 3 / (3 * R_EFF) - np.sqrt(8 * np.pi * W * E_STAR * a ** 3)


def test_contact_radius_solves_the_jkr_relation_on_the_stable_branch():
    """a(xi) from the scaled quartic satisfies xi = a^2/R - sqrt(2 pi w a/E*) to 1e-12 of
    a0^2/R from xi_c to deep overlap, and lies on the stable branch (dxi/da > 0)."""
    a0 = float(F.jkr_touch_radius(R_EFF, GLASS))
    xi_c = float(adhesion_jkr.separation_overlap(R_EFF, GLASS))
    xi = np.concatenate([np.linspace(xi_c, 0, 200), np.geomspace(1e-3, 1e3, 200) * a0 ** 2 / R_EFF])
    a = adhesion_jkr.contact_radius(xi, R_EFF, GLASS)
    np.testing.assert_allclose(_classic_overlap(a), xi, rtol=0, atol=1e-12 * a0 ** 2 / R_EFF)
    slope = 2 * a / R_EFF - 0.5 * np.sqrt(2 * np.pi * W / (E_STAR * a))
    assert np.all(slope[1:] > 0)
    assert np.isnan(adhesion_jkr.contact_radius(1.001 * xi_c, R_EFF, GLASS))


def test_separation_overlap_is_the_end_of_the_branch():
    """xi_c = -(3/4)(pi^2 w^2 R/E*^2)^(1/3) is the minimum of the JKR relation over a."""
    res = minimize_scalar(_classic_overlap, bounds=(1e-12, 1e-6), method="bounded",
                          options={"xatol": 1e-18})
    xi_c = float(adhesion_jkr.separation_overlap(R_EFF, GLASS))
    assert xi_c == pytest.approx(res.fun, rel=1e-9)
    assert xi_c == pytest.approx(-0.75 * (np.pi ** 2 * W ** 2 * R_EFF / E_STAR ** 2) ** (1 / 3), rel=1e-12)


def test_classic_force_curve_and_pulloff_force():
    """The force along the branch is JKR's F(a) (to 1e-12); its minimum, the pull-off force
    under load control, is 3 pi gamma R = 1.5 pi w R; at touch -(8/3) pi gamma R, at the
    end of the branch -(5/3) pi gamma R."""
    a0 = float(F.jkr_touch_radius(R_EFF, GLASS))
    # from just inside the end of the branch (the contact holds while xi > xi_c)
    xi = np.linspace((1 - 1e-12) * float(adhesion_jkr.separation_overlap(R_EFF, GLASS)),
                     3 * a0 ** 2 / R_EFF, 500)
    fn = adhesion_jkr.normal_force(xi, R_EFF, GLASS, touching=True)
    a = adhesion_jkr.contact_radius(xi, R_EFF, GLASS)
    np.testing.assert_allclose(fn, _classic_force(a), rtol=1e-12, atol=1e-12 * np.pi * GAMMA * R_EFF)
    res = minimize_scalar(_classic_force, bounds=(1e-3 * a0, 2 * a0), method="bounded",
                          options={"xatol": 1e-18})
    assert -res.fun == pytest.approx(1.5 * np.pi * W * R_EFF, rel=1e-9)
    assert float(adhesion_jkr.pulloff_force(R_EFF, GLASS)) == pytest.approx(-res.fun, rel=1e-9)
    touch = adhesion_jkr.normal_force(1e-300, R_EFF, GLASS, touching=False)
    assert touch == pytest.approx(-8 / 3 * np.pi * GAMMA * R_EFF, rel=1e-9)
    assert fn[0] == pytest.approx(-5 / 3 * np.pi * GAMMA * R_EFF, rel=1e-5)


def test_hysteresis_loading_and_unloading_branches():
    """Loading: no force at h > 0. Unloading: the contact holds into tension down to xi_c,
    then none; in overlap the two branches are one."""
    xi_c = float(adhesion_jkr.separation_overlap(R_EFF, GLASS))
    xi = np.array([1.5 * xi_c, 0.5 * xi_c, -1e-300, 1e-12])
    loading = adhesion_jkr.normal_force(xi, R_EFF, GLASS, touching=False)
    unloading = adhesion_jkr.normal_force(xi, R_EFF, GLASS, touching=True)
    np.testing.assert_array_equal(loading[:3], 0)
    assert unloading[0] == 0 and unloading[1] < 0 and unloading[2] < 0
    assert loading[3] == unloading[3] < 0


def test_classic_damping_is_eq2_with_the_jkr_radius():
    """Without adhesion (gamma = 0) classic JKR is Eq. 2, damping included."""
    mat = GLASS.replace(surface_energy_j_m2=0.0, hamaker_j=0.0)
    xi = np.geomspace(1e-12, 1e-8, 20)
    jkr = adhesion_jkr.normal_force(xi, R_EFF, mat, touching=False, overlap_rate_m_s=0.3,
                                    damping_time_s=1e-8)
    eq2 = F.viscoelastic_normal_force(xi, 0.3, R_EFF, mat, 1e-8)
    np.testing.assert_allclose(jkr, eq2, rtol=1e-12)


def test_dmt_is_hertz_less_4_pi_gamma_r():
    """DMT: Eq. 2 - 4 pi gamma R in contact, 0 out of it; pull-off 4 pi gamma R = 2 pi w R."""
    xi = np.array([-1e-9, 1e-12, 1e-9])
    fn = adhesion_dmt.normal_force(xi, R_EFF, GLASS)
    hertz = 4 / 3 * E_STAR * np.sqrt(R_EFF) * np.maximum(xi, 0) ** 1.5
    np.testing.assert_allclose(fn[1:], hertz[1:] - 2 * np.pi * W * R_EFF, rtol=1e-12)
    assert fn[0] == 0
    assert float(adhesion_dmt.pulloff_force(R_EFF, GLASS)) == pytest.approx(4 * np.pi * GAMMA * R_EFF)


def test_normal_force_dispatches_the_aspects():
    """forces.normal_force with the aspects: the model alias gives the model set's curve, an
    explicit aspect replaces the model's."""
    h = -np.geomspace(1e-12, 1e-8, 10)
    r = 2 * R_EFF
    np.testing.assert_array_equal(F.normal_force(h, r, r, "jkr", GLASS),
                                  F.normal_force(h, r, r, "none", GLASS, adhesion="jkr-paper"))
    np.testing.assert_array_equal(F.normal_force(h, r, r, "jkr+vdw", GLASS, adhesion="dmt"),
                                  adhesion_dmt.normal_force(-h, R_EFF, GLASS)
                                  + F.hamaker_force(h, r, r, GLASS))
    with pytest.raises(ParameterError, match="adhesion"):
        F.normal_force(h, r, r, "jkr", GLASS, adhesion="jkr-classic")


def test_pulloff_cap_readings():
    """The cap |F_ne + 2 F_po|: at zero load of classic JKR (F_ne = 0) it is 6 pi gamma R; of
    DMT at touch (F_ne = -F_po) 4 pi gamma R; the paper's JKR's F_po is the largest tension
    of its curve (found here by root-finding dF/dxi = 0)."""
    scale = np.pi * GAMMA * R_EFF
    assert friction_cap.cap_force("pulloff", 0, 0, 0.0, "jkr", R_EFF, GLASS) == pytest.approx(6 * scale)
    assert friction_cap.cap_force("pulloff", 0, 0, -4 * scale, "dmt", R_EFF, GLASS) == pytest.approx(4 * scale)
    assert friction_cap.cap_force("ve", 1.0, 2.0, 3.0, "jkr", R_EFF, GLASS) == 1.0
    assert friction_cap.cap_force("total", 1.0, 2.0, 3.0, "jkr", R_EFF, GLASS) == 2.0
    r = 2 * R_EFF

    def slope(xi):
        step = 1e-6 * xi
        return (F.normal_force(-(xi + step), r, r, "jkr", GLASS)
                - F.normal_force(-(xi - step), r, r, "jkr", GLASS)) / (2 * step)
    a0 = float(F.jkr_touch_radius(R_EFF, GLASS))
    xi_min = brentq(slope, 1e-4 * a0 ** 2 / R_EFF, a0 ** 2 / R_EFF, xtol=1e-22)
    paper = -float(F.normal_force(-xi_min, r, r, "jkr", GLASS))
    assert friction_cap.pulloff_scale("jkr-paper") * scale == pytest.approx(paper, rel=1e-8)


def test_vdw_contact_off_needs_the_hamaker_force():
    """vdw_contact sets where the Hamaker force acts: without one it is refused, naming it."""
    with pytest.raises(ParameterError, match="vdw_contact"):
        LawSettings(model="jkr", vdw_contact="off")
    with pytest.raises(ParameterError, match="vdw_contact"):
        LawSettings(model="jkr+vdw", noncontact="none", vdw_contact="off")
    LawSettings(model="jkr", noncontact="hamaker", vdw_contact="off")


def test_jkr_hysteresis_is_classic_jkrs():
    """jkr_hysteresis off with another adhesion says nothing: refused, naming it."""
    with pytest.raises(ParameterError, match="jkr_hysteresis"):
        LawSettings(model="jkr", jkr_hysteresis="off")
    LawSettings(model="jkr", adhesion="jkr", jkr_hysteresis="off")
