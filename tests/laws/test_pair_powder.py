"""The C++ law inside LAMMPS (pair_style powder) against the NumPy model and closed-form
physics, and the speed settings of a deposition against the plain ones."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest

from analysis.model import collision
from analysis.model import forces as F
from analysis.model.material import GLASS
from analysis.model.parameters import MODELS
from powderpack.engine import new_lammps
from powderpack.lammps_input import (HEADER, LawSettings, neighbor_commands, neighbor_skin_m,
                                     pair_style_command, size_collections)
from powderpack import two_body as tb
from powderpack.two_body import eq13_time_step
from tests.helpers.laws import PAIRS, UM

pytestmark = pytest.mark.usefixtures("plugin")

A_N = float(collision.default_damping_time(GLASS))


# ---------------------------------------------------------------------- statics ----

@pytest.mark.lammps
@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("d1,d2", PAIRS)
def test_lammps_force_curve_equals_numpy(model, d1, d2):
    """Two independent implementations of Eqs. 2-10 agree to round-off: relative 1e-9,
    over 400+ separations spanning the D_max cut-off and the D_min clamp."""
    h = tb.force_grid(d1, d2, GLASS)
    assert len(h) >= 400
    assert h.max() > GLASS.d_max_m and (h < GLASS.d_min_m).any() and (h < 0).any()
    h_real, fn_lmp = tb.lammps_normal_force_curve(d1, d2, h, GLASS, LawSettings(model=model))
    fn_np = F.normal_force(h_real, d1 / 2, d2 / 2, model, GLASS)
    np.testing.assert_allclose(fn_lmp, fn_np, rtol=1e-9, atol=0)
    if model == "jkr+vdw":
        beyond = h_real > GLASS.d_max_m
        assert np.all(fn_lmp[beyond] == 0) and np.all(fn_lmp[~beyond] != 0)


@pytest.mark.lammps
def test_vdw_contact_off_pulloff_is_the_larger_of_jkr_and_the_clamp():
    """With the Hamaker force across a gap only, pulling an adhered pair apart meets two
    separate maxima: JKR's on the contact branch (set II's pull-off) and the Hamaker
    force at D_min just outside touch; LAMMPS's largest tension is the larger, within 1 %."""
    law = LawSettings(model="jkr+vdw", vdw_contact="off")
    for d1, d2 in PAIRS:
        eq = float(collision.equilibrium_overlap(d1 / 2, d2 / 2, "jkr", GLASS))
        path = np.concatenate([-np.linspace(eq, 0, 3000, endpoint=False),
                               -np.geomspace(eq / 3000, 1e-16, 200),
                               np.geomspace(1e-14, 1.2 * GLASS.d_max_m, 400)])
        _, fn = tb.lammps_normal_force_curve(d1, d2, path, GLASS, law)
        jkr = float(collision.pulloff_force(d1 / 2, d2 / 2, "jkr", GLASS))
        clamp = -float(F.hamaker_force(GLASS.d_min_m, d1 / 2, d2 / 2, GLASS))
        assert -fn.min() == pytest.approx(max(jkr, clamp), rel=1e-2), (d1, d2)


def _two_atoms(d1, d2, x2, half, diameters):
    """LAMMPS input: SI units, two spheres on the x axis (particle 1 at the origin)."""
    return f"""
units si
atom_style sphere
atom_modify map array sort 0 0
boundary f f f
region box block {-half} {half} {-half} {half} {-half} {half}
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {x2:.17g} 0 0 units box
{diameters}
set type 1 density 2500
"""


@pytest.mark.lammps
def test_hertz_equals_native_lammps_granular():
    """Model none with A_n = 0 is the Hertz force, which LAMMPS's own GRANULAR package
    (pair_style granular, hertz/material) computes independently: equal to 1e-12."""
    d1, d2 = 4 * UM, 10 * UM
    overlaps = np.geomspace(1e-11, 1e-2 * (d1 * d2 / 4 / (d1 / 2 + d2 / 2)), 25)
    h_real, ours = tb.lammps_normal_force_curve(d1, d2, -overlaps, GLASS, LawSettings(model="none"))
    lmp = new_lammps()
    half = 4 * (d1 + d2)
    lmp.commands_string(_two_atoms(d1, d2, (d1 + d2) / 2, half,
                                   f"set atom 1 diameter {d1:.17g}\nset atom 2 diameter {d2:.17g}") + f"""
pair_style granular
pair_coeff * * hertz/material {GLASS.youngs_pa:.17g} 0.0 {GLASS.poisson:.17g} tangential linear_nohistory 0.0 0.0 damping viscoelastic
comm_modify vel yes
neighbor {0.1 * d1} bin
run 0
""")
    native = []
    for ov in overlaps:
        x2 = (d1 + d2) / 2 - ov
        lmp.command(f"set atom 2 x {x2:.17g}")
        lmp.command("run 0 post no")
        f = lmp.numpy.extract_atom("f")
        ids = lmp.numpy.extract_atom("id")
        native.append(-f[list(ids).index(1), 0])
    lmp.close()
    np.testing.assert_allclose(ours, native, rtol=1e-12)
    # and both are (4/3) E* sqrt(R xi) xi, E* = Y / (2 (1 - nu^2))
    r_eff = d1 * d2 / 4 / (d1 / 2 + d2 / 2)
    e_star = GLASS.youngs_pa / (2 * (1 - GLASS.poisson ** 2))
    xi = -h_real    # the overlaps realised by the placement
    np.testing.assert_allclose(ours, 4 / 3 * e_star * np.sqrt(r_eff * xi) * xi, rtol=1e-12)


@pytest.mark.lammps
def test_pulloff_force_quasistatic():
    """Pulling an adhered pair apart in small displacement steps from equilibrium: the
    largest tension LAMMPS meets equals the NumPy model's pull-off force within 1 %."""
    for model in ("jkr", "jkr+vdw"):
        for d1, d2 in PAIRS:
            eq = float(collision.equilibrium_overlap(d1 / 2, d2 / 2, model, GLASS))
            path = np.concatenate([-np.linspace(eq, 0, 3000, endpoint=False),
                                   -np.geomspace(eq / 3000, 1e-16, 200),
                                   np.geomspace(1e-14, 1.2 * GLASS.d_max_m, 400)])
            _, fn = tb.lammps_normal_force_curve(d1, d2, path, GLASS, LawSettings(model=model))
            expected = float(collision.pulloff_force(d1 / 2, d2 / 2, model, GLASS))
            assert -fn.min() == pytest.approx(expected, rel=1e-2), (model, d1, d2)


# --------------------------------------------------------------------- dynamics ----

@pytest.mark.lammps
def test_restitution_at_reference_velocity():
    """A_n derived from e = 0.9 (two 10 um spheres at 1 m/s): LAMMPS measures e within 1 %
    at the Eq. 13 step."""
    law = LawSettings(model="none", damping_time_s=A_N)
    res = tb.head_on_collision(10 * UM, 1.0, GLASS, law)
    assert res.e_measured == pytest.approx(collision.DEFAULT_RESTITUTION, rel=1e-2)


@pytest.mark.lammps
def test_elastic_collision_conserves_kinetic_energy():
    """A_n = 0, no attraction: Hertz is conservative, so KE after = KE before to 1e-6
    (velocity Verlet at T_col/400; its energy error scales as dt^2)."""
    law = LawSettings(model="none", damping_time_s=0.0)
    for d1, d2 in PAIRS:
        dt = tb.pair_collision_time(d1, d2, GLASS, 1.0) / 400
        res = tb.head_on_collision(d1, 1.0, GLASS, law, dt_s=dt, d2_m=d2)
        assert abs(res.ke_ratio - 1.0) < 1e-6


@pytest.mark.lammps
@pytest.mark.parametrize("d1,d2", PAIRS)
def test_capture_comes_to_rest_at_deposition_step(d1, d2):
    """Released at rest 20 nm apart, the pair is pulled into contact and comes to rest at
    the deposition time step (Eq. 13 of the smaller particle, which passes this check);
    halving the step changes the final overlap by < 1 %, and the final overlap is the
    static equilibrium of the NumPy model (< 1 %)."""
    law = LawSettings(model="jkr+vdw", damping_time_s=A_N)
    dt = tb.eq13_time_step(min(d1, d2), GLASS)
    a = tb.capture(d1, d2, dt, GLASS, law)
    b = tb.capture(d1, d2, dt / 2, GLASS, law)
    assert a.at_rest and b.at_rest
    assert a.final_ke_j < 1e-3 * a.peak_ke_j
    assert abs(a.final_overlap_m - b.final_overlap_m) < 0.01 * b.final_overlap_m
    eq = float(collision.equilibrium_overlap(d1 / 2, d2 / 2, "jkr+vdw", GLASS))
    assert a.final_overlap_m == pytest.approx(eq, rel=1e-2)


@pytest.mark.lammps
def test_capture_in_a_shallow_well_comes_to_rest():
    """Weak adhesion on a soft contact (gamma = 0.00315 J/m^2 with A_H from Eq. 10, Y/200,
    the smallest particle of sample i, 25.3 um, A_n for e = 0.9) rings down with a
    kinetic-energy decay time of about 50 us: within capture's time limit it comes to
    rest at the deposition step, and the final overlap is the NumPy static equilibrium
    (< 1 %)."""
    from analysis.model.material import load_material, scaled_material
    from analysis.paths import DATA_DIR

    mat = scaled_material(load_material(DATA_DIR / "materials" / "glass_gamma0.0032.csv"), 0.005, "none")
    d = 25.27e-6
    a_n = float(collision.damping_time_from_restitution(
        0.9, collision.REFERENCE_DIAMETER_M / 2, collision.REFERENCE_VELOCITY_M_S, mat, "allow"))
    law = LawSettings(model="jkr+vdw", damping_time_s=a_n)
    res = tb.capture(d, d, tb.eq13_time_step(d, mat), mat, law)
    assert res.at_rest and res.final_ke_j < 1e-3 * res.peak_ke_j
    eq = float(collision.equilibrium_overlap(d / 2, d / 2, "jkr+vdw", mat))
    assert res.final_overlap_m == pytest.approx(eq, rel=1e-2)


def _pressed_pair(d, overlap_m, law, dt):
    """LAMMPS with two spheres of diameter d overlapping by overlap_m on the x axis, the
    plugin's law, and group `mover` = atom 2 (nothing integrates yet)."""
    lmp = new_lammps()
    lmp.commands_string(_two_atoms(d, d, d - overlap_m, 4 * d, f"set type 1 diameter {d:.17g}") + f"""
{pair_style_command(GLASS, law)}
pair_coeff * *
comm_modify vel yes
neighbor {0.1 * d} bin
neigh_modify every 1 delay 0 check yes
group mover id 2
timestep {dt:.17g}
""")
    return lmp


def _stick_slip(ratio: float, chunks: int, chunk_steps: int, form: str = "displacement"):
    """Particle 2 pressed on a fixed particle 1 by F_N along -x and pulled along +y by
    F_T = ratio * mu * F_N (no rotation: nve, not nve/sphere).  Returns (y(t), v_y(t), t)."""
    d = 10 * UM
    law = LawSettings(model="none", damping_time_s=A_N, tangential_form=form)
    fn_load, dt = 1e-7, tb.eq13_time_step(d, GLASS)
    r_eff = d / 4
    overlap0 = (fn_load / float(F.hertz_coefficient(r_eff, GLASS))) ** (2 / 3)
    ft_load = ratio * GLASS.friction * fn_load
    lmp = _pressed_pair(d, overlap0, law, dt)
    lmp.commands_string(f"""
fix integrate mover nve
fix load mover addforce {-fn_load:.17g} {ft_load:.17g} 0.0
""")
    ys, vs, ts, zs, losses = [], [], [], [], []
    for k in range(chunks):
        lmp.command(f"run {chunk_steps} pre no post no" if k else f"run {chunk_steps}")
        zs.append(float(lmp.extract_fix("POWDER_HISTORY", 0, 0)) / 2)    # both atoms hold it
        losses.append(float(lmp.extract_fix("POWDER_HISTORY", 0, 1, 2)))
        ids = list(lmp.numpy.extract_atom("id"))
        i2 = ids.index(2)
        ys.append(float(lmp.numpy.extract_atom("x")[i2, 1]))
        vs.append(float(lmp.numpy.extract_atom("v")[i2, 1]))
        ts.append((k + 1) * chunk_steps * dt)
    mass = float(F.sphere_mass(d / 2, GLASS))
    lmp.close()
    _stick_slip.slide_loss = np.array(losses)    # fix POWDER_HISTORY [3], J
    return np.array(ys), np.array(vs), np.array(ts), np.array(zs), mass, ft_load, fn_load, overlap0


@pytest.mark.lammps
@pytest.mark.parametrize("form", ["displacement", "incremental"])
def test_contact_sticks_below_coulomb_limit(form):
    """F_T = 0.8 mu F_N: after the loading transient (which may slip a little) the contact
    sticks: the particle stops (|v| < 1e-5 m/s, a decaying oscillation of < 1e-13 m;
    no drift over the last 5 us) and the spring
    carries the load, |zeta| = F_T / k_t with k_t = 4G/(2-nu) sqrt(R xi) (Eq. 5), 2 %
    (incremental form: the history is the force itself, |F_s| = F_T)."""
    y, v, t, z, mass, ft, fn, ov = _stick_slip(0.8, chunks=40, chunk_steps=800, form=form)
    assert np.abs(v[-8:]).max() < 1e-5
    assert abs(y[-1] - y[-8]) < 5e-3 * abs(y[-1])    # sliding would move ~um
    kt = float(F.tangential_stiffness(ov, 10 * UM / 4, GLASS)) if form == "displacement" else 1.0
    assert z[-1] == pytest.approx(ft / kt, rel=2e-2)


@pytest.mark.lammps
@pytest.mark.parametrize("form", ["displacement", "incremental"])
def test_contact_slides_at_coulomb_limit(form):
    """F_T = 1.2 mu F_N: the contact slides; the particle accelerates at
    (F_T - mu F_N) / m (within 2 %): friction is capped at mu |F_n| and the spring is
    truncated to the Coulomb force, |zeta| = mu F_N / k_t."""
    y, v, t, z, mass, ft, fn, ov = _stick_slip(1.2, chunks=40, chunk_steps=50, form=form)
    accel = np.polyfit(t[10:], v[10:], 1)[0]
    assert accel == pytest.approx((ft - GLASS.friction * fn) / mass, rel=2e-2)
    kt = float(F.tangential_stiffness(ov, 10 * UM / 4, GLASS))
    z_kt = 1.0 if form == "displacement" else kt    # incremental: |F_s| = mu F_N
    assert z[-1] == pytest.approx(GLASS.friction * fn / kt * z_kt, rel=2e-2)
    assert y[-1] > 10 * ft / kt
    # each truncation removes k_t zeta . v_t dt = mu F_N v_t dt from the spring: the
    # plugin's sliding loss is the Coulomb work mu F_N times the distance slid (2 %)
    loss = _stick_slip.slide_loss
    assert loss[-1] - loss[10] == pytest.approx(GLASS.friction * fn * (y[-1] - y[10]), rel=2e-2)


# ------------------------------------- the Mindlin spring's energy from nowhere ----

_CYCLE = dict(d=10 * UM, xi0=10e-9, xi1=30e-9, dt=1e-10, steps=2000)


def _driven_cycle(form):
    """Two 10 um spheres (model none, no damping), one held, the other driven round a
    closed cycle with fix move: shear to zeta at xi0, load to xi1, shear back by zeta,
    unload to xi0. Returns per leg (overlap, |history|, ledger [gained, held, slid]),
    with zeta = 0.3 mu F_n(xi0) / k_t(xi0) (no sliding)."""
    c = _CYCLE
    d, r_eff, steps, dt = c["d"], c["d"] / 4, c["steps"], c["dt"]
    law = LawSettings(model="none", damping_time_s=0.0, tangential_form=form)
    fn0 = float(F.hertz_coefficient(r_eff, GLASS)) * c["xi0"]**1.5
    zeta = 0.3 * GLASS.friction * fn0 / float(F.tangential_stiffness(c["xi0"], r_eff, GLASS))
    v_shear, v_load = zeta / (steps * dt), (c["xi1"] - c["xi0"]) / (steps * dt)
    lmp = _pressed_pair(d, c["xi0"], law, dt)

    def leg(vx, vy):
        lmp.command(f"fix drive mover move linear {vx:.17g} {vy:.17g} 0.0")
        lmp.command(f"run {steps}")
        lmp.command("unfix drive")
        x = lmp.numpy.extract_atom("x")
        overlap = d - float(np.linalg.norm(x[1] - x[0]))
        hist = float(lmp.extract_fix("POWDER_HISTORY", 0, 0)) / 2    # both atoms hold it
        return overlap, hist, [float(lmp.extract_fix("POWDER_HISTORY", 0, 1, k)) for k in range(3)]

    legs = [leg(0.0, v_shear), leg(-v_load, 0.0), leg(0.0, -v_shear), leg(v_load, 0.0)]
    lmp.close()
    return zeta, r_eff, legs


@pytest.mark.lammps
def test_mindlin_displacement_form_gains_energy_over_a_closed_cycle():
    """Eq. 5 with k_t ~ sqrt(xi) and a stored displacement zeta is not conservative. Round
    the driven cycle (_driven_cycle) the springs gain |zeta|^2 K sqrt(R_eff) (sqrt(xi1) -
    sqrt(xi0)) / 2 on loading (K = 4G/(2-nu)) and lose nothing on unloading (zeta = 0
    then): the plugin's accumulator (fix POWDER_HISTORY vector) gives that closed form to
    1e-3 (the tilt of the contact normal while shearing, zeta/d ~ 1e-5, changes xi to
    second order), and the NumPy twin on the recorded (xi, zeta) gives the same. Nothing
    slides, and the springs hold ~0 at the end."""
    zeta, r_eff, legs = _driven_cycle("displacement")
    (xi_a, zeta_a, e_a), (xi_b, _, e_b), (_, zeta_c, _), (xi_d, _, e_d) = legs
    xi0, xi1 = _CYCLE["xi0"], _CYCLE["xi1"]
    assert zeta_a == pytest.approx(zeta, rel=1e-6) and zeta_c < 1e-2 * zeta
    assert xi_b == pytest.approx(xi1, rel=1e-3) and xi_d == pytest.approx(xi0, rel=1e-3)
    k_coef = 4 * GLASS.shear_modulus_pa / (2 - GLASS.poisson)
    closed_form = 0.5 * zeta**2 * k_coef * math.sqrt(r_eff) * (math.sqrt(xi1) - math.sqrt(xi0))
    twin = float(F.spring_stiffening_energy(xi_b, xi_a, zeta_a, r_eff, GLASS))
    assert abs(e_a[0]) < 1e-3 * closed_form
    assert e_b[0] - e_a[0] == pytest.approx(closed_form, rel=1e-3)
    assert e_b[0] - e_a[0] == pytest.approx(twin, rel=1e-3)
    assert e_d[0] == pytest.approx(closed_form, rel=1e-3)
    # nothing slid, so the springs' net work on the particles (gained - held - slid) is
    # the gain itself: a conservative spring, starting and ending unloaded, would give 0
    assert e_d[2] == 0.0 and e_d[1] < 1e-3 * closed_form


@pytest.mark.lammps
def test_incremental_form_gains_nothing_over_the_same_cycle():
    """The incremental form (history = elastic force F_s, F_s += -k_t v_t dt, scaled by
    k_t(xi)/k_t(xi_before) on unloading) round the same cycle: F_s = k0 zeta after the
    shear; loading at fixed F_s changes its energy |F_s|^2/(2k) by |F_s|^2 (1/k1 -
    1/k0)/2 < 0; shearing back at k1 leaves (k1 - k0) zeta; unloading scales it by k0/k1,
    its energy by the same ratio. Each ledger entry matches to 1e-3, and the total is
    negative: in this form a stiffness change never adds energy."""
    zeta, r_eff, legs = _driven_cycle("incremental")
    (_, f_a, e_a), (_, f_b, e_b), (_, f_c, e_c), (_, f_d, e_d) = legs
    k0, k1 = (float(F.tangential_stiffness(x, r_eff, GLASS)) for x in (_CYCLE["xi0"], _CYCLE["xi1"]))
    assert f_a == pytest.approx(k0 * zeta, rel=1e-5)    # xi dips by ~zeta^2/d while shearing
    assert f_b == pytest.approx(f_a, rel=1e-2)    # the normal's tilt shears it a little
    assert f_c == pytest.approx((k1 - k0) * zeta, rel=1e-2)
    assert f_d == pytest.approx(f_c * k0 / k1, rel=1e-3)
    load = 0.5 * f_b**2 * (1 / k1 - 1 / k0)
    unload = 0.5 * f_c**2 / k1 * (k0 / k1 - 1)
    assert e_b[0] - e_a[0] == pytest.approx(load, rel=1e-2)
    assert e_d[0] - e_c[0] == pytest.approx(unload, rel=1e-3)
    assert e_d[0] < 0 and e_d[2] == 0.0
    assert e_d[1] == pytest.approx(f_d**2 / (2 * k0), rel=1e-3)


# -------------------------------------- the damping bound on a lattice of fines ----

def _fine_lattice_spin_energy(step_factor: float, steps: int = 3000) -> tuple[float, float]:
    """Rotational energy (J) at the start and after ``steps`` of a periodic FCC lattice of
    sample a's smallest fines (r = 0.525 um, quick stiffness Y 0.05, jkr+vdw), every sphere
    held by 12 equal neighbours at the equilibrium overlap, spun at random (~100 rad/s);
    the step is ``step_factor`` times the damping bound (analysis.model.collision.damping_limited_dt)."""
    r = 1.0500539e-6 / 2
    mat = GLASS.replace(youngs_pa=GLASS.youngs_pa * 0.05)
    damping = float(collision.damping_time_from_restitution(
        0.9, collision.REFERENCE_DIAMETER_M / 2, collision.REFERENCE_VELOCITY_M_S, mat, "allow"))
    law = LawSettings(model="jkr+vdw", damping_time_s=damping)
    spacing = 2 * r - float(collision.equilibrium_overlap(r, r, "jkr+vdw", mat))
    a = spacing * math.sqrt(2)
    side = 3 * a
    lmp = new_lammps()
    try:
        lmp.commands_string(f"""
units si
atom_style sphere
atom_modify map array
newton off
boundary p p p
region box block 0 {side!r} 0 {side!r} 0 {side!r}
create_box 1 box
lattice custom {a!r} a1 1 0 0 a2 0 1 0 a3 0 0 1 basis 0 0 0 basis 0.5 0.5 0 basis 0.5 0 0.5 basis 0 0.5 0.5
create_atoms 1 box
set type 1 diameter {2 * r!r}
set type 1 density {mat.density_kg_m3!r}
{pair_style_command(mat, law)}
pair_coeff * *
neighbor 1.5e-6 bin
comm_modify vel yes
fix integrate all nve/sphere
compute rot all erotate/sphere
timestep {step_factor * collision.damping_limited_dt(r, damping, mat)!r}
""")
        spins = np.random.default_rng(1).normal(size=(lmp.get_natoms(), 3)) * 100.0
        for k, (wx, wy, wz) in enumerate(spins.tolist()):
            lmp.command(f"set atom {k + 1} omega {wx!r} {wy!r} {wz!r}")
        lmp.command("run 0")
        start = float(lmp.extract_compute("rot", 0, 0))
        lmp.command(f"run {steps} pre no post no")
        return start, float(lmp.extract_compute("rot", 0, 0))
    finally:
        lmp.close()


@pytest.mark.lammps
@pytest.mark.parametrize("step_factor,stable", [(1.0, True), (2.0, True), (3.0, False)])
def test_damping_bound_keeps_a_lattice_of_fines_stable(step_factor, stable):
    """The damping bound takes 12 contacts and c dt/m = 1, half of Verlet's limit 2, with
    the tangential-rotational mass 2m/7 of one sphere on fixed neighbours.  In a lattice of
    equal fines both partners of every contact move, so the margin is checked here on the
    worst case of a deposition: 12 contacts of the smallest fines at the equilibrium overlap.
    Measured: from 2.3e-22 J the spins decay to round-off (by 1e-23) at the
    bound and at twice it; at 2.25x, 2.5x and 3x they grow by 2e6-7e6 within 3000 steps,
    to 4e-16..1.6e-15 J, where sliding caps them.  The bound's factor 2 holds, with
    nothing to spare."""
    start, end = _fine_lattice_spin_energy(step_factor)
    assert start > 1e-23
    if stable:
        assert end < 1e-6 * start
    else:
        assert end > 1e6 * start


# -------------------------------------------------------------------- bad input ----

@pytest.mark.lammps
@pytest.mark.parametrize("keyword,value,pattern", [
    ("poisson", "0.6", r"\bpoisson = 0\.6(?![\d.])"), ("poisson", "0", r"\bpoisson = 0(?![\d.e])"),
    # dmin >= dmax: either side of the violated inequality, with its value
    ("dmin", "2e-6", r"\b(dmin = 2e-06|dmax = 1e-06)\b"),
    ("youngs", "-1", r"\byoungs = -1(?![\d.e])"), ("model", "hertz", r"\bmodel 'hertz'"),
    ("vdw_contact", "maybe", r"\bvdw_contact 'maybe'"),
])
def test_pair_style_rejects_bad_parameters(keyword, value, pattern):
    """A bad pair_style value is refused by a message that names the parameter and its
    value.  Only the message's first line counts: LAMMPS appends the input line, which
    carries the keyword and the value whatever the message says."""
    lmp = new_lammps()
    lmp.commands_string("units si\natom_style sphere\nregion b block 0 1 0 1 0 1\ncreate_box 1 b")
    with pytest.raises(Exception) as refused:
        lmp.command(f"pair_style powder {keyword} {value}")
    lmp.close()
    message = str(refused.value).splitlines()[0]
    assert re.search(pattern, message), message


# ------------------------------------------- the speed settings of a deposition ----

# The speed settings of a deposition (newton off, size collections for the neighbour
# list and the ghosts, periodic-image pairs computed once) change nothing physical: on a
# contact-rich bed of two sizes they find the same pairs and give the same forces as the
# plain settings (newton on, one bin size, every ghost pair from both sides).  The bed is
# built here (``_write_bed``), not read from a study's output.

# the quick preset's softening of sample e (Y/100) and its damping (e = 0.9 at the
# reference impact)
MAT = GLASS.replace(youngs_pa=0.01 * GLASS.youngs_pa)
DAMPING_S = float(collision.damping_time_from_restitution(
    collision.DEFAULT_RESTITUTION, collision.REFERENCE_DIAMETER_M / 2,
    collision.REFERENCE_VELOCITY_M_S, MAT, "allow"))
CELLS, D_LARGE = 3, 20e-6
CELL = D_LARGE * math.sqrt(2)    # FCC cell in which the large spheres touch
D_SMALL = CELL - D_LARGE         # the octahedral holes: 8.28 um, a size ratio of 2.41


def _write_bed(path) -> np.ndarray:
    """A LAMMPS data file of a rock-salt bed on the floor, 3 x 3 x 3 cells periodic in x
    and y: 108 large spheres (d 20 um) touching 12 large and 6 small neighbours, 108 small
    ones (d 8.28 um) in the holes between them.  Every diameter is scaled by a random
    factor in (1 - 2e-4, 1 + 6e-4) and every centre moved by up to 0.5 nm, so that about 5
    in 6 lattice contacts overlap (978, by up to 11 nm, the adhesive overlaps of such a
    bed) and the others are gaps of up to 4 nm (210), within D_max, where only the
    Hamaker force acts; the spheres move (1 mm/s) and spin (100 rad/s) at random, which
    loads the tangential springs.  Returns the diameters (m)."""
    rng = np.random.default_rng(5)
    large = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.stack(np.meshgrid(*[np.arange(CELLS)] * 3, indexing="ij"), -1).reshape(-1, 1, 3)
    sites = np.concatenate([(cells + large).reshape(-1, 3), (cells + large + [0.5, 0, 0]).reshape(-1, 3)])
    pos = sites % CELLS * CELL + [CELL / 4, CELL / 4, D_LARGE / 2]
    pos += rng.uniform(-5e-10, 5e-10, pos.shape)
    n = len(pos)
    d = np.where(np.arange(n) < n // 2, D_LARGE, D_SMALL) * rng.uniform(1 - 2e-4, 1 + 6e-4, n)
    v, omega = rng.normal(0, 1e-3, (n, 3)), rng.normal(0, 100.0, (n, 3))
    side = CELLS * CELL
    lines = ["rock-salt bed of two sizes", "", f"{n} atoms", "1 atom types", "",
             f"0 {side:.17g} xlo xhi", f"0 {side:.17g} ylo yhi", f"0 {2 * side:.17g} zlo zhi", "",
             "Atoms # sphere", ""]
    num = lambda *xs: " ".join(f"{x:.17g}" for x in xs)    # noqa: E731
    lines += [f"{k + 1} 1 {num(d[k], MAT.density_kg_m3, *pos[k])}" for k in range(n)]
    lines += ["", "Velocities", ""]
    lines += [f"{k + 1} {num(*v[k], *omega[k])}" for k in range(n)]
    path.write_text("\n".join(lines) + "\n")
    return d


def _forces(bed, d, model: str, newton: str, multi: bool, steps: int):
    law = LawSettings(model=model, damping_time_s=DAMPING_S)
    skin = neighbor_skin_m(MAT, law, d.min())
    neigh = neighbor_commands(skin, d if multi else None)
    lmp = new_lammps()
    lmp.commands_string(HEADER.replace("newton off", f"newton {newton}") + f"""
read_data {bed}
{pair_style_command(MAT, law)} ghost_pairs {"twice" if newton == "on" else "once"}
pair_coeff * *
{neigh}
fix floor all powder/floor zplane 0.0
fix gravity all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
timestep {eq13_time_step(d.min(), MAT):.17g}
run {steps}
""")
    out = {k: np.array(lmp.gather_atoms(k, 1, 3), dtype=float).reshape(-1, 3)
           for k in ("x", "f", "torque")}
    nlist = lmp.numpy.get_neighlist(lmp.find_pair_neighlist("powder"))
    out["neighbors"] = sum(len(neighs) for _, neighs in nlist)
    lmp.close()
    return out


@pytest.mark.lammps
@pytest.mark.parametrize("model", ["none", "jkr+vdw"])
def test_newton_off_and_collections_give_the_same_forces(model, tmp_path):
    """Forces and torques on every particle of the bed (``_write_bed``: two size
    collections, 9 contacts per particle, and the Hamaker neighbours across the gaps for
    jkr+vdw) agree with the plain settings (newton on, one bin size) to 1e-9 of the
    largest force: the same pairs, summed in another order (observed: 7e-13).  After 200
    steps, in which spheres move by up to 25 nm (0.3 um with adhesion), the positions
    still agree to 1e-9 of the smallest diameter (observed: 1e-20 m)."""
    bed = tmp_path / "bed.data"
    d = _write_bed(bed)
    assert len(size_collections(d)) == 2
    plain = _forces(bed, d, model, "on", False, 0)
    fast = _forces(bed, d, model, "off", True, 0)
    assert plain["neighbors"] == fast["neighbors"]
    scale = np.abs(plain["f"]).max()
    assert scale > 0
    np.testing.assert_allclose(fast["f"], plain["f"], rtol=0, atol=1e-9 * scale)
    assert np.abs(plain["torque"]).max() > 0
    np.testing.assert_allclose(fast["torque"], plain["torque"], rtol=0,
                               atol=1e-9 * np.abs(plain["torque"]).max() + 1e-30)
    plain = _forces(bed, d, model, "on", False, 200)
    fast = _forces(bed, d, model, "off", True, 200)
    np.testing.assert_allclose(fast["x"], plain["x"], rtol=0, atol=1e-9 * d.min())
