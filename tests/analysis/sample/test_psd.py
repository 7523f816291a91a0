"""Tests of the PSD reconstruction, its tabulated and CSV forms and the sampling of sizes
(analysis.sample.psd), and of sample f as a blend of two fractions (fit_two_fractions).

Every physical assertion states its reference value and why the tolerance is what it is.
"""
from __future__ import annotations

import math
import os
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import integrate, special, stats

from analysis.errors import ParameterError
from analysis.sample import psd
from analysis.sample.psd import (UM, shape_options, load_samples, number_mean_volume_m3, psd_from_table,
                                 psd_summary, read_psd_csv, reconstruct, sample_diameters)
from tests.helpers.beds import PI6, write_psd_csv

SAMPLES = list("abcdefghi")
EXACT_SAMPLES = [s for s in SAMPLES if s != "f"]


def mass_integral(psd, f, p0=0.0, p1=1.0):
    """``integral f(d) q3(d) dd`` over the mass range [p0, p1], in the mass coordinate p
    (``q3 dd = dp``) substituted ``p = Phi(z)``, which keeps the integrand smooth at both
    ends; uses only the public ``quantile``."""
    z0, z1 = special.ndtri(p0), special.ndtri(p1)
    z0, z1 = max(z0, -12.0), min(z1, 12.0)
    g = lambda z: f(float(psd.quantile(special.ndtr(z)))) * math.exp(-0.5 * z * z)
    return integrate.quad(g, z0, z1, limit=400, epsabs=0, epsrel=1e-11)[0] / math.sqrt(
        2 * math.pi)


# ---------------------------------------------------------------------------
# PSD reconstruction
# ---------------------------------------------------------------------------
def test_load_samples():
    df = load_samples()
    assert list(df.index) == SAMPLES
    assert set(df.columns) == {"d1_3_um", "d50_3_um", "d99_3_um", "mean_d_um", "phi_exp"}


def test_published_means_exceed_log_uniform_bound():
    # the reason the fitted q3 are U-shaped (module docstring): every published <d> is
    # above the mean of a distribution uniform in ln d on [d1, d99]
    df = load_samples()
    log_uniform = (df.d99_3_um - df.d1_3_um) / np.log(df.d99_3_um / df.d1_3_um)
    assert (df.mean_d_um > log_uniform).all()


@pytest.mark.parametrize("sample", EXACT_SAMPLES)
def test_reconstruction_reproduces_published_numbers(sample):
    # 4 parameters, 4 conditions: met to rounding (achieved < 1e-14); asserted < 1e-6,
    # far below the aim of 1 %
    s = psd_summary(reconstruct(sample))
    for key in ("d1", "d50", "d99", "mean_d"):
        assert abs(s[f"rel_err_{key}"]) < 1e-6, (key, s)
    # default truncation at the published d1 drops 1 % of the mass
    assert s["d_cut_um"] == pytest.approx(s["published_d1_um"])
    assert s["lost_mass_fraction"] == pytest.approx(0.01, abs=1e-9)


def test_reconstruction_sample_f_documented_compromise():
    # a single log-S_B cannot meet f (d1 = 2.87 << d50 = 24.47 < <d> = 27.21): its
    # least-squares compromise misses d50 by +5.6 % and <d> by -7.0 %; guard those
    # documented numbers (reconstruct takes the two-fraction blend instead,
    # test_sample_f_meets_all_four_published_numbers)
    from analysis.sample.psd import fit_psd, load_samples

    row = load_samples().loc["f"]
    s = psd_summary(fit_psd(*(row[k] * UM for k in ("d1_3_um", "d50_3_um", "d99_3_um", "mean_d_um")),
                            d_cut_m=row["d1_3_um"] * UM, label="f"))
    err = {k: s[f"rel_err_{k}"] for k in ("d1", "d50", "d99", "mean_d")}
    assert abs(err["d1"]) < 0.005 and abs(err["d99"]) < 0.02
    assert 0.05 < err["d50"] < 0.06 and -0.075 < err["mean_d"] < -0.065
    assert s["lost_mass_fraction"] == pytest.approx(0.01, abs=1e-3)


@pytest.mark.parametrize("sample", ["a", "f", "i"])
def test_psd_functions_consistent(sample):
    psd = reconstruct(sample)
    lo, hi = psd.d_min_m, psd.d_max_m
    p = np.array([0.0, 0.01, 0.3, 0.5, 0.9, 1.0])
    np.testing.assert_allclose(psd.Q3(psd.quantile(p)), p, atol=1e-9)
    assert psd.Q3(lo) == 0.0 and psd.Q3(hi) == 1.0
    assert lo == pytest.approx(psd.published["d1_m"])
    # <d> against an independent adaptive quadrature (the fit's quadrature is exact to
    # ~1e-15, so 1e-9 leaves room only for quad's own error)
    assert psd.mean_d_m == pytest.approx(mass_integral(psd, lambda x: x), rel=1e-9)
    mid = psd.quantile(np.linspace(0.05, 0.95, 7))
    h = 1e-6 * mid  # centred difference: error ~ (h/w)^2 with w the width of the U-peaks
    np.testing.assert_allclose(psd.q3(mid), (psd.Q3(mid + h) - psd.Q3(mid - h)) / (2 * h),
                               rtol=1e-5)
    full = psd.untruncated()
    assert full.lost_mass_fraction == 0.0 and full.mean_d_m < psd.mean_d_m


@pytest.mark.parametrize("sample", ["c", "e", "i"])
def test_unimodal_shape_has_one_peak(sample):
    """psd_shape "unimodal" (delta >= 1/sqrt(2)): q3 in ln d has a single maximum on a
    fine grid (the exact fit of these samples is U-shaped: maxima at both ends), and the
    four published numbers are still met to the documented 3.5 %."""
    def n_peaks(psd):
        d = np.geomspace(psd.d_min_m, psd.d_max_m, 2001)[1:-1]
        dens = psd.q3(d) * d            # density in ln d
        interior = (dens[1:-1] > dens[:-2]) & (dens[1:-1] >= dens[2:])
        ends = int(dens[0] > dens[1]) + int(dens[-1] > dens[-2])
        return int(interior.sum()) + ends
    exact = reconstruct(sample)
    uni = reconstruct(sample, **shape_options("unimodal"))
    assert n_peaks(exact) == 2 and n_peaks(uni) == 1
    s = psd_summary(uni)
    assert max(abs(s[f"rel_err_{k}"]) for k in ("d1", "d50", "d99", "mean_d")) < 0.035
    with pytest.raises(ParameterError, match="bimodal"):
        shape_options("bimodal")


def test_truncation_parameter():
    full = reconstruct("i", d_cut_m=0)
    cut = full.truncated(30 * UM)
    assert cut.lost_mass_fraction == pytest.approx(float(full.Q3(30 * UM)), rel=1e-12)
    assert cut.Q3(30 * UM) == 0.0 and cut.d_min_m == 30 * UM
    # upper cut at the 99.9 % quantile loses another 0.1 %
    d999 = float(full.quantile(0.999))
    both = full.truncated(30 * UM, d999)
    assert both.lost_mass_fraction == pytest.approx(cut.lost_mass_fraction + 0.001, rel=1e-9)
    with pytest.raises(ParameterError):
        full.truncated(1e-3)  # above the support: no mass left
    with pytest.raises(ParameterError):
        reconstruct("i", d_cut_m=-1.0)


def test_psd_from_table_q3_and_Q3():
    # uniform mass density on [10, 20] um: Q3 linear, d50 = <d> = 15 um exactly
    d = np.linspace(10, 20, 11)
    a = psd_from_table(d, q3=np.ones_like(d))
    b = psd_from_table(d, Q3=100 * (d - 10) / 10)  # percent
    for psd in (a, b):
        assert psd.quantile(0.5) == pytest.approx(15 * UM, rel=1e-12)
        assert psd.mean_d_m == pytest.approx(15 * UM, rel=1e-12)
        assert psd.q3(12 * UM) == pytest.approx(1 / (10 * UM), rel=1e-12)
    # tabulating the reconstruction of sample i at 400 nodes reproduces its numbers
    full = reconstruct("i", d_cut_m=0)
    nodes = np.geomspace(full.d_min_m, full.d_max_m, 400)
    tab = psd_from_table(nodes / UM, Q3=full.Q3(nodes))
    assert tab.quantile(0.5) == pytest.approx(float(full.quantile(0.5)), rel=1e-3)
    assert tab.mean_d_m == pytest.approx(full.mean_d_m, rel=1e-3)
    with pytest.raises(ParameterError, match="row 3"):
        psd_from_table([1, 2, 2, 3], Q3=[0, 0.2, 0.5, 1])


# ---------------------------------------------------------------------------
# read_psd_csv: property-based
# ---------------------------------------------------------------------------
N_HEADER = 3  # two comment lines and the header: data row k (0-based) is on line 4 + k


@st.composite
def psd_tables(draw):
    n = draw(st.integers(3, 25))
    d0 = draw(st.floats(0.1, 10.0))
    steps = draw(st.lists(st.floats(0.01, 5.0), min_size=n - 1, max_size=n - 1))
    d = d0 + np.concatenate(([0.0], np.cumsum(steps)))
    inc = np.array(draw(st.lists(st.floats(0.01, 1.0), min_size=n - 1, max_size=n - 1)))
    Q = np.concatenate(([0.0], np.cumsum(inc) / inc.sum()))
    Q[-1] = 1.0
    percent = draw(st.booleans())
    return d, (100 * Q if percent else Q), percent


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(psd_tables())
def test_read_psd_csv_valid_tables_parse(table):
    d, Q, percent = table
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "psd.csv")
        write_psd_csv(path, d, Q)
        psd = read_psd_csv(path)
    np.testing.assert_allclose(psd.Q3(d * UM), Q / (100 if percent else 1), atol=1e-9)
    assert psd.d_min_m == pytest.approx(d[0] * UM) and psd.d_max_m == pytest.approx(d[-1] * UM)
    assert d[0] * UM <= psd.mean_d_m <= d[-1] * UM


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(psd_tables(), st.data())
def test_read_psd_csv_corrupted_value_names_row(table, data):
    d, Q, _ = table
    d, Q = d.astype(object), Q.astype(object)
    kind = data.draw(st.sampled_from(["negative_d", "nan_d", "nan_Q", "text_d",
                                      "decreasing_Q"]))
    k = data.draw(st.integers(2 if kind == "decreasing_Q" else 0, len(d) - 1))
    if kind == "negative_d":
        d[k] = -abs(d[k])
    elif kind == "nan_d":
        d[k] = float("nan")
    elif kind == "nan_Q":
        Q[k] = float("nan")
    elif kind == "text_d":
        d[k] = "abc"
    else:  # Q3 smaller than the previous row
        Q[k] = Q[k - 1] - 0.5 * min(Q[k - 1], 0.5)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "export.csv")
        with open(path, "w") as fh:
            fh.write("# laser diffraction export\n# volume distribution\nd_um,Q3\n")
            for x, y in zip(d, Q):
                fh.write(f"{x if isinstance(x, str) else repr(float(x))},{float(y)!r}\n")
        with pytest.raises(ParameterError) as exc:
            read_psd_csv(path)
    msg = str(exc.value)
    assert "export.csv" in msg
    assert f"line {N_HEADER + 1 + k} (data row {k + 1})" in msg, msg


@pytest.mark.parametrize("content, needle", [
    ("", "no header"),
    ("# only a comment\n", "no header"),
    ("size,Q3\n1,0\n2,1\n", "d_um"),
    ("d_um,volume\n1,0\n2,1\n", "q3"),
    ("d_um,q3,Q3\n1,0,0\n2,1,1\n", "both"),
    ("d_um,Q3\n", "no data rows"),
    ("d_um,Q3\n1,0\n2,150\n3,200\n", "line 3"),
    ("d_um,Q3\n1,0\n2,0.5\n3,0.8\n", "line 4"),  # does not reach ~100 %
])
def test_read_psd_csv_bad_files(tmp_path, content, needle):
    f = tmp_path / "bad.csv"
    f.write_text(content)
    with pytest.raises(ParameterError, match=needle) as exc:
        read_psd_csv(f)
    assert "bad.csv" in str(exc.value)


# ---------------------------------------------------------------------------
# sampling
# ---------------------------------------------------------------------------
def mass_histogram_chi2(psd, d, n_bins=10):
    """Chi-square test of the mass-weighted histogram of a number sample ``d``.

    Bins of equal expected mass (quantiles of Q3).  For N draws from the number
    distribution q0 = q3 d^-3 / Z, the bin masses W_k = sum v_i 1_k(d_i) have mean N mu_k
    and covariance N (diag(s_k) - mu mu^T), mu_k = E[v 1_k], s_k = E[v^2 1_k]; the quadratic
    form T is chi-square with n_bins degrees of freedom (multivariate CLT).  The
    expectations are integrals in the mass coordinate p (d q3 dd = dp), computed by quad
    independently of the sampler's grid.
    """
    edges_p = np.linspace(0, 1, n_bins + 1)
    edges = psd.quantile(edges_p)
    v0 = PI6 * psd.d_min_m**3  # volume unit (conditioning)
    Z = mass_integral(psd, lambda x: x**-3)
    mu = np.empty(n_bins)
    s = np.empty(n_bins)
    for k in range(n_bins):
        mu[k] = (PI6 / v0) * (edges_p[k + 1] - edges_p[k]) / Z
        s[k] = (PI6 / v0) ** 2 * mass_integral(psd, lambda x: x**3, edges_p[k],
                                               edges_p[k + 1]) / Z
    v = PI6 * d**3 / v0
    W = np.bincount(np.clip(np.searchsorted(edges, d) - 1, 0, n_bins - 1), weights=v,
                    minlength=n_bins)
    N = d.size
    cov = N * (np.diag(s) - np.outer(mu, mu))
    r = W - N * mu
    T = float(r @ np.linalg.solve(cov, r))
    return stats.chi2.sf(T, n_bins)


@pytest.mark.parametrize("sample", ["a", "f", "i"])
def test_sampling_reproduces_mass_fractions(sample):
    psd = reconstruct(sample)
    d = sample_diameters(psd, n_particles=20000, rng=12345)
    assert d.min() >= psd.d_min_m and d.max() <= psd.d_max_m
    # correct sampler: consistent with q3 at the 0.1 % level
    assert mass_histogram_chi2(psd, d) > 1e-3
    # power check: drawing sizes from q3 as if it were the *number* density is rejected
    wrong = psd.quantile(np.random.default_rng(1).random(20000))
    assert mass_histogram_chi2(psd, wrong) < 1e-6


def test_sampling_by_volume_and_seed():
    psd = reconstruct("c")
    V = 1e5 * number_mean_volume_m3(psd)
    d = sample_diameters(psd, total_solid_volume_m3=V, rng=7)
    # the summed volume matches within one largest particle; count near 1e5 (Poisson-like)
    assert abs(PI6 * np.sum(d**3) - V) <= PI6 * psd.d_max_m**3
    assert abs(d.size - 1e5) < 5 * math.sqrt(1e5) * 3
    np.testing.assert_array_equal(d, sample_diameters(psd, total_solid_volume_m3=V, rng=7))
    with pytest.raises(ParameterError):
        sample_diameters(psd)
    with pytest.raises(ParameterError, match="max_particles"):
        sample_diameters(psd, total_solid_volume_m3=V, max_particles=1000)


# ---------------------------------------------------------------------------
# sample f: a blend of two fractions
# ---------------------------------------------------------------------------
F = {"d1": 2.87, "d50": 24.47, "d99": 44.94, "mean": 27.21}    # data/samples.csv, um


def test_sample_f_meets_all_four_published_numbers():
    """The reconstruction of f meets d1, d50, d99 and <d> within 1e-6 (the inverse is
    tabulated on a 20001-node log grid); a single log-S_B misses d50 by 5.6 % and <d> by
    7 %, so reconstruct() takes the blend."""
    f = psd.reconstruct("f", d_cut_m=0.0)
    assert f.family.startswith("two fractions")
    got = np.append(f.quantile([0.01, 0.5, 0.99]), f.mean_d_m) / UM
    np.testing.assert_allclose(got, [F["d1"], F["d50"], F["d99"], F["mean"]], rtol=1e-6)
    single = psd.fit_psd(*(F[k] * UM for k in ("d1", "d50", "d99", "mean")))
    assert abs(single.mean_d_m / (F["mean"] * UM) - 1) > 0.05


def test_the_blend_is_two_fractions_with_a_gap():
    """2.0 % fines centred on d1 (so Q3(d1) = 1 %: half of them lie below it), a coarse
    fraction from about 20 um, and no mass between the two (6.1-20.3 um); the coarse q3 is
    U-shaped in ln d (delta < 1/sqrt(2)), as the single fits of the other samples are."""
    f = psd.reconstruct("f", d_cut_m=0.0)
    p = f.params
    assert p["fines_weight"] == pytest.approx(0.02, rel=1e-6)
    assert p["fines_d_max_m"] < p["coarse_d_min_m"]
    assert 19e-6 < p["coarse_d_min_m"] < 22e-6 and p["coarse_d_max_m"] < 1.05 * F["d99"] * UM
    assert p["coarse_delta"] < 1 / math.sqrt(2)
    gap = np.geomspace(1.01 * p["fines_d_max_m"], 0.99 * p["coarse_d_min_m"], 5)
    assert np.all(f.q3(gap) == 0)
    assert f.Q3(F["d1"] * UM) == pytest.approx(0.01, abs=1e-9)


def test_drawn_particles_of_f_follow_the_blend():
    """Mass fraction of 40,000 drawn particles (truncated at d1) below d50: (0.5 - 0.01) /
    0.99 = 0.4949 within 0.01 (a few sampling standard errors of the coarse masses)."""
    f = psd.reconstruct("f")
    d = psd.sample_diameters(f, n_particles=40000, rng=1)
    mass = d ** 3
    assert mass[d < F["d50"] * UM].sum() / mass.sum() == pytest.approx(0.49 / 0.99, abs=0.01)
    assert d.min() >= F["d1"] * UM * (1 - 1e-12)


def test_the_other_samples_keep_their_single_fit():
    """Only f needs the blend: a-e and g-i are met by one log-S_B (machine precision)."""
    for sample in "abcdeghi":
        assert psd.reconstruct(sample).family == "log-Johnson-SB", sample
