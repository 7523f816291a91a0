"""The C++ law inside LAMMPS against the NumPy model and closed-form physics."""
from __future__ import annotations

import ctypes
import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from analysis.model import collision
from analysis.model import forces as F
from analysis.model.material import GLASS
from analysis.model.parameters import MODELS, abi_vector
from powderpack.engine import LAW_CAPI_PATH, ensure_plugin, new_lammps
from powderpack.lammps_input import LawSettings, pair_style_command
from powderpack import two_body as tb

UM = 1e-6
A_N = float(collision.default_damping_time(GLASS))
PAIRS = [(4 * UM, 4 * UM), (2 * UM, 10 * UM)]


@pytest.fixture(autouse=True)
def plugin(request):
    """The plugin, built if stale, before each test that needs it (marked lammps); the
    NumPy-only tests of this file run without it."""
    if request.node.get_closest_marker("lammps"):
        return ensure_plugin()


# ---------------------------------------------------------------- statics ----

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


def _capi():
    lib = ctypes.CDLL(str(LAW_CAPI_PATH))
    dp = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
    lib.pp_jkr_contact_radius.argtypes = [dp, ctypes.c_int, dp, dp, dp]
    lib.pp_normal_force.argtypes = [dp, ctypes.c_int, dp, dp, dp, dp, dp]
    lib.pp_invalid_parameter.argtypes = [dp]
    lib.pp_invalid_parameter.restype = ctypes.c_char_p
    return lib


def _params(**law):
    """The C ABI's parameter vector (laws/capi/powder_law_capi.cpp) of glass and the law
    settings ``law`` (LawSettings' defaults otherwise)."""
    return np.array(abi_vector(GLASS, LawSettings(**law)), dtype=float)


@pytest.mark.lammps
def test_header_jkr_root_is_largest_numpy_root():
    """Closed-form (Ferrari) root of Eq. 8 in powder_law.h = largest real root of
    numpy.roots to 1e-10, for overlaps 1e-12 m .. 1e-2 R_eff and radii 0.5-50 um."""
    lib = _capi()
    radii = np.geomspace(0.5 * UM, 50 * UM, 7)
    for r in radii:
        r_eff = r / 2    # equal spheres
        xi = np.geomspace(1e-12, 1e-2 * r_eff, 40)
        a = np.empty_like(xi)
        lib.pp_jkr_contact_radius(_params(), len(xi), np.full_like(xi, r_eff), xi, a)
        q = 8 * (1 - GLASS.poisson ** 2) * math.pi * GLASS.surface_energy_j_m2 * r_eff ** 2 / GLASS.youngs_pa
        for x, ak in zip(xi, a):
            roots = np.roots([1.0, 0.0, -2 * r_eff * x, -q, (r_eff * x) ** 2])
            real = roots[np.abs(roots.imag) < 1e-6 * np.abs(roots).max()].real
            assert len(real) == 2    # negative discriminant: exactly two real roots
            # numpy.roots itself is accurate to ~1e-13 here; polish it by Newton
            best = real.max()
            for _ in range(3):
                p = best ** 4 - 2 * r_eff * x * best ** 2 - q * best + (r_eff * x) ** 2
                dp = 4 * best ** 3 - 4 * r_eff * x * best - q
                best -= p / dp
            assert ak == pytest.approx(best, rel=1e-10)
            assert ak > math.sqrt(r_eff * x)


@pytest.mark.lammps
def test_header_normal_force_equals_numpy():
    """The engine-free header (via its C ABI) and NumPy agree without LAMMPS in between."""
    lib = _capi()
    for d1, d2 in PAIRS:
        h = np.ascontiguousarray(tb.force_grid(d1, d2, GLASS))
        out = np.empty_like(h)
        r1, r2 = np.full_like(h, d1 / 2), np.full_like(h, d2 / 2)
        lib.pp_normal_force(_params(), len(h), r1, r2, h, np.zeros_like(h), out)
        np.testing.assert_allclose(out, F.normal_force(h, d1 / 2, d2 / 2, "jkr+vdw", GLASS), rtol=1e-9)


@pytest.mark.lammps
@pytest.mark.parametrize("d1,d2", PAIRS)
def test_vdw_contact_off_header_and_lammps_equal_numpy(d1, d2):
    """vdw_contact off: the C ABI, the LAMMPS pair style and NumPy agree to 1e-9 over the
    whole curve, and differ from on only where the particles touch (h < 0)."""
    lib = _capi()
    h = np.ascontiguousarray(tb.force_grid(d1, d2, GLASS))
    out = np.empty_like(h)
    lib.pp_normal_force(_params(vdw_contact="off"), len(h), np.full_like(h, d1 / 2),
                        np.full_like(h, d2 / 2), h, np.zeros_like(h), out)
    off = F.normal_force(h, d1 / 2, d2 / 2, "jkr+vdw", GLASS, vdw_contact="off")
    np.testing.assert_allclose(out, off, rtol=1e-9)
    h_real, fn_lmp = tb.lammps_normal_force_curve(d1, d2, h, GLASS,
                                                  LawSettings(model="jkr+vdw", vdw_contact="off"))
    np.testing.assert_allclose(
        fn_lmp, F.normal_force(h_real, d1 / 2, d2 / 2, "jkr+vdw", GLASS, vdw_contact="off"), rtol=1e-9)
    on = F.normal_force(h, d1 / 2, d2 / 2, "jkr+vdw", GLASS)
    gap = h >= 0
    np.testing.assert_array_equal(off[gap], on[gap])
    np.testing.assert_allclose(off[~gap], F.normal_force(h[~gap], d1 / 2, d2 / 2, "jkr", GLASS),
                               rtol=1e-14)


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


# -------------------------------------------------------------- dynamics ----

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


# ------------------------------------------- history: neighbours, MPI, restart ----

def _oblique(tmp_path, name, *extra, nprocs=1):
    out = tmp_path / f"{name}.json"
    cmd = [sys.executable, "-m", "powderpack.checks", "oblique", "--out", str(out), *extra]
    if nprocs > 1:
        cmd = [os.path.join(sys.prefix, "bin", "mpiexec"), "-n", str(nprocs)] + cmd
    subprocess.run(cmd, check=True, cwd=tmp_path, timeout=300)
    return json.loads(out.read_text())


@pytest.mark.lammps
@pytest.mark.mpi
def test_history_independent_of_reneighbouring_and_ranks(tmp_path):
    """An adhesive oblique impact whose contact drifts through the rank boundary: the same
    trajectory (to 1e-12 relative) and the same tangential history with re-neighbouring
    every step, every 10 steps, and on 2 MPI ranks (atoms migrate while in contact). The
    springs' ledger agrees too (1e-9): a pair computed on both ranks counts half on each."""
    ref = _oblique(tmp_path, "every1")
    ten = _oblique(tmp_path, "every10", "--neigh-every", "10")
    mpi = _oblique(tmp_path, "mpi2", nprocs=2)
    assert mpi["nprocs"] == 2
    zeta = np.array(ref["zeta_series_m"])
    assert zeta.max() > 1e-12    # the contact does carry tangential displacement
    x1 = np.array(ref["x1_series_m"])
    crossing = np.argmax(x1 > 0)
    assert zeta[crossing] > 1e-13    # ... while atom 1 crosses x = 0
    assert ref["springs_j"][1] > 0 and ref["springs_j"][0] != 0
    for other in (ten, mpi):
        np.testing.assert_allclose(other["zeta_series_m"], zeta, rtol=1e-9, atol=1e-22)
        for key in ("x", "v", "omega"):
            np.testing.assert_allclose(other[key], ref[key], rtol=1e-12, atol=1e-18)
        np.testing.assert_allclose(other["springs_j"], ref["springs_j"], rtol=1e-9, atol=1e-30)


@pytest.mark.lammps
def test_history_across_a_periodic_boundary_computed_once(tmp_path):
    """The same impact next to the periodic boundary, so that for 4 us the contact is
    between an atom and the periodic image of the other.  ghost_pairs once (the pair
    computed by one side, reaction to the owned atom) gives the trajectory and history of
    ghost_pairs twice (both sides) to 1e-12, on 1 rank and with re-neighbouring every 10
    steps, and the velocities of the impact away from the boundary to 1e-7 (only the
    absolute positions, hence the round-off, differ: observed 4e-9)."""
    twice = _oblique(tmp_path, "twice", "--periodic", "--ghost-pairs", "twice")
    once = _oblique(tmp_path, "once", "--periodic")
    ten = _oblique(tmp_path, "once10", "--periodic", "--neigh-every", "10")
    centre = _oblique(tmp_path, "centre")
    zeta = np.array(twice["zeta_series_m"])
    x2 = np.array(twice["x2_series_m"])
    assert zeta.max() > 1e-12 and (x2 < 0).any() and (x2 > 0).any()    # wrapped, with history
    for other in (once, ten):
        np.testing.assert_allclose(other["zeta_series_m"], zeta, rtol=1e-9, atol=1e-22)
        for key in ("x", "v", "omega"):
            np.testing.assert_allclose(other[key], twice[key], rtol=1e-12, atol=1e-18)
        # computed from both sides (twice, half each) or once: the same ledger
        np.testing.assert_allclose(other["springs_j"], twice["springs_j"], rtol=1e-9, atol=1e-30)
    for key in ("v", "omega"):
        np.testing.assert_allclose(once[key], centre[key], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(once["zeta_series_m"], centre["zeta_series_m"], rtol=1e-7, atol=1e-20)


@pytest.mark.lammps
def test_history_survives_restart(tmp_path):
    """write_restart / read_restart keep the tangential displacement exactly, and the
    restarted run ends where the uninterrupted one does (1e-7: LAMMPS restarts the
    velocity-dependent damping forces from full-step velocities)."""
    ref = _oblique(tmp_path, "ref")
    rst = _oblique(tmp_path, "rst", "--restart-at", "12345")
    assert rst["zeta_sum_written_m"] > 1e-13
    assert rst["zeta_sum_read_m"] == rst["zeta_sum_written_m"]
    for key in ("x", "v", "omega"):
        np.testing.assert_allclose(rst[key], ref[key], rtol=1e-7, atol=1e-15)


# ------------------------------------------------------------ bad input ----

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


@pytest.mark.parametrize("argv,pattern", [
    (["forces", "--d1", "0", "--d2", "4", "--csv", "x.csv"], r"\bd1='?0'?(?![\d.])"),
    (["forces", "--d1", "-4", "--d2", "4", "--csv", "x.csv"], r"\bd1='?-4'?(?![\d.])"),
    (["forces", "--model", "lj", "--d1", "4", "--d2", "4", "--csv", "x.csv"], r"--model: invalid choice: 'lj'"),
    (["restitution", "--d", "4", "--v", "1", "--restitution", "1.5"], r"restitution( e)?=1\.5(?![\d.])"),
    (["restitution", "--d", "4", "--v", "1", "--restitution", "0"], r"restitution( e)?=0(\.0)?(?![\d.])"),
    (["capture", "--d1", "4", "--d2", "4", "--material", "nonexistent.csv"], r"nonexistent\.csv does not exist"),
    (["forces", "--vdw-contact", "maybe", "--d1", "4", "--d2", "4", "--csv", "x.csv"],
     r"--vdw-contact: invalid choice: 'maybe'"),
    (["run", "--sample", "i", "--vdw-contact", "sometimes"], r"--vdw-contact: invalid choice: 'sometimes'"),
    (["run", "--sample", "i", "--material", "nonexistent.csv"], r"nonexistent\.csv does not exist"),
])
def test_cli_rejects_bad_input(tmp_path, monkeypatch, capsys, argv, pattern):
    """Exit status 2 and an error line that names the parameter and the bad value.  Only
    the last line of stderr counts: the usage above it names every option of the
    subcommand, so it would match any option's name.  In process (powderpack.cli.main),
    before anything starts LAMMPS."""
    from powderpack.cli import main

    monkeypatch.chdir(tmp_path)
    try:
        status = main(argv)
    except SystemExit as exc:    # argparse's own errors
        status = exc.code
    assert status == 2
    error = capsys.readouterr().err.strip().splitlines()[-1]
    assert error.startswith(f"powderpack {argv[0]}: error:") and re.search(pattern, error), error
    assert not (tmp_path / "x.csv").exists()


def test_material_rejects_bad_values():
    """Poisson's ratio outside (0, 0.5) and D_min above D_max are refused, naming the
    parameter with the value given (2e-6 m against D_max = 1e-6 m)."""
    from analysis.errors import ParameterError
    for field, value, pattern in [("poisson", 0.5, r"\bpoisson=0\.5(?![\d.])"),
                                  ("poisson", -0.1, r"\bpoisson=-0\.1(?![\d.])"),
                                  ("d_min_m", 2e-6, r"\bd_min_m=2e-06\b")]:
        with pytest.raises(ParameterError, match=pattern):
            GLASS.replace(**{field: value})


@pytest.mark.lammps
def test_cli_forces_numpy_and_lammps_tables_agree(tmp_path):
    """`powderpack forces` writes h_m,fn_N with >= 400 rows; both engines agree (1e-9)."""
    tables = {}
    for engine in ("numpy", "lammps"):
        out = tmp_path / f"{engine}.csv"
        subprocess.run([sys.executable, "-m", "powderpack.cli", "forces", "--model", "jkr+vdw",
                        "--d1", "2", "--d2", "10", "--engine", engine, "--csv", str(out)],
                       check=True, timeout=120)
        assert out.read_text().splitlines()[0] == "h_m,fn_N"
        tables[engine] = np.loadtxt(out, delimiter=",", skiprows=1)
    assert len(tables["numpy"]) >= 400
    np.testing.assert_array_equal(tables["numpy"][:, 0], tables["lammps"][:, 0])
    np.testing.assert_allclose(tables["lammps"][:, 1], tables["numpy"][:, 1], rtol=1e-9)
    # refuses to overwrite
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "forces", "--d1", "2", "--d2", "10",
                          "--csv", str(tmp_path / "numpy.csv")], capture_output=True, text=True)
    assert res.returncode == 2 and "exists" in res.stderr


# ------------------------------- the Mindlin spring's energy from nowhere ----

@pytest.mark.lammps
def test_header_spring_stiffening_energy_equals_numpy():
    """One step, header (C ABI) against NumPy: |zeta|^2 (k_t(xi) - k_t(xi - xidot dt)) / 2
    to 1e-12, loading and unloading; zero at first touch with zeta = 0 and for dt = 0."""
    lib = _capi()
    lib.pp_spring_stiffening_energy.argtypes = [np.ctypeslib.ndpointer(np.float64)] + \
        [ctypes.c_double] * 5
    lib.pp_spring_stiffening_energy.restype = ctypes.c_double
    r_eff, zeta, dt = 2.5 * UM, 3e-10, 1e-9
    for xi, rate in ((1e-8, 0.02), (1e-8, -0.02), (5e-12, 0.01)):
        got = lib.pp_spring_stiffening_energy(_params(), r_eff, xi, rate, dt, zeta**2)
        want = F.spring_stiffening_energy(xi, xi - rate * dt, zeta, r_eff, GLASS)
        assert got == pytest.approx(float(want), rel=1e-12) and np.sign(got) == np.sign(rate)
    assert lib.pp_spring_stiffening_energy(_params(), r_eff, 1e-8, 0.02, 0.0, zeta**2) == 0.0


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


@pytest.mark.lammps
@pytest.mark.parametrize("form", ["displacement", "incremental"])
def test_header_tangential_step_equals_numpy(form):
    """tangential_step of the header (C ABI) against analysis.model.forces.tangential_step, for
    200 random contacts (loading and unloading, sticking and sliding, damped), to 1e-10
    in history, force and each ledger term; the same contacts slide."""
    rng = np.random.default_rng(11)
    n, dt, a_n = 200, 1e-9, 6e-10
    r_eff = rng.uniform(1, 10, n) * UM
    xi = rng.uniform(1, 50, n) * 1e-9
    rate = rng.uniform(-2, 2, n) * 1e-2 * rng.choice([1, 0], n, p=[0.9, 0.1])
    fn = rng.uniform(0.1, 2, n) * 1e-6
    vt = np.zeros((n, 3))
    vt[:, 1:] = rng.normal(0, 1e-2, (n, 2))
    kt = np.asarray(F.tangential_stiffness(xi, r_eff, GLASS))
    # spring loads from 0 to 2x the Coulomb force: about half the contacts slide
    zeta = np.zeros((n, 3))
    zeta[:, 1:] = rng.normal(0, 1, (n, 2))
    zeta *= (rng.uniform(0, 2, n) * GLASS.friction * fn / kt / np.linalg.norm(zeta, axis=1))[:, None]
    hist = zeta if form == "displacement" else -kt[:, None] * zeta
    want_h, want_f, want = F.tangential_step(form, xi, rate, r_eff, fn, vt, dt, hist, GLASS, a_n)
    lib = ctypes.CDLL(str(LAW_CAPI_PATH))
    dp = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
    lib.pp_tangential_step.argtypes = [dp, ctypes.c_int, dp, dp, dp, dp, dp, ctypes.c_double,
                                       dp, dp, dp, np.ctypeslib.ndpointer(dtype=np.int32)]
    params = _params(damping_time_s=a_n, tangential_form=form)
    got_h, got_f = np.ascontiguousarray(hist, dtype=float), np.zeros((n, 3))
    ledger, sliding = np.zeros((n, 3)), np.zeros(n, dtype=np.int32)
    lib.pp_tangential_step(params, n, r_eff, xi, rate, fn, np.ascontiguousarray(vt), dt,
                           got_h, got_f, ledger, sliding)
    assert 40 < sliding.sum() < 160
    np.testing.assert_array_equal(sliding.astype(bool), want["sliding"])
    scale_h = np.abs(want_h).max()
    np.testing.assert_allclose(got_h, want_h, rtol=1e-10, atol=1e-10 * scale_h)
    np.testing.assert_allclose(got_f, want_f, rtol=1e-10, atol=1e-10 * np.abs(want_f).max())
    for k, key in enumerate(("gained", "slide_loss", "held")):
        scale = np.abs(want[key]).max()
        np.testing.assert_allclose(ledger[:, k], want[key], rtol=1e-9, atol=1e-10 * scale, err_msg=key)
    if form == "incremental":    # nothing is gained from stiffness changes in this form
        assert np.all(ledger[:, 0] <= 0)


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


# ------------------------------------------------- checkpoints between runs ----

_BOX_SIDE_M, _RADIUS_M = 20e-6, 1e-6


def _gap_across_the_boundary_m(x):
    """Surface gap (m, < 0: overlap) of spheres 1 and 2 through the periodic x boundary."""
    return (x[0, 0] + _BOX_SIDE_M - x[1, 0]) - 2 * _RADIUS_M


def _pair_across_the_boundary():
    """Two spheres (r = 1 um, model none) pressed together through the periodic x boundary,
    at rest, and a third sphere flying at -x towards the low-x ghost slab.  The skin
    (4 um) is wide enough that no rebuild happens while the flyer moves 1.5 um: it enters
    the slab since the last neighbour build, so write_restart's borders() makes it a ghost
    ahead of the pressed partner's image and shifts that image's ghost index."""
    side = _BOX_SIDE_M
    law = LawSettings(model="none")
    lmp = new_lammps()
    lmp.commands_string(f"""
units si
atom_style sphere
atom_modify map array sort 0 0
newton off
boundary p p f
region box block 0 {side!r} 0 {side!r} 0 {side!r}
create_box 1 box
create_atoms 1 single 0.5e-6 10e-6 10e-6 units box
create_atoms 1 single {side - 1.45e-6!r} 10e-6 10e-6 units box
create_atoms 1 single 7.2e-6 4e-6 15e-6 units box
set type 1 diameter {2 * _RADIUS_M!r}
set type 1 density 2500
{pair_style_command(GLASS, law)}
pair_coeff * *
neighbor 4e-6 bin
neigh_modify every 1 delay 0 check yes
comm_modify vel yes
fix integrate all nve/sphere
timestep 1e-12
velocity all set 0 0 0
set atom 3 vx -1.5e3
""")
    return lmp


@pytest.mark.lammps
def test_the_run_after_a_checkpoint_rebuilds_the_neighbour_list(tmp_path):
    """Newton's third law across a checkpoint: the pressed pair's forces are equal and
    opposite (to 1e-9 of their Hertz force, Eq. 2, about 0.1 mN) in the chunk right after
    write_restart, when the chunk runs through ChunkRunner (its setup rebuilds the list).
    The trap it avoids is real: the same sequence with ``run pre no`` reads the pair from
    atom 1's stale entry, which now names the flyer's image, and the overlapping pair
    feels no force at all (a_S0.02's log showed it: two bursts of sliding, each within
    one check after a checkpoint)."""
    from powderpack.engine import ChunkRunner

    def forces_after_checkpoint(fresh_setup: bool):
        lmp = _pair_across_the_boundary()
        try:
            runner = ChunkRunner(lmp)
            runner.run(1000)                    # the flyer moves 1.5 um: no rebuild
            if fresh_setup:
                runner.write_restart(tmp_path / "ck.restart")
                runner.run(1)
            else:
                lmp.command(f"write_restart {tmp_path / 'ck.restart'}")
                lmp.command("run 1 pre no post no")
            f = np.ctypeslib.as_array(lmp.gather_atoms("f", 1, 3)).reshape(-1, 3).copy()
            x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3).copy()
            return f, x
        finally:
            lmp.close()

    f, x = forces_after_checkpoint(fresh_setup=True)
    assert 5.5e-6 < x[2, 0] < 6.0e-6                      # the flyer is in the slab
    # atom 2 is pushed to -x by atom 1's image, with the Hertz force of Eq. 2 at their
    # overlap now (no damping: A_n = 0)
    gap_m = _gap_across_the_boundary_m(x)
    assert -5e-8 < gap_m < 0
    hertz_n = abs(float(F.normal_force(np.array([gap_m]), _RADIUS_M, _RADIUS_M, "none", GLASS)[0]))
    assert f[1, 0] < 0 and abs(f[1, 0]) == pytest.approx(hertz_n, rel=1e-9)
    np.testing.assert_allclose(f[0], -f[1], rtol=0, atol=1e-9 * hertz_n)
    # the trap: the pair still overlaps, but its entry in atom 1's list now names the
    # flyer's image, and the pair (an image pair, computed once, from the smaller tag's
    # side) is lost: no force on either sphere
    stale, x_stale = forces_after_checkpoint(fresh_setup=False)
    assert _gap_across_the_boundary_m(x_stale) < 0
    assert np.abs(stale[:2]).max() < 1e-6 * hertz_n
