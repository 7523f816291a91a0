"""Physics tests of the NumPy model's two-body results (analysis.model.collision): the
restitution of a head-on collision, the contact time, the static adhesive contact
(equilibrium, pull-off, snap-in) and the damping bound on the time step.

Every tolerance carries its reason.  All quantities SI; STUDY.md equation numbers cited.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import beta as beta_fn

from analysis.errors import ParameterError
from analysis.model import collision, forces
from analysis.model.material import GLASS
from tests.helpers.model import GAMMA, MAT, PAIRS


# ---------------------------------------------------------------------------
# restitution (model's own head-on collision)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["allow", "clip"])
@pytest.mark.parametrize("e", [0.5, 0.9, 0.99])
def test_restitution_roundtrip(e, mode):
    a_n = collision.damping_time_from_restitution(e, tension_damping=mode)
    assert a_n > 0.0
    r = collision.REFERENCE_DIAMETER_M / 2
    got = collision.head_on_restitution(a_n, r, r, collision.REFERENCE_VELOCITY_M_S, MAT, mode)
    # 1e-6 requested; brentq converges to ~1e-15 in beta, the ODE to ~1e-10
    assert got == pytest.approx(e, abs=1e-6)


def test_no_damping_is_elastic():
    # energy conservation of the undamped Hertz ODE, DOP853 at rtol 1e-11
    for r1, r2, v in [(5e-6, 5e-6, 1.0), (0.5e-6, 50e-6, 0.05)]:
        assert collision.head_on_restitution(0.0, r1, r2, v, MAT) == pytest.approx(1.0, abs=1e-8)
    assert collision.damping_time_from_restitution(1.0) == 0.0


def test_restitution_small_damping_series():
    # First order in b = (3/2) A_n v^(1/5) (rho_el/M_eff)^(2/5): 1 - e = C1 b with
    # C1 = 2 int_0^xm sqrt(x) sqrt(1 - (4/5) x^(5/2)) dx (energy dissipated on the undamped
    # Hertz path, xm = (5/4)^(2/5)); literature (Ramirez et al., PRE 60, 4465, 1999):
    # C1 = 1.15344, C2 = 0.79826 in e = 1 - C1 b + C2 b^2 + O(b^3).
    xm = 1.25**0.4
    c1 = 2.0 * quad(lambda x: math.sqrt(x * max(1.0 - 0.8 * x**2.5, 0.0)), 0.0, xm,
                    epsabs=1e-14, epsrel=1e-14)[0]
    assert c1 == pytest.approx(1.15344, abs=1e-5)     # quoted to 6 digits
    r, v, a_n = 5e-6, 1.0, 1e-11
    res = collision.head_on_collision(a_n, r, r, v, MAT)
    b = res.damping_number
    assert 1e-3 < b < 1e-2
    series = 1.0 - c1 * b + 0.79826 * b * b
    # tolerance: the O(b^3) term (~0.6 b^3 measured at b = 0.01), C2's last digit, ODE 1e-10
    assert abs(res.restitution - series) < b**3 + 1e-5 * b**2 + 1e-10


@pytest.mark.parametrize("mode", ["allow", "clip"])
def test_restitution_decreases_with_velocity(mode):
    # Brilliantov model: e depends on A_n v^(1/5), so it falls with impact speed
    a_n = collision.default_damping_time(MAT, mode)
    v = np.array([0.01, 0.1, 1.0, 10.0])
    e = collision.head_on_restitution(a_n, 5e-6, 5e-6, v, MAT, mode)
    assert np.all(np.diff(e) < 0.0)
    assert e[2] == pytest.approx(collision.DEFAULT_RESTITUTION, abs=1e-6)
    # and rises with size (larger spheres are less damped at equal A_n)
    e_big = collision.head_on_restitution(a_n, 25e-6, 25e-6, 1.0, MAT, mode)
    assert e_big > e[2]


def test_default_reference_constants():
    assert collision.DEFAULT_RESTITUTION == 0.9
    assert collision.REFERENCE_VELOCITY_M_S == 1.0
    assert collision.REFERENCE_DIAMETER_M == 10e-6


# ---------------------------------------------------------------------------
# contact time, Eq. 13
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("r1,r2,v", [(10e-6, 10e-6, 1.0), (0.5e-6, 5e-6, 0.2)])
def test_hertz_contact_time_prefactor(r1, r2, v):
    # exact undamped Hertz: T = 2 (5/4)^(2/5) (2/5) B(2/5, 1/2) (M/rho)^(2/5) v^(-1/5)
    exact = 2.0 * 1.25**0.4 * 0.4 * beta_fn(0.4, 0.5)
    assert exact == pytest.approx(2.0 * 1.6, rel=0.01)                # "3.21 ~ 2 x 1.6"
    res = collision.head_on_collision(0.0, r1, r2, v, MAT)
    r_eff = forces.effective_radius(r1, r2)
    m_eff = forces.effective_mass(forces.sphere_mass(r1, MAT), forces.sphere_mass(r2, MAT))
    scale = (m_eff / forces.hertz_coefficient(r_eff, MAT)) ** 0.4 * v**-0.2
    assert res.contact_time_s == pytest.approx(exact * scale, rel=1e-9)   # ODE accuracy
    # Eq. 13 prefactor 3.21 vs exact 3.218: 0.25 %, well inside 1 %
    assert res.contact_time_s == pytest.approx(
        forces.collision_time(m_eff, r_eff, MAT, v), rel=0.01)
    # max overlap (5/4)^(2/5) xi0 from energy conservation
    xi0 = collision.overlap_scale(m_eff, r_eff, MAT, v)
    assert res.max_overlap_m == pytest.approx(1.25**0.4 * xi0, rel=1e-9)


# ---------------------------------------------------------------------------
# static adhesive contact
# ---------------------------------------------------------------------------
C_EQ = (2.0 / 3.0) ** (2.0 / 3.0)


def _dimensionless_jkr_tension(sigma):
    """-F/(pi gamma R_eff) of set II at sigma = R xi / a0^2: 8 alpha^(3/2) - (16/3) sigma^(3/2).

    Follows from Eqs. 2, 4, 6, 8 with a = a0 alpha (F_JKR(a0) = -8 pi gamma R_eff); alpha
    from numpy.roots of the scaled Eq. 8, independently of analysis.model.forces.
    """
    out = []
    for s in np.atleast_1d(sigma):
        roots = np.roots([1.0, 0.0, -2.0 * s, -1.0, s * s])
        alpha = np.max(roots[np.argsort(np.abs(roots.imag))[:2]].real)
        out.append(8.0 * alpha**1.5 - 16.0 / 3.0 * s**1.5)
    return np.array(out)


def test_equilibrium_overlap_jkr_universal():
    # set II at rest: (16/3) sigma^(3/2) = 8 alpha^(3/2)  =>  alpha = c sigma, c = (2/3)^(2/3),
    # and Eq. 8 gives sigma (c^2 sigma - 1)^2 = c on the branch c^2 sigma > 1.
    sigma_eq = brentq(lambda s: s * (C_EQ**2 * s - 1.0) ** 2 - C_EQ, 1.0 / C_EQ**2, 10.0,
                      xtol=1e-15)
    for r1, r2 in PAIRS:
        r_eff = forces.effective_radius(r1, r2)
        a0 = forces.jkr_touch_radius(r_eff, MAT)
        xi_eq = collision.equilibrium_overlap(r1, r2, "jkr", MAT)
        assert xi_eq == pytest.approx(sigma_eq * a0**2 / r_eff, rel=1e-9)   # root-finder tol
        for model in ("jkr", "jkr+vdw"):
            xi = collision.equilibrium_overlap(r1, r2, model, MAT)
            scale = 8.0 * np.pi * GAMMA * r_eff            # force scale at touch
            assert abs(forces.normal_force(-xi, r1, r2, model, MAT)) < 1e-12 * scale
            # stable: repulsive when pushed in, attractive when pulled out
            assert forces.normal_force(-xi * (1 + 1e-6), r1, r2, model, MAT) > 0.0
            assert forces.normal_force(-xi * (1 - 1e-6), r1, r2, model, MAT) < 0.0
        # vdW adds attraction: deeper equilibrium
        assert collision.equilibrium_overlap(r1, r2, "jkr+vdw", MAT) > xi_eq
        assert collision.equilibrium_overlap(r1, r2, "none", MAT) == 0.0


def test_pulloff_force():
    sigma_eq = brentq(lambda s: s * (C_EQ**2 * s - 1.0) ** 2 - C_EQ, 1.0 / C_EQ**2, 10.0)
    s = np.linspace(0.0, sigma_eq, 801)
    t = _dimensionless_jkr_tension(s)
    k = int(np.argmax(t))
    fine = np.linspace(s[k - 1], s[k + 1], 801)
    t_max = _dimensionless_jkr_tension(fine).max()   # grid error ~ (ds)^2 t'' ~ 1e-10
    assert t_max > 8.0            # interior maximum beyond the jump value at touch
    for r1, r2 in PAIRS:
        r_eff = forces.effective_radius(r1, r2)
        p2 = collision.pulloff_force(r1, r2, "jkr", MAT)
        assert p2 / (np.pi * GAMMA * r_eff) == pytest.approx(t_max, rel=1e-8)
        # set III: the vdW force is constant (clamped at D_min) along the contact branch, so
        # it adds its D_min value to the same maximum (optimiser tolerance ~1e-12).
        p3 = collision.pulloff_force(r1, r2, "jkr+vdw", MAT)
        vdw = -forces.hamaker_force(MAT.d_min_m, r1, r2, MAT)
        assert p3 == pytest.approx(p2 + vdw, rel=1e-10)
        assert collision.pulloff_force(r1, r2, "none", MAT) == 0.0


def test_pulloff_vdw_only_branch():
    # with gamma = 0 in the JKR law but A_H kept, only the clamp plateau remains: the
    # pull-off is the D_min value of the Hamaker force (one-sided limit h -> 0+)
    mat = MAT.replace(surface_energy_j_m2=0.0)
    r1, r2 = 2e-6, 7e-6
    p = collision.pulloff_force(r1, r2, "jkr+vdw", mat)
    assert p == pytest.approx(-forces.hamaker_force(0.0, r1, r2, mat), rel=1e-12)


def test_snap_in_energy_from_the_universal_jkr_curve():
    """Set II: W = -int F dxi from touch to rest = pi gamma a0^2 int_0^sigma_eq t(sigma) dsigma,
    with the dimensionless tension t of numpy.roots above (F = -pi gamma R_eff t,
    xi = sigma a0^2 / R_eff).  a0^2 goes as Y^(-2/3), so softening Y by 200 (quick, sample
    h) multiplies W by 200^(2/3) = 34.2.  Set III gains the van der Waals work on top;
    set I snaps in with nothing."""
    sigma_eq = brentq(lambda s: s * (C_EQ**2 * s - 1.0) ** 2 - C_EQ, 1.0 / C_EQ**2, 10.0,
                      xtol=1e-15)
    integral = quad(lambda s: float(_dimensionless_jkr_tension(s)[0]), 0.0, sigma_eq,
                    epsabs=0.0, epsrel=1e-11, limit=200)[0]
    soft = MAT.replace(youngs_pa=MAT.youngs_pa / 200)
    for r1, r2 in PAIRS:
        a0 = forces.jkr_touch_radius(forces.effective_radius(r1, r2), MAT)
        w = collision.snap_in_energy(r1, r2, "jkr", MAT)
        assert w == pytest.approx(np.pi * GAMMA * a0 ** 2 * integral, rel=1e-8)    # quad tol
        assert collision.snap_in_energy(r1, r2, "jkr", soft) == pytest.approx(200 ** (2 / 3) * w, rel=1e-8)
        assert collision.snap_in_energy(r1, r2, "jkr+vdw", MAT) > w
        assert collision.snap_in_energy(r1, r2, "none", MAT) == 0.0


# ---------------------------------------------------------------------------
# bad parameters
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("e", [0.0, -0.1, 1.0 + 1e-12, 2.0, np.nan])
def test_bad_restitution(e):
    with pytest.raises(ParameterError, match=r"\be="):
        collision.damping_time_from_restitution(e)


# ---------------------------------------------------------------------------
# the damping bound on the time step
# ---------------------------------------------------------------------------
def test_damping_step_ratio_flags_the_soft_bench_bed():
    """The explicit-damping diagnostic, by hand for the tangential term: at the sample a
    bench bed's settings (Y 1e-4, 1.05 um fines) six adhesive contacts pass the stability
    limit c dt/m = 2 (that bed loses atoms when adhesion is switched on); at the quick
    preset's settings for sample i it is below 0.05."""
    from analysis.model import collision
    soft = GLASS.replace(youngs_pa=6.3e6)
    r = 1.0511527e-6 / 2
    out = collision.damping_step_ratio(r, 2.3771e-08, 2.6084e-09, soft)
    xi, m = out["overlap_m"], forces.sphere_mass(r, soft)
    c_t = 2.3771e-08 * soft.youngs_pa / (1 - soft.poisson ** 2) * np.sqrt(r / 2 * xi)
    assert out["tangential"] == pytest.approx(6 * c_t * 2.6084e-09 / (2 / 7 * m), rel=1e-12)
    assert out["tangential"] > 2.0
    quick = GLASS.replace(youngs_pa=63e9 * 0.005)
    assert collision.damping_step_ratio(25.27e-6 / 2, 4.97e-09, 1.311e-08, quick)["tangential"] < 0.05


def test_damping_limited_dt_is_the_step_at_the_limit():
    """The damping bound on dt (analysis.model.collision.damping_limited_dt): at the bound, the
    larger of the two ratios for 12 adhered neighbours equals the limit 1 (half of Verlet's
    c dt/m = 2), since the ratio is linear in dt.  At the quick preset's sample a settings
    (Y 0.05, 1.05 um fines, A_n 1.98 ns) it binds at 0.105 ns, 2.06x below the 0.217 ns of
    Eq. 13; for sample i (Y 0.005, 25.3 um fines, A_n 4.97 ns) it is 0.325 us, 25x above
    the 13.1 ns used, so the committed quick runs did not need it."""
    from analysis.model import collision
    mat_a = GLASS.replace(youngs_pa=63e9 * 0.05)
    r_a, tau_a = 1.0500539e-6 / 2, 1.9790707e-09
    dt = collision.damping_limited_dt(r_a, tau_a, mat_a)
    at = collision.damping_step_ratio(r_a, tau_a, dt, mat_a, n_contacts=12)
    assert max(at["normal"], at["tangential"]) == pytest.approx(1.0, rel=1e-12)
    assert collision.damping_limited_dt(r_a, tau_a, mat_a, limit=0.5) == pytest.approx(dt / 2, rel=1e-12)
    assert 2.169e-10 / dt == pytest.approx(2.06, abs=0.02)
    mat_i = GLASS.replace(youngs_pa=63e9 * 0.005)
    assert collision.damping_limited_dt(25.27e-6 / 2, 4.9712e-09, mat_i) / 1.311e-08 > 20.0


def test_static_contact_follows_the_aspects_not_the_alias():
    """Equilibrium and pull-off of a resting pair under each contact adhesion, against the
    closed forms (E* = Y/(2(1-nu^2)), a0^3 = 4 pi gamma R^2/E*):
    DMT: Hertz carries 4 pi gamma R, xi_eq = (3 pi gamma sqrt(R)/E*)^(2/3), pull-off 4 pi gamma R;
    classic JKR: F = 0 at alpha^(3/2) = 3/2, xi = (alpha^2 - sqrt(alpha)) a0^2/R; pull-off
    3 pi gamma R held into tension, (8/3) pi gamma R (the force at touch) without the
    hysteresis.  The aspects spelt out equal their alias (set III = jkr-paper + hamaker)."""
    from analysis.model.collision import Aspects

    r1, r2 = PAIRS[0]
    r = r1 * r2 / (r1 + r2)
    e_star = MAT.youngs_pa / (2 * (1 - MAT.poisson ** 2))
    a0 = (4 * np.pi * GAMMA * r ** 2 / e_star) ** (1 / 3)
    dmt = Aspects("none", adhesion="dmt")
    assert collision.equilibrium_overlap(r1, r2, dmt, MAT) == pytest.approx(
        (3 * np.pi * GAMMA * np.sqrt(r) / e_star) ** (2 / 3), rel=1e-9)
    assert collision.pulloff_force(r1, r2, dmt, MAT) == pytest.approx(4 * np.pi * GAMMA * r, rel=1e-9)
    alpha = 1.5 ** (2 / 3)
    classic = Aspects("none", adhesion="jkr")
    assert collision.equilibrium_overlap(r1, r2, classic, MAT) == pytest.approx(
        (alpha ** 2 - np.sqrt(alpha)) * a0 ** 2 / r, rel=1e-9)
    assert collision.pulloff_force(r1, r2, classic, MAT) == pytest.approx(3 * np.pi * GAMMA * r, rel=1e-6)
    unheld = Aspects("none", adhesion="jkr", jkr_hysteresis="off")
    assert collision.pulloff_force(r1, r2, unheld, MAT) == pytest.approx(8 / 3 * np.pi * GAMMA * r, rel=1e-6)
    spelt = Aspects("none", adhesion="jkr-paper", noncontact="hamaker")
    for f in (collision.equilibrium_overlap, collision.pulloff_force, collision.snap_in_energy):
        assert f(r1, r2, spelt, MAT) == f(r1, r2, "jkr+vdw", MAT)
    assert collision.snap_in_energy(r1, r2, Aspects("jkr+vdw", adhesion="none", noncontact="none"),
                                    MAT) == 0.0
