"""Tests of the PSD reconstruction/sampling, the packing-fraction estimators (Eq. 11 and
exact slab), LAMMPS dump reading, the initial random placement and the psd/phi commands.

Every physical assertion states its reference value and why the tolerance is what it is.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import os
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import integrate, special, stats

from analysis.errors import ParameterError
from analysis.sample.packing import (packing_fraction, packing_fraction_exact, phi_of_dump,
                                     read_lammps_dump, sphere_slab_volume)
from analysis.sample.psd import (UM, shape_options, load_samples, number_mean_volume_m3, psd_from_table,
                                 psd_summary, read_psd_csv, reconstruct, sample_diameters)
from powderpack.commands import contacts as contacts_cmd
from powderpack.commands import phi as phi_cmd
from powderpack.commands import psd as psd_cmd
from analysis.sample.placement import check_no_overlaps, random_placement

PI6 = math.pi / 6.0
SAMPLES = list("abcdefghi")
EXACT_SAMPLES = [s for s in SAMPLES if s != "f"]


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def sc_lattice(m=4, layers=10, a=2e-5):
    """Simple cubic lattice of touching spheres (diameter a) on the floor z = 0.

    Centres at ((i+1/2) a, (j+1/2) a, (k+1/2) a); box m a x m a; the top of the highest
    sphere is at layers * a.  Each layer holds m^2 spheres: solid fraction pi/6 per
    thickness a, areal solid volume (pi/6) a per unit area.
    """
    i, j, k = np.meshgrid(np.arange(m), np.arange(m), np.arange(layers), indexing="ij")
    pos = (np.stack([i, j, k], axis=-1).reshape(-1, 3) + 0.5) * a
    return pos, np.full(len(pos), a / 2), m * a


def mass_integral(psd, f, p0=0.0, p1=1.0):
    """``integral f(d) q3(d) dd`` over the mass range [p0, p1], in the mass coordinate p
    (``q3 dd = dp``) substituted ``p = Phi(z)``, which keeps the integrand smooth at both
    ends; uses only the public ``quantile``."""
    z0, z1 = special.ndtri(p0), special.ndtri(p1)
    z0, z1 = max(z0, -12.0), min(z1, 12.0)
    g = lambda z: f(float(psd.quantile(special.ndtr(z)))) * math.exp(-0.5 * z * z)
    return integrate.quad(g, z0, z1, limit=400, epsabs=0, epsrel=1e-11)[0] / math.sqrt(
        2 * math.pi)


def make_parser():
    ap = argparse.ArgumentParser(prog="powderpack")
    sp = ap.add_subparsers(dest="command")
    psd_cmd.add_parser(sp)
    phi_cmd.add_parser(sp)
    contacts_cmd.add_parser(sp)
    return ap


def run_cli(argv):
    args = make_parser().parse_args(argv)
    return args.func(args)


# ---------------------------------------------------------------------------
# Eq. 11 and the exact slab on a simple cubic lattice
# ---------------------------------------------------------------------------
def test_eq11_simple_cubic_whole_layers():
    # 10 layers, z_max = 10 a; window (0.3, 0.7) -> (3a, 7a) holds the layers with
    # centres 3.5a ... 6.5a: 4 layers of 16 spheres, solid fraction exactly pi/6.
    pos, rad, L = sc_lattice()
    a = 2 * rad[0]
    r = packing_fraction(pos, rad, L, L)
    assert r["z_max_m"] == pytest.approx(10 * a, rel=1e-12)
    assert (r["h_lower_m"], r["h_upper_m"]) == pytest.approx((3 * a, 7 * a), rel=1e-12)
    assert r["n_in_window"] == 4 * 16
    assert abs(r["phi_mean"] - PI6) < 1e-3
    assert r["phi_total"] == pytest.approx(PI6, rel=1e-12)
    # 2 x 2 sub-boxes of 2 x 2 columns each: identical -> std 0
    assert r["phi_boxes"].shape == (2, 2)
    np.testing.assert_allclose(r["phi_boxes"], PI6, rtol=1e-12)
    assert r["phi_std"] == pytest.approx(0.0, abs=1e-12)


def test_eq11_single_layer_and_empty_window():
    pos, rad, L = sc_lattice()
    a = 2 * rad[0]
    # window (3.2a, 3.8a) holds only the layer at 3.5a: areal solid volume (pi/6) a per
    # unit area divided by the window height 0.6 a -> phi = (pi/6)/0.6 = 0.8727
    one = packing_fraction(pos, rad, L, L, window=(0.32, 0.38))
    assert one["n_in_window"] == 16
    assert one["phi_mean"] == pytest.approx(PI6 / 0.6, rel=1e-9)
    # window (3.1a, 3.4a) holds no centre -> 0
    none = packing_fraction(pos, rad, L, L, window=(0.31, 0.34))
    assert none["n_in_window"] == 0 and none["phi_mean"] == 0.0
    # the exact slab version of the single-layer window: spherical segment |t| < 0.3a of
    # a sphere of radius 0.5a per a^2 column, divided by 0.6 a
    ex = packing_fraction_exact(pos, rad, L, L, window=(0.32, 0.38))
    R, h = a / 2, 0.3 * a
    expected = math.pi * (R**2 * 2 * h - 2 * h**3 / 3) / (a * a * 0.6 * a)
    assert ex["phi_mean"] == pytest.approx(expected, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(start=st.floats(0.0, 0.5), k=st.integers(1, 5))
def test_exact_slab_simple_cubic_any_offset(start, k):
    # the z-profile of a stack of whole touching layers is periodic with the lattice
    # spacing a, so any slab inside the stack whose height is k a holds exactly pi/6,
    # wherever it starts (z_max = 10 a, so window heights k/10 are multiples of a)
    pos, rad, L = sc_lattice()
    r = packing_fraction_exact(pos, rad, L, L, window=(start, start + k / 10))
    assert r["phi_total"] == pytest.approx(PI6, rel=1e-9)
    assert r["phi_mean"] == pytest.approx(PI6, rel=1e-9)


def test_periodic_wrap_floor_shift_and_box_std():
    pos, rad, L = sc_lattice()
    a = 2 * rad[0]
    ref = packing_fraction(pos, rad, L, L)
    # lateral shift by whole lattice spacings, partly to negative x: same sub-box contents
    shifted = pos + np.array([-3 * a, 5 * a, 0.0])
    np.testing.assert_allclose(packing_fraction(shifted, rad, L, L)["phi_boxes"],
                               ref["phi_boxes"], rtol=1e-12)
    # raising bed and floor together changes nothing
    z0 = 7e-5
    up = packing_fraction(pos + [0, 0, z0], rad, L, L, z_floor_m=z0)
    assert up["phi_mean"] == pytest.approx(ref["phi_mean"], rel=1e-12)
    assert up["h_lower_m"] == pytest.approx(ref["h_lower_m"] + z0, rel=1e-12)
    # empty sub-box (0, 0) in the window: boxes (0, p, p, p), p = pi/6 -> mean 3p/4,
    # sample std (ddof=1) p * std([0, 1, 1, 1], ddof=1) = p / 2
    keep = ~((pos[:, 0] < L / 2) & (pos[:, 1] < L / 2) & (pos[:, 2] > 3 * a)
             & (pos[:, 2] < 7 * a))
    r = packing_fraction(pos[keep], rad[keep], L, L)
    assert r["phi_boxes"][0, 0] == 0.0
    assert r["phi_mean"] == pytest.approx(0.75 * PI6, rel=1e-12)
    assert r["phi_std"] == pytest.approx(0.5 * PI6, rel=1e-12)


def test_sphere_slab_volume_limits():
    R = 1.0
    assert sphere_slab_volume([0.0], [R], -2, 2)[0] == pytest.approx(4 / 3 * math.pi)
    assert sphere_slab_volume([0.0], [R], 0, 2)[0] == pytest.approx(2 / 3 * math.pi)
    assert sphere_slab_volume([5.0], [R], 0, 2)[0] == 0.0


def test_bad_packing_input():
    pos, rad, L = sc_lattice(m=2, layers=2)
    for kw in ({"window": (0.7, 0.3)}, {"n_sub": 0}):
        with pytest.raises(ParameterError):
            packing_fraction(pos, rad, L, L, **kw)
    with pytest.raises(ParameterError):
        packing_fraction(np.zeros((0, 3)), np.zeros(0), L, L)


# ---------------------------------------------------------------------------
# LAMMPS dump
# ---------------------------------------------------------------------------
def write_dump(path, pos, rad, step, box, cols=("x", "radius", "id", "z", "type", "y"),
               mode="w", n_write=None, ids=None):
    n = len(rad)
    ids = np.arange(1, n + 1) if ids is None else ids
    values = {"id": ids, "type": np.ones(n, int), "radius": rad,
              "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2]}
    with open(path, mode) as fh:
        fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n")
        fh.write("ITEM: BOX BOUNDS pp pp fm\n")
        for lo, hi in box:
            fh.write(f"{lo!r} {hi!r}\n")
        fh.write("ITEM: ATOMS " + " ".join(cols) + "\n")
        for k in range(n if n_write is None else n_write):
            fh.write(" ".join(repr(float(values[c][k])) if c not in ("id", "type")
                              else str(int(values[c][k])) for c in cols) + "\n")


def test_read_dump_last_complete_frame_any_column_order(tmp_path):
    pos, rad, L = sc_lattice()
    rng = np.random.default_rng(0)
    perm = rng.permutation(len(rad))
    ids = np.arange(1, len(rad) + 1)
    box = [(0.0, L), (0.0, L), (0.0, 1e-3)]
    f = tmp_path / "bed.dump"
    write_dump(f, pos + 1e-6, rad, 100, box)  # older frame, shifted
    # final frame written in shuffled atom order
    write_dump(f, pos[perm], rad[perm], 2000, box, mode="a", ids=ids[perm])
    # a third frame still being written (5 of 160 atom lines): must be skipped
    write_dump(f, pos, rad, 3000, box, mode="a", n_write=5)
    fr = read_lammps_dump(f)
    assert fr["step"] == 2000
    np.testing.assert_array_equal(fr["ids"], ids)
    np.testing.assert_allclose(fr["positions"], pos, rtol=1e-15)
    assert fr["box"]["lx"] == pytest.approx(L)
    res = phi_of_dump(f)
    assert res["eq11"]["phi_mean"] == pytest.approx(PI6, rel=1e-12)
    assert res["exact"]["phi_mean"] == pytest.approx(PI6, rel=1e-9)


def test_read_dump_errors(tmp_path):
    bad = tmp_path / "x.dump"
    bad.write_text("hello\n")
    with pytest.raises(ParameterError, match="x.dump"):
        read_lammps_dump(bad)
    pos, rad, L = sc_lattice(m=2, layers=1)
    write_dump(bad, pos, rad, 0, [(0, L)] * 3, cols=("id", "x", "y", "z"))
    with pytest.raises(ParameterError, match="radius"):
        read_lammps_dump(bad)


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
    # tests/test_psd_two_fractions.py)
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


def write_psd_csv(path, d, Q, column="Q3"):
    with open(path, "w") as fh:
        fh.write("# laser diffraction export\n# volume distribution\n")
        fh.write(f"d_um,{column},comment\n")
        for x, y in zip(d, Q):
            fh.write(f"{float(x)!r},{float(y)!r},ok\n")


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
# placement
# ---------------------------------------------------------------------------
def bed_diameters(sample, n_d_lateral, n_d_height, seed=3):
    psd = reconstruct(sample)
    md = psd.published["mean_d_m"]
    L = n_d_lateral * md
    V = 0.5 * L * L * n_d_height * md
    return sample_diameters(psd, total_solid_volume_m3=V, rng=seed), L


@pytest.mark.parametrize("sample", ["c", "f"])
def test_random_placement_valid(sample):
    d, L = bed_diameters(sample, 5, 6)
    pos, H = random_placement(d, L, L, phi0=0.2, rng=11)
    R = d / 2
    assert check_no_overlaps(pos, R, L, L) >= 0.0
    assert np.all(pos[:, 2] - R >= 0.0) and np.all(pos[:, 2] + R <= H * (1 + 1e-12))
    assert np.all((pos[:, :2] >= 0) & (pos[:, :2] < L))
    # solid fraction of the filled slab (0, H): every sphere is inside it
    phi = np.sum(sphere_slab_volume(pos[:, 2], R, 0.0, H)) / (L * L * H)
    assert abs(phi - 0.2) < 0.02
    assert phi == pytest.approx(0.2, rel=1e-9)


def test_random_placement_reproducible_and_floor():
    d, L = bed_diameters("i", 5, 5)
    p1, h1 = random_placement(d, L, L, rng=5)
    p2, h2 = random_placement(d, L, L, rng=5)
    p3, _ = random_placement(d, L, L, rng=6)
    np.testing.assert_array_equal(p1, p2)
    assert h1 == h2 and not np.array_equal(p1, p3)
    p4, _ = random_placement(d, L, L, rng=5, z_floor_m=1e-3)
    np.testing.assert_allclose(p4[:, 2] - 1e-3, p1[:, 2], atol=1e-15)


def test_random_placement_impossible():
    d = np.full(400, 1e-5)
    L = 10e-5
    with pytest.raises(ParameterError, match="phi0"):
        random_placement(d, L, L, phi0=0.6, rng=0)
    # equal spheres jam near 0.38 (less between walls): 0.42 must fail, by attempts
    with pytest.raises(ParameterError, match="phi0"):
        random_placement(d, L, L, phi0=0.42, rng=0, max_attempts=100)
    with pytest.raises(ParameterError, match="lx_m"):
        random_placement(d, 0.5e-5, L, rng=0)


def test_check_no_overlaps_against_brute_force():
    rng = np.random.default_rng(4)
    n, L = 150, 1.0
    pos = rng.random((n, 3)) * [L, L, 0.5]
    rad = np.exp(rng.uniform(np.log(0.005), np.log(0.05), n))
    diff = pos[:, None, :] - pos[None, :, :]
    diff[..., :2] -= L * np.round(diff[..., :2] / L)  # minimum image in x, y
    gap = np.linalg.norm(diff, axis=-1) - rad[:, None] - rad[None, :]
    np.fill_diagonal(gap, np.inf)
    assert check_no_overlaps(pos, rad, L, L) == pytest.approx(gap.min(), rel=1e-12)
    # a pair touching across the periodic x face: gap 0
    two = np.array([[0.01, 0.5, 0.5], [0.97, 0.5, 0.5]])
    assert check_no_overlaps(two, np.array([0.01, 0.03]), L, L) == pytest.approx(0, abs=1e-12)


# ---------------------------------------------------------------------------
# commands
# ---------------------------------------------------------------------------
def test_psd_command_json(capsys):
    assert run_cli(["psd", "--sample", "i", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("d1_um", "d50_um", "d99_um", "mean_d_um", "published_d1_um",
                "published_mean_d_um", "d_cut_um", "lost_mass_fraction"):
        assert key in out
    assert out["mean_d_um"] == pytest.approx(52.04, rel=1e-6)
    assert out["d_cut_um"] == pytest.approx(25.27)
    assert run_cli(["psd", "--sample", "a"]) == 0
    assert "lost mass fraction" in capsys.readouterr().out


def test_psd_command_errors(capsys, tmp_path):
    assert run_cli(["psd", "--sample", "z"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("powderpack psd: error:") and "unknown sample 'z'" in err
    assert run_cli(["psd", "--file", str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("d_um,Q3\n1,0\n-2,0.5\n3,1\n")
    assert run_cli(["psd", "--file", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.csv" in err and "line 3" in err and "-2" in err
    assert run_cli(["psd", "--sample", "a", "--truncate-um", "-1"]) == 2
    with pytest.raises(SystemExit):  # --sample and --file are mutually exclusive
        make_parser().parse_args(["psd", "--sample", "a", "--file", "x.csv"])


def test_psd_command_file(capsys, tmp_path):
    f = tmp_path / "table.csv"
    write_psd_csv(f, np.linspace(10, 20, 11), np.linspace(0, 100, 11))
    assert run_cli(["psd", "--file", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["published_d50_um"] is None
    assert out["d50_um"] == pytest.approx(15.0) and out["d_cut_um"] == pytest.approx(10.1)
    assert out["lost_mass_fraction"] == pytest.approx(0.01)


def _bed_with_visitors(R=1e-5):
    """A 4 x 4 simple-cubic layer of touching spheres (radius R, box 8 R) on the floor, plus:
    A resting in the hollow above (2R, 2R); E resting in the hollow across the periodic
    corner (0, 0); D resting above (4R, 4R) with C, a small loose sphere caged under it
    (touching nothing: |(4R,4R,R) - (3R,3R,R)| = 1.41 R > 1.2 R); B floating at 10 R."""
    pos, rad, L = sc_lattice(m=4, layers=1, a=2 * R)
    hollow = R + math.sqrt(2.0) * R    # sphere on four touching spheres of its size
    extra = np.array([[2 * R, 2 * R, hollow], [6 * R, 6 * R, 10 * R], [4 * R, 4 * R, R],
                      [4 * R, 4 * R, hollow], [0.0, 0.0, hollow]])
    pos = np.vstack([pos, extra])
    rad = np.concatenate([rad, [R, R, 0.2 * R, R, R]])
    return pos, rad, L, hollow


def test_airborne_only_the_particle_in_flight(monkeypatch):
    from analysis.sample import packing
    from analysis.sample.packing import airborne_mask

    pos, rad, L, hollow = _bed_with_visitors()
    mask = airborne_mask(pos, rad, L, L)
    # indices: layer 0-15, then A 16, B 17, C 18, D 19, E 20.  Only B flies: A, D, E rest on the layer (E through the periodic
    # corner), C is a rattler caged under D, the layer touches the floor and itself
    assert np.flatnonzero(mask).tolist() == [17]
    # lifted by 1 % of R, the resting sphere A touches nothing and has nothing above it
    lifted = pos.copy()
    lifted[16, 2] += 0.01 * 1e-5
    assert np.flatnonzero(airborne_mask(lifted, rad, L, L)).tolist() == [16, 17]
    # a shift of the whole bed by a period changes nothing (minimum image in x, y)
    assert np.array_equal(airborne_mask(pos + np.array([L, -3 * L, 0.0]), rad, L, L), mask)
    # without SciPy (YADE's Python) the all-pairs searches give the same mask, in chunks
    # of 4 rows (the bed's 21 spheres span several chunks) and of the default size
    monkeypatch.setitem(sys.modules, "scipy.spatial", None)
    for chunk in (4, 512):
        monkeypatch.setattr(packing, "_FALLBACK_CHUNK", chunk)
        assert np.array_equal(airborne_mask(pos, rad, L, L), mask)
        assert np.array_equal(airborne_mask(lifted, rad, L, L), np.isin(np.arange(rad.size), [16, 17]))


def test_contact_network_and_its_changes(monkeypatch):
    """The contact network of the bed with visitors: the periodic 4 x 4 layer has 32
    side-by-side contacts, A, D and E rest on 4 spheres each, C and B touch nothing: 44.
    A rigid motion of the whole bed (a hop and a slide across the periodic boundary)
    changes no contact; lifting A by 1 % of R breaks its 4."""
    from analysis.sample.packing import bed_packing, contact_changes, contact_pairs

    R = 1e-5
    pos, rad, L, hollow = _bed_with_visitors(R)
    net = contact_pairs(pos, rad, L, L)
    assert net.shape == (44, 2) and np.all(net[:, 0] < net[:, 1])
    assert np.array_equal(net, np.unique(net, axis=0))    # lexicographic rows, no repeats
    # A, at (2R, 2R), rests on the four layer spheres at x, y in {R, 3R}
    assert sorted(net[net[:, 1] == 16, 0].tolist()) == [0, 1, 4, 5]
    bed = bed_packing(pos, rad, L, L, with_contacts=True)
    assert bed["n_contacts"] == 44 and np.array_equal(bed["contact_pairs"], net)
    assert "contact_pairs" not in bed_packing(pos, rad, L, L)
    moved = pos + np.array([0.3 * R, 7.1 * R - L, 0.5 * R])
    assert contact_changes(net, contact_pairs(moved, rad, L, L)) == 0
    lifted = pos.copy()
    lifted[16, 2] += 0.01 * R
    assert contact_changes(net, contact_pairs(lifted, rad, L, L)) == 4
    assert contact_changes(net, net[:0]) == 44
    # without SciPy (YADE's Python) the same network, all pairs
    monkeypatch.setitem(sys.modules, "scipy.spatial", None)
    assert np.array_equal(contact_pairs(moved, rad, L, L), net)


def test_contacts_of_dumps_follow_atom_ids(tmp_path):
    """`powderpack contacts` on three dumps of the bed with visitors (44 contacts): the
    second is the bed slid by (0.3 R, 7.1 R - L, 0.5 R) and written in reverse ID order,
    so no contact changes and the mean shift is that slide; in the third A is lifted by
    1 % of R, which breaks its 4 contacts.  Dumps with other IDs are refused (exit 2)."""
    from analysis.sample.packing import contacts_of_dumps

    R = 1e-5
    pos, rad, L, hollow = _bed_with_visitors(R)
    box = [(0.0, L), (0.0, L), (0.0, 1e-3)]
    n = len(rad)
    write_dump(tmp_path / "a.dump", pos, rad, 0, box)
    shift = np.array([0.3 * R, 7.1 * R - L, 0.5 * R])
    rev = np.arange(n)[::-1]
    write_dump(tmp_path / "b.dump", (pos + shift)[rev], rad[rev], 10, box, ids=rev + 1)
    lifted = pos + shift
    lifted[16, 2] += 0.01 * R
    write_dump(tmp_path / "c.dump", lifted, rad, 20, box)
    rows = contacts_of_dumps([tmp_path / f"{k}.dump" for k in "abc"])
    assert [r["n_contacts"] for r in rows] == [44, 44, 40]
    assert rows[0]["made"] is None and (rows[1]["made"], rows[1]["broken"]) == (0, 0)
    assert (rows[2]["made"], rows[2]["broken"]) == (0, 4)
    # the slide across the periodic boundary, as a minimum image: 7.1 R - L = -0.9 R
    assert rows[1]["mean_shift_m"] == pytest.approx([0.3 * R, 7.1 * R - L, 0.5 * R], rel=1e-9)
    assert run_cli(["contacts", str(tmp_path / "a.dump"), str(tmp_path / "c.dump")]) == 0
    write_dump(tmp_path / "d.dump", pos, rad, 30, box, ids=np.arange(n) + 100)
    assert run_cli(["contacts", str(tmp_path / "a.dump"), str(tmp_path / "d.dump")]) == 2


def test_bed_packing_leaves_out_particles_in_flight(tmp_path):
    from analysis.sample.packing import bed_packing

    R = 1e-5
    pos, rad, L, hollow = _bed_with_visitors(R)
    bed = bed_packing(pos, rad, L, L)
    every = bed_packing(pos, rad, L, L, exclude_airborne=False)
    assert bed["n_airborne"] == 1 and every["n_airborne"] == 0
    # z_max: the top of the highest resting sphere, not of B at 10 R (Eq. 11's window)
    assert bed["eq11"]["z_max_m"] == pytest.approx(hollow + R, rel=1e-12)
    assert every["eq11"]["z_max_m"] == pytest.approx(11 * R, rel=1e-12)
    assert bed["z_top_all_m"] == pytest.approx(11 * R, rel=1e-12)
    f = tmp_path / "bed.dump"
    write_dump(f, pos, rad, 5, [(0.0, L), (0.0, L), (0.0, 1e-3)])
    assert phi_of_dump(f)["eq11"]["z_max_m"] == pytest.approx(hollow + R, rel=1e-12)
    assert phi_of_dump(f, exclude_airborne=False)["n_airborne"] == 0


def test_floor_contacts_count_the_layer_on_the_floor():
    from analysis.sample.packing import bed_packing, floor_contacts

    R = 1e-5
    pos, rad, L, hollow = _bed_with_visitors(R)
    # the 16 layer spheres touch the floor; C (r = 0.2 R at z = R) floats 0.8 R above it,
    # A, B, D, E are a layer higher
    assert np.flatnonzero(floor_contacts(pos, rad)).tolist() == list(range(16))
    assert bed_packing(pos, rad, L, L)["n_floor_contacts"] == 16
    # the tolerance is 1e-3 R: a gap of 0.5e-3 R still touches, 2e-3 R does not
    for lift, n in ((0.5e-3, 16), (2e-3, 0)):
        up = pos + np.array([0.0, 0.0, lift * R])
        assert floor_contacts(up, rad).sum() == n
    # a floor raised to z_floor is the same bed shifted
    assert floor_contacts(pos + np.array([0, 0, 3e-6]), rad, z_floor_m=3e-6).sum() == 16


def test_bed_lift_measures_a_hopping_cake_from_its_own_bottom(monkeypatch):
    """A rigid cake caught in mid-hop (sample a, docs/notes/2026-12-17-hopping-cake.md) has the packing it has at rest:
    Eq. 11 in the bed's frame must not depend on how high it hovers."""
    from analysis.sample.packing import bed_lift, bed_packing

    R = 1e-5
    pos, rad, L, hollow = _bed_with_visitors(R)
    rest = bed_packing(pos, rad, L, L)
    assert bed_lift(pos, rad, L, L) == 0.0 and rest["bed_lift_m"] == 0.0
    # the whole bed 0.3 R up, and a fine (r = 0.05 R) rolling on the floor under it,
    # touching nothing else (its top at 0.1 R, the cake's bottom at 0.3 R)
    up = np.vstack([pos + np.array([0.0, 0.0, 0.3 * R]), [[1.0 * R, 2.0 * R, 0.05 * R]]])
    rad_up = np.concatenate([rad, [0.05 * R]])
    assert bed_lift(up, rad_up, L, L) == pytest.approx(0.3 * R, rel=1e-9)
    hop = bed_packing(up, rad_up, L, L)
    assert hop["bed_lift_m"] == pytest.approx(0.3 * R, rel=1e-9)
    assert hop["n_floor_contacts"] == 1    # the fine; the cake touches nothing
    for key in ("eq11", "exact"):
        assert hop[key]["phi_mean"] == pytest.approx(rest[key]["phi_mean"], rel=1e-12)
        assert hop[key]["z_max_m"] == pytest.approx(rest[key]["z_max_m"], rel=1e-12)
    assert hop["z_top_all_m"] == pytest.approx(rest["z_top_all_m"] + 0.3 * R, rel=1e-12)
    # from the floor, the window of the hovering cake is 0.3 R higher: z_max moves by it
    floor = bed_packing(up, rad_up, L, L, bed_frame=False)
    assert floor["bed_lift_m"] == 0.0
    assert floor["eq11"]["z_max_m"] == pytest.approx(rest["eq11"]["z_max_m"] + 0.3 * R, rel=1e-12)
    # without SciPy (YADE's Python) the same contacts, all pairs
    monkeypatch.setitem(sys.modules, "scipy.spatial", None)
    assert bed_lift(up, rad_up, L, L) == pytest.approx(0.3 * R, rel=1e-9)


def test_remeasure_keeps_the_first_measurement(tmp_path, capsys):
    from powderpack.commands import remeasure

    pos, rad, L, hollow = _bed_with_visitors()
    results = tmp_path / "results"
    rows = []
    for name in ("b_row", "a_row"):     # table order, not alphabetical
        d = results / name
        d.mkdir(parents=True)
        write_dump(d / "final.dump", pos, rad, 5, [(0.0, L), (0.0, L), (0.0, 1e-3)])
        every = phi_of_dump(d / "final.dump", exclude_airborne=False)
        res = {"sample": "x", "phi_mean": every["eq11"]["phi_mean"], "phi_std": 0.0,
               "phi_exact_mean": every["exact"]["phi_mean"], "phi_exact_std": 0.0,
               "z_max_m": every["eq11"]["z_max_m"], "code_version": "old"}
        (d / "result.json").write_text(json.dumps(res))
        rows.append(dict(res, name=name))
    from analysis.atomic_write import write_csv_atomic
    write_csv_atomic(results / "results.csv", rows)
    ap = argparse.ArgumentParser(prog="powderpack")
    remeasure.add_parser(ap.add_subparsers(dest="command"))
    for _ in range(2):    # a second remeasure must not overwrite the run's own value
        args = ap.parse_args(["remeasure", str(results)])
        assert args.func(args) == 0
    out = json.loads((results / "a_row" / "result.json").read_text())
    assert out["measured_before"]["z_max_m"] == pytest.approx(11e-5)
    assert out["measured_before"]["code_version"] == "old"
    assert out["z_max_m"] == pytest.approx(hollow + 1e-5) and out["n_airborne"] == 1
    import pandas as pd
    table = pd.read_csv(results / "results.csv")
    assert table["name"].tolist() == ["b_row", "a_row"]
    assert np.allclose(table["z_max_m"], hollow + 1e-5)
    args = ap.parse_args(["remeasure", str(tmp_path / "missing")])
    assert args.func(args) == 2 and "no such folder" in capsys.readouterr().err


def test_phi_command(capsys, tmp_path):
    pos, rad, L = sc_lattice()
    f = tmp_path / "bed.dump"
    write_dump(f, pos, rad, 10, [(0.0, L), (0.0, L), (0.0, 1e-3)])
    assert run_cli(["phi", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["eq11"]["phi_mean"] == pytest.approx(PI6, rel=1e-12)
    assert out["exact"]["phi_mean"] == pytest.approx(PI6, rel=1e-9)
    assert run_cli(["phi", str(f), "--window", "0.32", "0.38"]) == 0
    assert "Eq. 11" in capsys.readouterr().out
    assert run_cli(["phi", str(tmp_path / "none.dump")]) == 2
    assert capsys.readouterr().err.startswith("powderpack phi: error:")


def test_phi_command_time_series(capsys, tmp_path):
    # a run folder's snapshots: one row per dump, t = step x dt_s of its result.json
    pos, rad, L = sc_lattice()
    box = [(0.0, L), (0.0, L), (0.0, 1e-3)]
    snaps = tmp_path / "run" / "snapshots"
    snaps.mkdir(parents=True)
    (tmp_path / "run" / "result.json").write_text(json.dumps({"dt_s": 2e-10}))
    write_dump(snaps / "snap_000.dump", pos, rad, 0, box)
    flight = pos.copy()
    flight[np.argmax(pos[:, 2])] += [0.0, 0.0, 1e-4]   # one sphere in flight, out of the bed
    write_dump(snaps / "snap_001.dump", flight, rad, 5000, box)
    dumps = [str(snaps / "snap_000.dump"), str(snaps / "snap_001.dump")]
    assert run_cli(["phi", *dumps, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["time_s"] for r in rows] == pytest.approx([0.0, 1e-6], rel=1e-12)
    # the bed is the same simple cubic one in both: pi/6, z_max = 10 layers
    assert [r["eq11"]["phi_mean"] for r in rows] == pytest.approx([PI6, PI6], rel=1e-12)
    assert [r["n_airborne"] for r in rows] == [0, 1]
    assert rows[1]["eq11"]["z_max_m"] == pytest.approx(10 * 2e-5, rel=1e-12)
    assert run_cli(["phi", *dumps, "--dt-s", "1e-9"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 3 and out[2].split()[2] == "0.005"    # 5000 steps x 1 ns, in ms
    assert run_cli(["phi", *dumps, "--dt-s", "0"]) == 2
    assert "--dt-s 0.0" in capsys.readouterr().err
    assert run_cli(["phi", dumps[0], str(tmp_path / "none.dump")]) == 2
    assert "none.dump" in capsys.readouterr().err
