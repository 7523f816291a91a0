"""The engine-free law (laws/powder_law.h), called through its C ABI (laws/capi), against
the NumPy model: the JKR root, the normal force, vdw_contact off (and in LAMMPS), the
springs' stiffening energy and the tangential step."""
from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest

from analysis.model import forces as F
from analysis.model.material import GLASS
from analysis.model.parameters import abi_vector
from powderpack.engine import LAW_CAPI_PATH
from powderpack.lammps_input import LawSettings
from powderpack import two_body as tb
from tests.helpers.laws import PAIRS, UM

pytestmark = pytest.mark.usefixtures("plugin")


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
