"""Physics tests of the NumPy reference force law (analysis.model.forces).

Every tolerance carries its reason.  All quantities SI; STUDY.md equation numbers cited.
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from analysis.errors import ParameterError
from analysis.model import collision, forces
from tests.helpers.model import GAMMA, MAT, NU, PAIRS, Y

RADII = np.geomspace(0.5e-6, 50e-6, 5)          # sphere radii 0.5 - 50 um


def k_jkr(r_eff):
    """Minus the linear coefficient of Eq. 8, m^3."""
    return 8.0 * (1.0 - NU**2) * np.pi * GAMMA * r_eff**2 / Y


def largest_real_root_eq8(xi, r_eff):
    """Largest real root of Eq. 8 by numpy.roots, polynomial written in micrometres."""
    L = 1e-6
    coeffs = [1.0, 0.0, -2.0 * r_eff * xi / L**2, -k_jkr(r_eff) / L**3, (r_eff * xi) ** 2 / L**4]
    roots = np.roots(coeffs)
    real = roots[np.argsort(np.abs(roots.imag))[:2]]   # exactly two real roots (STUDY.md 3)
    return float(np.max(real.real)) * L


# ---------------------------------------------------------------------------
# JKR contact radius, Eq. 8
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("r1", RADII)
@pytest.mark.parametrize("r2", RADII[::2])
def test_jkr_root_matches_numpy_roots(r1, r2):
    r_eff = forces.effective_radius(r1, r2)
    xi = np.geomspace(1e-12, 1e-2 * r_eff, 40)
    a = forces.jkr_contact_radius(xi, r_eff, MAT)
    ref = np.array([largest_real_root_eq8(x, r_eff) for x in xi])
    # 1e-10: the closed form has no cancellation (~1e-15); numpy.roots (companion-matrix
    # eigenvalues) is accurate to ~1e-14 here because the two real roots stay well apart.
    np.testing.assert_allclose(a, ref, rtol=1e-10, atol=0)
    assert np.all(a > np.sqrt(r_eff * xi))      # the root of STUDY.md item 3


@pytest.mark.parametrize("r_eff", [0.25e-6, 2.5e-6, 25e-6])
def test_jkr_root_touch_limit(r_eff):
    a0 = (8.0 * (1.0 - NU**2) * np.pi * GAMMA * r_eff**2 / Y) ** (1.0 / 3.0)
    # xi = 0 is Eq. 8 with a^4 = K a: a0 exactly (rounding only).
    assert forces.jkr_contact_radius(0.0, r_eff, MAT) == pytest.approx(a0, rel=1e-14)
    assert forces.jkr_touch_radius(r_eff, MAT) == pytest.approx(a0, rel=1e-14)
    # a -> a0 from above, linearly: a/a0 = 1 + (2/3) sigma + O(sigma^2) with
    # sigma = R xi / a0^2 (differentiate (alpha^2 - sigma)^2 = alpha at sigma = 0).
    sigma = np.array([1e-9, 1e-7, 1e-5])
    xi = sigma * a0**2 / r_eff
    a = forces.jkr_contact_radius(xi, r_eff, MAT)
    np.testing.assert_allclose(a / a0 - 1.0, 2.0 / 3.0 * sigma, rtol=10 * sigma.max() + 1e-6)


def test_jkr_force_at_touch_is_8_pi_gamma_r():
    # Eq. 6 at a0^3 = 8(1-nu^2) pi gamma R^2 / Y gives exactly -8 pi gamma R_eff.
    r_eff = np.array([0.25e-6, 2.5e-6, 25e-6])
    f = forces.jkr_force(forces.jkr_touch_radius(r_eff, MAT), MAT)
    np.testing.assert_allclose(f, -8.0 * np.pi * GAMMA * r_eff, rtol=1e-13)
    # and the JKR normal force jumps there: 0 at xi = 0, F(a0) just above (item 3).
    assert forces.jkr_normal_force(0.0, r_eff[0], MAT) == 0.0
    assert forces.jkr_normal_force(1e-30, r_eff[0], MAT) == pytest.approx(
        -8.0 * np.pi * GAMMA * r_eff[0], rel=1e-12)


@settings(max_examples=200, deadline=None)
@given(r_eff=st.floats(1e-7, 1e-4), log_xi_rel=st.floats(-12, 0))
def test_jkr_root_residual(r_eff, log_xi_rel):
    xi = 10.0**log_xi_rel * r_eff * 1e-2
    a = forces.jkr_contact_radius(xi, r_eff, MAT)
    # Eq. 8 as (a^2 - R xi)^2 = K a; residual relative to the largest term (rounding).
    lhs = (a * a - r_eff * xi) ** 2
    rhs = k_jkr(r_eff) * a
    assert abs(lhs - rhs) <= 1e-12 * max(rhs, (r_eff * xi) ** 2)
    assert a > math.sqrt(r_eff * xi)


def test_jkr_zero_surface_energy_is_hertz():
    mat = MAT.replace(surface_energy_j_m2=0.0)
    xi = np.array([1e-10, 1e-8])
    np.testing.assert_allclose(forces.jkr_contact_radius(xi, 5e-6, mat), np.sqrt(5e-6 * xi),
                               rtol=1e-15)


# ---------------------------------------------------------------------------
# Hamaker van der Waals, STUDY.md item 4
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("r1,r2", PAIRS)
def test_hamaker_force_is_minus_energy_gradient(r1, r2):
    h = np.geomspace(2.0 * MAT.d_min_m, 0.9 * MAT.d_max_m, 25)
    dh = 1e-4 * h
    u = lambda x: forces.hamaker_energy(x, r1, r2, MAT.hamaker_j)
    fd = -(u(h + dh) - u(h - dh)) / (2.0 * dh)
    # 1e-6: central differences err by ~(dh/h)^2 ~ 1e-8 (U ~ 1/h), rounding ~eps h/dh ~ 1e-12
    np.testing.assert_allclose(forces.hamaker_force(h, r1, r2, MAT), fd, rtol=1e-6)


@pytest.mark.parametrize("r1,r2", PAIRS)
def test_hamaker_small_gap_limit(r1, r2):
    r_eff = r1 * r2 / (r1 + r2)
    a_h = MAT.hamaker_j
    # Expanding item 4: F = -(A_H R_eff / 6 h^2) (1 - h/R_eff + O(h^2/R1R2)).  At
    # h = 1e-4 R_eff the relative deviation is therefore 1e-4 (not below 1e-3 at
    # h = 1e-3 R_eff, hence the smaller h); bound it by 1.1e-4 and check the slope.
    for rel in (1e-4, 1e-5):
        h = rel * r_eff
        f = forces.hamaker_sphere_force(h, r1, r2, a_h)
        dev = f / (-a_h * r_eff / (6.0 * h * h)) - 1.0
        assert abs(dev) < 1.1 * rel
        assert dev == pytest.approx(-rel, rel=0.01)   # O(h/R) next term: 1 % of rel
    # the energy tends to -A_H R_eff / (6 h) likewise
    h = 1e-5 * r_eff
    assert forces.hamaker_energy(h, r1, r2, a_h) == pytest.approx(
        -a_h * r_eff / (6.0 * h), rel=2e-5)


@pytest.mark.parametrize("r1,r2", PAIRS)
def test_hamaker_cutoff_and_clamp(r1, r2):
    d_min, d_max = MAT.d_min_m, MAT.d_max_m
    f_min = forces.hamaker_sphere_force(d_min, r1, r2, MAT.hamaker_j)
    assert f_min < 0.0                                           # attractive
    # exactly zero beyond D_max, finite at D_max (cut-off inclusive)
    assert np.all(forces.hamaker_force([d_max * (1 + 1e-12), 2 * d_max, 1.0], r1, r2, MAT) == 0.0)
    assert forces.hamaker_force(d_max, r1, r2, MAT) < 0.0
    # constant (bit-for-bit the D_min value) below D_min and for overlaps
    h = np.array([d_min, 0.5 * d_min, 0.0, -1e-10, -1e-8, -1e-7])
    assert np.all(forces.hamaker_force(h, r1, r2, MAT) == f_min)


# ---------------------------------------------------------------------------
# Hertz + damping, Eq. 2, 4; walls; tangential Eq. 5
# ---------------------------------------------------------------------------
def test_hertz_without_damping():
    e_star = Y / (2.0 * (1.0 - NU**2))
    r = np.array([0.25e-6, 2.5e-6, 25e-6])[:, None]
    xi = np.geomspace(1e-12, 1e-7, 6)[None, :]
    f = forces.viscoelastic_normal_force(xi, 3.0, r, MAT, 0.0)
    # rounding only: rho_el xi^(3/2) and (4/3) E* sqrt(R xi) xi are the same product
    np.testing.assert_allclose(f, 4.0 / 3.0 * e_star * np.sqrt(r * xi) * xi, rtol=1e-13)
    assert np.all(forces.viscoelastic_normal_force([-1e-9, 0.0], 1.0, 5e-6, MAT, 1e-9) == 0.0)


def test_damping_term_and_clip():
    r, xi, a_n = 2.5e-6, 1e-9, 6e-10
    rho = forces.hertz_coefficient(r, MAT)
    rate = np.array([-10.0, -1.0, 0.0, 1.0])
    f = forces.viscoelastic_normal_force(xi, rate, r, MAT, a_n)
    np.testing.assert_allclose(f, rho * xi**1.5 + 1.5 * a_n * rho * np.sqrt(xi) * rate,
                               rtol=1e-13)
    assert f[0] < 0.0                       # Eq. 2 as written is tensile while separating fast
    fc = forces.viscoelastic_normal_force(xi, rate, r, MAT, a_n, tension_damping="clip")
    np.testing.assert_array_equal(fc, np.maximum(f, 0.0))


def test_normal_force_composition():
    r1, r2 = 2e-6, 7e-6
    r_eff = r1 * r2 / (r1 + r2)
    xi = np.array([1e-12, 1e-10, 1e-9, 5e-9])
    rate, a_n = 0.3, 5e-10
    ve = forces.viscoelastic_normal_force(xi, rate, r_eff, MAT, a_n)
    jkr = forces.jkr_normal_force(xi, r_eff, MAT)
    vdw = forces.hamaker_force(-xi, r1, r2, MAT)
    kw = dict(overlap_rate_m_s=rate, damping_time_s=a_n)
    np.testing.assert_allclose(forces.normal_force(-xi, r1, r2, "none", MAT, **kw), ve, rtol=1e-14)
    np.testing.assert_allclose(forces.normal_force(-xi, r1, r2, "jkr", MAT, **kw), ve + jkr,
                               rtol=1e-14)
    np.testing.assert_allclose(forces.normal_force(-xi, r1, r2, "jkr+vdw", MAT, **kw),
                               ve + jkr + vdw, rtol=1e-14)
    # out of contact: sets I and II feel nothing, set III only vdW up to D_max
    h = np.array([0.0, 1e-10, 1e-8, 1e-6, 1.1e-6])
    assert np.all(forces.normal_force(h, r1, r2, "none", MAT) == 0.0)
    assert np.all(forces.normal_force(h, r1, r2, "jkr", MAT) == 0.0)
    np.testing.assert_array_equal(forces.normal_force(h, r1, r2, "jkr+vdw", MAT),
                                  forces.hamaker_force(h, r1, r2, MAT))
    # vdw_contact off: the Hamaker term only across a gap, so in contact set III = set II
    np.testing.assert_allclose(forces.normal_force(-xi, r1, r2, "jkr+vdw", MAT, vdw_contact="off",
                                                   **kw), ve + jkr, rtol=1e-14)
    np.testing.assert_array_equal(forces.normal_force(h, r1, r2, "jkr+vdw", MAT, vdw_contact="off"),
                                  forces.hamaker_force(h, r1, r2, MAT))
    with pytest.raises(ValueError, match="vdw_contact"):
        forces.normal_force(h, r1, r2, "jkr+vdw", MAT, vdw_contact="maybe")


def test_wall_is_infinite_partner_without_attraction():
    r, xi, rate, a_n = 3e-6, np.array([-1e-9, 1e-10, 2e-9]), -0.2, 6e-10
    f = forces.wall_normal_force(xi, rate, r, MAT, a_n)
    np.testing.assert_allclose(f, forces.viscoelastic_normal_force(xi, rate, r, MAT, a_n),
                               rtol=1e-15)
    # R2 -> infinity limit of the pair law (model none): R_eff = R (1 - R/R2), 1e-9 here
    far = forces.normal_force(-xi, r, 1e9 * r, "none", MAT, rate, a_n)
    np.testing.assert_allclose(far, f, rtol=2e-9)


def test_tangential_coefficients():
    r, xi, a_n = 2.5e-6, 4e-9, 6e-10
    g = Y / (2.0 * (1.0 + NU))
    assert forces.tangential_stiffness(xi, r, MAT) == pytest.approx(
        4.0 * g / (2.0 - NU) * math.sqrt(r * xi), rel=1e-14)
    assert forces.tangential_damping(xi, r, MAT, a_n) == pytest.approx(
        a_n * Y / (1.0 - NU**2) * math.sqrt(r * xi), rel=1e-14)
    assert forces.tangential_stiffness(-1e-9, r, MAT) == 0.0
    assert forces.tangential_damping(0.0, r, MAT, a_n) == 0.0


# ---------------------------------------------------------------------------
# collision time, Eq. 13
# ---------------------------------------------------------------------------
def test_collision_time_eq13_d20um():
    r = 10e-6
    m_eff = forces.effective_mass(forces.sphere_mass(r, MAT), forces.sphere_mass(r, MAT))
    t = forces.collision_time(m_eff, forces.effective_radius(r, r), MAT, 1.0)
    assert t == pytest.approx(62e-9, rel=0.02)      # STUDY.md: T_col ~ 62 ns (2 digits)


# ---------------------------------------------------------------------------
# bad parameters
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [0.0, -1e-6, np.nan, np.inf])
def test_bad_radius(bad):
    with pytest.raises(ParameterError, match="r1_m"):
        forces.normal_force(1e-9, bad, 5e-6, "jkr", MAT)
    with pytest.raises(ParameterError, match="r2_m"):
        forces.normal_force(1e-9, 5e-6, [5e-6, bad], "jkr", MAT)
    with pytest.raises(ParameterError, match="r_eff_m"):
        forces.jkr_contact_radius(1e-9, bad, MAT)
    with pytest.raises(ParameterError, match="r_m"):
        forces.wall_normal_force(1e-9, 0.0, bad, MAT, 0.0)
    with pytest.raises(ParameterError, match="r1_m"):
        collision.head_on_restitution(1e-10, bad, 5e-6, 1.0, MAT)
    with pytest.raises(ParameterError, match="myradius"):
        forces.validate_radius("myradius", bad)


def test_unknown_model():
    with pytest.raises(ValueError, match=r"model.*'dmt'"):
        forces.normal_force(1e-9, 5e-6, 5e-6, "dmt", MAT)
    with pytest.raises(ValueError, match="model"):
        collision.equilibrium_overlap(5e-6, 5e-6, "JKR", MAT)
    with pytest.raises(ValueError, match="tension_damping"):
        forces.viscoelastic_normal_force(1e-9, 0.0, 5e-6, MAT, 0.0, tension_damping="cut")


def test_bad_damping_time_and_velocity():
    with pytest.raises(ParameterError, match="damping_time_s"):
        forces.viscoelastic_normal_force(1e-9, 0.0, 5e-6, MAT, -1e-10)
    with pytest.raises(ParameterError, match="impact_velocity_m_s"):
        collision.head_on_restitution(1e-10, 5e-6, 5e-6, 0.0, MAT)
