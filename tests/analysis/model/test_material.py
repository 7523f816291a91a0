"""The material (analysis.model.material): bad values are refused, and softening keeps the
contact physics: collisions at Y' = S Y with the adhesion scaled (scaled_material) against
the same collisions at the real Y.

Hertz + Eq. 2 + JKR are self-similar under Y -> S Y, gamma -> S^(2/5) gamma, A_n -> S^(-2/5)
A_n (the preset's A_n, re-derived for e = 0.9 at the reference impact, is exactly that):
overlaps and times scale as S^(-2/5), forces as S^(2/5), energies, velocities and spins not
at all.  So e(v), the sticking velocity and the outgoing spin must not depend on S. With the
adhesion kept ("none") they do: a softened contact holds S^(-2/3) times the energy.
"""
import math

import pytest

from analysis.model import collision
from analysis.model.material import GLASS, scaled_material
from powderpack.lammps_input import LawSettings
from powderpack.two_body import oblique_collision

pytestmark = pytest.mark.usefixtures("plugin")

UM = 1e-6
SCALES = (0.05, 0.005, 0.001)


def _law(mat, model):
    """The preset's law at this material: A_n for e = 0.9 at 1 m/s, two 10 um spheres."""
    a_n = float(collision.damping_time_from_restitution(
        collision.DEFAULT_RESTITUTION, collision.REFERENCE_DIAMETER_M / 2,
        collision.REFERENCE_VELOCITY_M_S, mat, "allow"))
    return LawSettings(model=model, damping_time_s=a_n)


def _collide(d_m, v, vt, scale, rule, model, dt_fraction=50.0):
    mat = scaled_material(GLASS, scale, rule)
    return oblique_collision(d_m, v, vt, mat, _law(mat, model), dt_fraction=dt_fraction)


def test_material_rejects_bad_values():
    """Poisson's ratio outside (0, 0.5) and D_min above D_max are refused, naming the
    parameter with the value given (2e-6 m against D_max = 1e-6 m)."""
    from analysis.errors import ParameterError
    for field, value, pattern in [("poisson", 0.5, r"\bpoisson=0\.5(?![\d.])"),
                                  ("poisson", -0.1, r"\bpoisson=-0\.1(?![\d.])"),
                                  ("d_min_m", 2e-6, r"\bd_min_m=2e-06\b")]:
        with pytest.raises(ParameterError, match=pattern):
            GLASS.replace(**{field: value})


def test_scaled_material_follows_the_rule():
    """energy: gamma and A_H x S^(2/5); similar: gamma x S^(2/5), D_min x S^(-2/5) and A_H
    from Eq. 10 (A_H = 24 pi D_min^2 gamma holds before and after); D_max always kept."""
    s = 0.005
    e = scaled_material(GLASS, s, "energy")
    assert e.youngs_pa == pytest.approx(s * GLASS.youngs_pa, rel=1e-15)
    assert e.surface_energy_j_m2 == pytest.approx(GLASS.surface_energy_j_m2 * s ** 0.4, rel=1e-15)
    assert e.hamaker_j == pytest.approx(GLASS.hamaker_j * s ** 0.4, rel=1e-15)
    assert (e.d_min_m, e.d_max_m) == (GLASS.d_min_m, GLASS.d_max_m)
    sim = scaled_material(GLASS, s, "similar")
    eq10 = lambda m: 24 * math.pi * m.d_min_m ** 2 * m.surface_energy_j_m2    # noqa: E731
    assert sim.hamaker_j / eq10(sim) == pytest.approx(GLASS.hamaker_j / eq10(GLASS), rel=1e-12)
    assert sim.d_min_m == pytest.approx(GLASS.d_min_m * s ** -0.4, rel=1e-15)
    assert sim.d_max_m == GLASS.d_max_m
    assert scaled_material(GLASS, s, "none") == GLASS.replace(youngs_pa=s * GLASS.youngs_pa)
    assert scaled_material(GLASS, 1.0, "energy") is GLASS
    with pytest.raises(ValueError, match="adhesion_scaling"):
        scaled_material(GLASS, s, "force")
    with pytest.raises(ValueError, match="stiffness_scale"):
        scaled_material(GLASS, -1.0, "energy")


@pytest.mark.lammps
@pytest.mark.parametrize("d_um", [2.0, 20.0, 52.0])
def test_jkr_head_on_restitution_is_independent_of_the_scale(d_um):
    """Set II, head-on, v = 0.01-1 m/s: with 'energy' e(v) at S = 0.05, 0.005, 0.001 equals
    e(v) at the real Y to round-off (1e-6; measured 1e-11): the collision is self-similar
    and so is its integration, since dt = T_col/50 of Eq. 13 and the first touch 0.3 of a
    step into the run scale like every other time. Sticking where it sticks."""
    for v in (0.01, 0.05, 0.3, 1.0):
        ref = _collide(d_um * UM, v, 0.0, 1.0, "energy", "jkr")
        for s in SCALES:
            got = _collide(d_um * UM, v, 0.0, s, "energy", "jkr")
            assert got.stuck == ref.stuck, (d_um, v, s)
            assert got.e_normal == pytest.approx(ref.e_normal, abs=1e-6), (d_um, v, s)


@pytest.mark.lammps
def test_jkr_oblique_restitution_and_spin_are_independent_of_the_scale():
    """Set II, oblique (sliding speed half the approach speed: friction and rolling on),
    d = 20 and 52 um: e_n, e_t and the outgoing spin at S = 0.001-0.05 within 5e-3 of the
    real Y (measured: 1.2e-3, 3.7e-3, 3.4e-3). Not to round-off as head-on: the pair turns by an angle ~ v_t T_col / d during the contact, and
    T_col grows as S^(-2/5) while d stays, a geometric effect of order xi/R (up to 1e-2 at
    S = 0.001) that the self-similarity of the contact law does not cover."""
    for d_um, v in ((20.0, 0.3), (52.0, 0.05), (52.0, 0.3)):
        ref = _collide(d_um * UM, v, 0.5 * v, 1.0, "energy", "jkr")
        assert not ref.stuck
        for s in SCALES:
            got = _collide(d_um * UM, v, 0.5 * v, s, "energy", "jkr")
            assert not got.stuck
            assert got.e_normal == pytest.approx(ref.e_normal, abs=5e-3), (d_um, v, s)
            assert got.e_tangential == pytest.approx(ref.e_tangential, abs=5e-3), (d_um, v, s)
            assert got.spin_rad_s == pytest.approx(ref.spin_rad_s, rel=5e-3), (d_um, v, s)


def _sticking_velocity(d_m, scale, rule, model, dt_fraction=50.0, lo=0.005, hi=1.0, rel=2e-3):
    """The largest head-on speed at which the pair stays together, by bisection in log v."""
    if not _collide(d_m, lo, 0.0, scale, rule, model, dt_fraction).stuck:
        return lo
    while hi / lo > 1 + rel:
        mid = math.sqrt(lo * hi)
        if _collide(d_m, mid, 0.0, scale, rule, model, dt_fraction).stuck:
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


@pytest.mark.lammps
def test_jkr_sticking_velocity_is_independent_of_the_scale_and_drifts_without_scaling():
    """Set II, d = 20 um: the sticking velocity at S = 0.001 with 'energy' equals the real
    Y's within 1 % (bisection to 0.2 %); with the adhesion kept it rises about S^(-1/3)
    (10x at S = 0.001): at least 5x."""
    ref = _sticking_velocity(20 * UM, 1.0, "energy", "jkr")
    assert 0.01 < ref < 0.1
    assert _sticking_velocity(20 * UM, 0.001, "energy", "jkr") == pytest.approx(ref, rel=1e-2)
    assert _sticking_velocity(20 * UM, 0.001, "none", "jkr", hi=10.0) > 5 * ref


@pytest.mark.lammps
@pytest.mark.slow
def test_jkr_vdw_restitution_with_the_similar_rule():
    """Set III, head-on, from beyond D_max back to beyond it: with 'similar' e(v) at S =
    0.05-0.001 lies within 0.005 of the real Y's (measured 0.0026), with 'none' the pair sticks where it
    bounces at Y. dt = T_col/2000 here, not the study's /50: at /50 the force jump at touch
    makes e near the sticking velocity scatter by about 0.07 with the step's phase
    (measured at d = 20 um, v = 0.05 m/s: 0.39 at /50, 0.322-0.326 at /500-/2000). The 0.005
    is that scatter at /2000 (0.003) plus the Hamaker tail between S^(2/5) D_max and D_max
    that the scaled law does not scale (a fraction D_min S^(-2/5)/D_max < 0.3 % of the
    well). 'energy', which scales the Hamaker work across the gap by S^(2/5) as well,
    misses by up to 0.032 here (docs/model.md)."""
    for d_um, v in ((20.0, 0.05), (20.0, 0.1), (52.0, 0.02), (52.0, 0.05)):
        ref = _collide(d_um * UM, v, 0.0, 1.0, "similar", "jkr+vdw", dt_fraction=2000)
        assert not ref.stuck
        for s in SCALES:
            got = _collide(d_um * UM, v, 0.0, s, "similar", "jkr+vdw", dt_fraction=2000)
            assert not got.stuck
            assert got.e_normal == pytest.approx(ref.e_normal, abs=0.005), (d_um, v, s)
        assert _collide(d_um * UM, v, 0.0, 0.005, "none", "jkr+vdw", dt_fraction=2000).stuck


@pytest.mark.lammps
@pytest.mark.slow
def test_similar_rule_at_release_speeds():
    """Set III at the impact speeds of a column released at U0 = 1-3 m/s (docs/protocol.md,
    "Release speed"): with 'similar' e at S = 0.05-0.001 lies within 5e-4 of the real Y's
    (measured 5e-5 at d = 14 and 52 um, 1 and 3 m/s). Far above the sticking speed the
    step-phase scatter of the sticking regime (0.003 at /2000) is absent; 5e-4 is ten times
    the measured spread, so softening at speed is as good as from rest."""
    for d_um, v in ((14.0, 1.0), (52.0, 1.0), (14.0, 3.0)):
        ref = _collide(d_um * UM, v, 0.0, 1.0, "similar", "jkr+vdw", dt_fraction=2000)
        for s in SCALES:
            got = _collide(d_um * UM, v, 0.0, s, "similar", "jkr+vdw", dt_fraction=2000)
            assert got.e_normal == pytest.approx(ref.e_normal, abs=5e-4), (d_um, v, s)
