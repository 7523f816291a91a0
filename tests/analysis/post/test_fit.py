"""The Eq. 12 fit (analysis.post.fit): parameters recovered from synthetic data, weights,
the experiment's fit, the fit of a results table (tests/data/results_small.csv), bad input;
the means over seeds, their RMS distance to the experiment and the fits of every set, on
synthetic results tables."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.errors import ParameterError
from analysis.post.fit import (eq12, fit_eq12, fit_experiment, fit_results, fit_sets,
                               read_results, rms_to_experiment, seed_means, seed_sigma)
from analysis.sample.psd import load_samples
from tests.helpers.data import DATA, RESULTS_SMALL, results_table

TRUE = {"phi_inf": 0.64, "C": 1.2, "alpha": 1.1}


def _synthetic(n=20, noise=0.005, seed=20140827):
    d = np.geomspace(4.0, 52.0, n)
    rng = np.random.default_rng(seed)
    phi = eq12(d, TRUE["phi_inf"], TRUE["C"], TRUE["alpha"]) + rng.normal(0.0, noise, n)
    return d, phi


@pytest.mark.parametrize("seed", [20140827, 1, 2])
def test_fit_recovers_parameters_phi_inf_fixed(seed):
    """Phi_inf = 0.64 fixed, C = 1.2, alpha = 1.1, 20 sizes 4-52 um, noise sd 0.005:
    C and alpha within 3 standard uncertainties and within 10 % of the truth."""
    d, phi = _synthetic(seed=seed)
    f = fit_eq12(d, phi)
    assert not f.free_phi_inf and f.phi_inf == 0.64 and f.phi_inf_err == 0.0
    for key in ("C", "alpha"):
        est, err = getattr(f, key), getattr(f, f"{key}_err")
        assert 0 < err < 0.1 * TRUE[key]
        assert abs(est - TRUE[key]) < 3 * err, (key, est, err)
        assert abs(est - TRUE[key]) < 0.1 * TRUE[key]
    # the rms residual estimates the noise (sd 0.005; 18 degrees of freedom)
    assert 0.5 * 0.005 < f.rms < 1.6 * 0.005
    assert f.n == 20 and f.r > 0.99


@pytest.mark.parametrize("seed", [20140827, 1, 2])
def test_fit_recovers_parameters_phi_inf_free(seed):
    """As above with Phi_inf fitted too: all three within 3 sigma and 10 %."""
    d, phi = _synthetic(seed=seed)
    f = fit_eq12(d, phi, free_phi_inf=True)
    assert f.free_phi_inf and f.phi_inf_err > 0
    for key in ("phi_inf", "C", "alpha"):
        est, err = getattr(f, key), getattr(f, f"{key}_err")
        assert abs(est - TRUE[key]) < 3 * err, (key, est, err)
        assert abs(est - TRUE[key]) < 0.1 * TRUE[key]
    assert f.covariance.shape == (3, 3)


def test_fit_noise_free_is_exact():
    """Noise-free data: parameters to 1e-6 relative, r > 0.99 (in fact 1), rms ~ 0."""
    d = np.geomspace(4.0, 52.0, 9)
    phi = eq12(d, **TRUE)
    for free in (False, True):
        f = fit_eq12(d, phi, free_phi_inf=free)
        assert f.r > 0.99
        assert f.rms < 1e-9
        assert f.C == pytest.approx(TRUE["C"], rel=1e-6)
        assert f.alpha == pytest.approx(TRUE["alpha"], rel=1e-6)
        assert f.phi_inf == pytest.approx(TRUE["phi_inf"], rel=1e-6)
        np.testing.assert_allclose(f(d), phi, atol=1e-9)


def test_fit_flags_size_independent_data_as_undetermined():
    """Data with no size dependence (constant 0.45 plus noise of 0.01): with Phi_inf free
    Eq. 12 can only reach them at alpha -> 0, where Phi_inf and C trade one for the other,
    so the fit is flagged undetermined and phi_const is the plain mean, with the standard
    error s/sqrt(n) (to 1e-12; curve_fit's own errors would be 1e5 and more). A fit
    of real Eq. 12 data (and the experiment's, with Phi_inf free: condition ~2e3) stays
    determined; with sigma given phi_const is the 1/sigma^2-weighted mean."""
    rng = np.random.default_rng(7)
    d = np.geomspace(14.0, 52.0, 5)
    phi = 0.45 + 0.01 * rng.standard_normal(d.size)
    f = fit_eq12(d, phi, free_phi_inf=True)
    assert not f.determined and abs(f.alpha) < 0.01
    assert f.phi_const == pytest.approx(phi.mean(), rel=1e-12)
    assert f.phi_const_err == pytest.approx(phi.std(ddof=1) / np.sqrt(d.size), rel=1e-12)
    assert "not determined" in f.describe() and f.as_dict()["determined"] is False
    s = np.array([0.01, 0.01, 0.02, 0.02, 0.04])
    w = fit_eq12(d, phi, sigma=s, free_phi_inf=True, absolute_sigma=True)
    assert w.phi_const == pytest.approx(np.sum(phi / s**2) / np.sum(1 / s**2), rel=1e-12)
    assert w.phi_const_err == pytest.approx(1 / np.sqrt(np.sum(1 / s**2)), rel=1e-12)
    dd, pp = _synthetic()
    assert fit_eq12(dd, pp, free_phi_inf=True).determined
    assert fit_experiment(free_phi_inf=True).determined


def test_fit_flags_a_step_at_the_finest_size():
    """The finest of six sizes at 0.30, the other five flat at 0.46 plus noise of 0.01
    (set III's pattern): with Phi_inf free Eq. 12 reaches them only as a step, alpha ->
    inf, where C and alpha trade one for the other.  The fit is flagged undetermined and
    a step, and phi_const is the plateau: the plain mean of the five coarser points with
    the standard error s/sqrt(5) (to 1e-12), which the fitted Phi_inf matches to 1e-4."""
    rng = np.random.default_rng(7)
    d = np.array([6.03, 13.96, 19.87, 32.83, 44.38, 52.04])
    phi = np.r_[0.30, 0.46 + 0.01 * rng.standard_normal(5)]
    f = fit_eq12(d, phi, free_phi_inf=True)
    assert not f.determined and f.step and f.alpha > 5
    assert f.phi_const == pytest.approx(phi[1:].mean(), rel=1e-12)
    assert f.phi_const_err == pytest.approx(phi[1:].std(ddof=1) / np.sqrt(5), rel=1e-12)
    assert f.phi_inf == pytest.approx(f.phi_const, abs=1e-4)
    assert "a step" in f.describe() and f.as_dict()["step"] is True
    assert not fit_eq12(d[1:], phi[1:], free_phi_inf=True).step   # flat: alpha -> 0


def test_fit_above_fixed_phi_inf_by_a_negative_c():
    """Data on Phi = 0.64 + 0.01 d^0.1, above Phi_inf = 0.64 and rising: the fixed fit finds
    C = -0.01 and alpha = -0.1 (to 1e-6), which Eq. 12 with C > 0 cannot be; it is flagged
    above_phi_inf (not a step) and phi_const is the plain mean above the finest size."""
    d = np.geomspace(4.0, 52.0, 7)
    phi = 0.64 + 0.01 * d ** 0.1
    f = fit_eq12(d, phi)
    assert f.C == pytest.approx(-0.01, rel=1e-6) and f.alpha == pytest.approx(-0.1, rel=1e-6)
    assert f.above_phi_inf and not f.step
    assert f.phi_const == pytest.approx(phi[1:].mean(), rel=1e-12)
    assert "(C < 0): the data above the finest size lie at or above the fixed Phi_inf = 0.64" \
        in f.describe()
    assert not fit_eq12(d, phi, free_phi_inf=True).above_phi_inf


def test_fit_weights():
    """Equal sigma = unweighted estimates; absolute_sigma=True with the true noise gives
    errors close to the chi2-scaled ones (reduced chi2 ~ 1); weights change the fit when
    one point is declared much less certain."""
    d, phi = _synthetic()
    plain = fit_eq12(d, phi)
    same = fit_eq12(d, phi, sigma=np.full(d.size, 0.005))
    assert same.weighted and not plain.weighted
    assert same.C == pytest.approx(plain.C, rel=1e-8)
    assert same.alpha == pytest.approx(plain.alpha, rel=1e-8)
    absolute = fit_eq12(d, phi, sigma=np.full(d.size, 0.005), absolute_sigma=True)
    ratio = absolute.C_err / same.C_err
    assert ratio == pytest.approx(1.0 / np.sqrt(same.chi2_red), rel=1e-6)
    assert 0.5 < same.chi2_red < 2.0
    phi_out = phi.copy()
    phi_out[0] -= 0.1     # an outlier at the smallest size ...
    s = np.full(d.size, 0.005)
    s[0] = 1.0            # ... declared uncertain: the weighted fit nearly ignores it
    w = fit_eq12(d, phi_out, sigma=s)
    u = fit_eq12(d, phi_out)
    assert abs(w.C - plain.C) < 0.2 * abs(u.C - plain.C)


def test_fit_experiment_is_physical():
    """data/samples.csv with Phi_inf = 0.64 fixed: C > 0, alpha > 0, r > 0.9; with
    Phi_inf free: Phi_inf above every measured Phi."""
    f = fit_experiment()
    assert f.n == 9 and f.label == "experiment" and not f.weighted
    assert f.C > 0 and f.alpha > 0 and f.r > 0.9
    assert f.phi_inf == 0.64 and f.phi_inf_err == 0.0
    # Eq. 12 at the smallest and largest sizes brackets the data range
    assert f(3.88) < 0.3 and f(52.04) > 0.5
    g = fit_experiment(free_phi_inf=True)
    assert g.phi_inf > load_samples()["phi_exp"].max()
    assert g.C > 0 and g.alpha > 0 and g.r > 0.9
    assert fit_experiment(exclude=["f"]).n == 8


def test_fit_errors():
    """Fewer than 3 points (4 with Phi_inf free), bad sizes, bad sigma, unknown model."""
    with pytest.raises(ParameterError, match="at least 3 points"):
        fit_eq12([4.0, 10.0], [0.2, 0.4])
    with pytest.raises(ParameterError, match="at least 4 points"):
        fit_eq12([4.0, 10.0, 50.0], [0.2, 0.4, 0.5], free_phi_inf=True)
    with pytest.raises(ParameterError, match="positive"):
        fit_eq12([0.0, 10.0, 50.0], [0.2, 0.4, 0.5])
    with pytest.raises(ParameterError, match="positive"):
        fit_eq12([-4.0, 10.0, 50.0], [0.2, 0.4, 0.5])
    with pytest.raises(ParameterError, match="distinct sizes"):
        fit_eq12([10.0, 10.0, 10.0], [0.2, 0.4, 0.5])
    with pytest.raises(ParameterError, match="sigma"):
        fit_eq12([4.0, 10.0, 50.0], [0.2, 0.4, 0.5], sigma=[0.01, 0.0, 0.01])
    with pytest.raises(ParameterError, match="different lengths"):
        fit_eq12([4.0, 10.0, 50.0], [0.2, 0.4])
    with pytest.raises(ParameterError, match="positive"):
        eq12([-1.0], 0.64, 1.0, 1.0)
    with pytest.raises(ParameterError, match="unknown model"):
        fit_results(RESULTS_SMALL, "hertz")
    df = read_results(RESULTS_SMALL)
    with pytest.raises(ParameterError, match="at least 3 points"):
        fit_results(df[df["sample"] != "a"].iloc[:5], "jkr")   # 2 jkr rows left
    with pytest.raises(ParameterError, match="does not exist"):
        fit_results(DATA / "no_such.csv", "jkr")


def test_fit_results_table():
    """Rows of one model; weighted by phi_std (all > 0); relaxed_only drops the run that
    hit the time limit (sample a, jkr+vdw)."""
    f = fit_results(RESULTS_SMALL, "jkr+vdw")
    assert f.n == 4 and f.weighted and f.label == "jkr+vdw"
    assert f.C > 0 and f.alpha > 0 and f.r > 0.99
    assert fit_results(RESULTS_SMALL, "jkr+vdw", relaxed_only=True).n == 3
    assert not fit_results(RESULTS_SMALL, "jkr", use_sigma=False).weighted
    df = pd.read_csv(RESULTS_SMALL)
    df.loc[df["model"] == "none", "phi_std"] = np.nan   # e.g. n_sub = 1: no sigma
    assert not fit_results(df, "none").weighted
    d = fit_results(RESULTS_SMALL, "jkr").as_dict()
    for key in ("phi_inf", "phi_inf_err", "C", "C_err", "alpha", "alpha_err", "r", "rms", "n"):
        assert key in d
    json.dumps(d)


def test_seed_means_mean_and_standard_error():
    """Seeds 0.50, 0.52, 0.54 of one cell: mean 0.52, standard error 0.02 / sqrt(3)
    = 0.011547 (to 1e-12); a cell of one seed has no standard error; a run that did not
    relax marks its cell; cells come in the order of MODELS, sizes ascending."""
    df = results_table({"jkr+vdw": {"i": [0.50, 0.52, 0.54], "e": [0.44]},
                        "none": {"e": [0.66, 0.68]}})
    df.loc[df["name"] == "e_none_s2", "relaxed"] = False
    cells = seed_means(df)
    assert list(zip(cells["model"], cells["sample"])) == [("none", "e"), ("jkr+vdw", "e"),
                                                          ("jkr+vdw", "i")]
    i = cells.iloc[2]
    assert i["phi"] == pytest.approx(0.52, abs=1e-12)
    assert i["phi_sem"] == pytest.approx(0.02 / np.sqrt(3), abs=1e-12)
    assert i["phi_sem"] == pytest.approx(0.011547, abs=1e-6)
    assert i["n_seeds"] == 3 and i["mean_d_um"] == pytest.approx(52.04)
    assert np.isnan(cells.iloc[1]["phi_sem"]) and cells.iloc[1]["n_seeds"] == 1
    assert cells.iloc[1]["phi_std_sub"] == pytest.approx(0.01)
    assert cells["relaxed"].tolist() == [False, True, True]


def test_rms_to_experiment():
    """Set III = experiment + 0.01 at every sample (two seeds, +0.005 and +0.015): RMS
    0.01 to 1e-12 over the 9 samples; set I 0.03 below at a and b only: RMS 0.03 over
    2 samples; a run of an unpublished sample counts for neither."""
    exp = load_samples()["phi_exp"]
    df = results_table({"jkr+vdw": {s: [p + 0.005, p + 0.015] for s, p in exp.items()},
                        "none": {"a": [exp["a"] - 0.03], "b": [exp["b"] - 0.03]}})
    extra = df.iloc[:1].assign(sample="psd_x", phi_mean=0.9)
    rms = rms_to_experiment(seed_means(pd.concat([df, extra])), load_samples())
    assert rms.loc["jkr+vdw", "rms"] == pytest.approx(0.01, abs=1e-12)
    assert rms.loc["jkr+vdw", "n_samples"] == 9
    assert rms.loc["none", "rms"] == pytest.approx(0.03, abs=1e-12)
    assert rms.loc["none", "n_samples"] == 2


def test_fit_sets_free_fit_recovers_exact_eq12():
    """A results table whose set III lies exactly on Eq. 12 (Phi_inf = 0.64, C = 1.2,
    alpha = 1.1) at the nine published sizes: the free fit of fit_sets recovers Phi_inf,
    C and alpha to 1e-6; the fixed fit C and alpha; the experiment is fitted both ways;
    set II with three samples gets its fixed fit and, for the free one, the
    ParameterError that says why."""
    d = load_samples()["mean_d_um"]
    phi = eq12(d.to_numpy(float), **TRUE)
    df = results_table({"jkr+vdw": {s: [p] for s, p in zip(d.index, phi)},
                        "jkr": {"d": [0.45], "g": [0.47], "i": [0.48]}})
    fits = fit_sets(df)
    assert list(fits) == [("experiment", False), ("experiment", True), ("jkr", False),
                          ("jkr", True), ("jkr+vdw", False), ("jkr+vdw", True)]
    free = fits["jkr+vdw", True]
    assert free.free_phi_inf and free.n == 9
    for key in ("phi_inf", "C", "alpha"):
        assert getattr(free, key) == pytest.approx(TRUE[key], abs=1e-6), key
    fixed = fits["jkr+vdw", False]
    assert fixed.C == pytest.approx(TRUE["C"], abs=1e-6)
    assert fixed.alpha == pytest.approx(TRUE["alpha"], abs=1e-6)
    assert fits["experiment", True].free_phi_inf and not fits["experiment", False].free_phi_inf
    assert fits["jkr", False].n == 3
    assert isinstance(fits["jkr", True], ParameterError)
    assert "at least 4 points" in str(fits["jkr", True])
    assert list(fit_sets(None)) == [("experiment", False), ("experiment", True)]


def _seeded_table(delta, singles):
    """Set III on Eq. 12 (TRUE): samples with two seeds at Phi +- delta (mean on the curve,
    SD delta sqrt(2)) and samples with one seed on the curve."""
    d = load_samples()["mean_d_um"]
    phi = {s: eq12(float(d[s]), **TRUE) for s in d.index}
    by_sample = {s: [phi[s] - dl, phi[s] + dl] for s, dl in delta.items()}
    by_sample.update({s: [phi[s]] for s in singles})
    return results_table({"jkr+vdw": by_sample}), d


def test_seed_sigma_rule():
    """Seeds at Phi +- delta have SD delta sqrt(2); the pooled SD sqrt(sum (n-1) s^2 /
    sum (n-1)) over e, g, i is sqrt(2 (0.01^2 + 0.02^2 + 0.03^2) / 3) = 0.030551, and every
    sample's sigma is that over sqrt(n): 0.021602 for two seeds, 0.030551 for one; with
    per_sample the seeded ones keep their own standard error delta.  The sigmas are
    absolute.  Without seed scatter the sub-box spread is a relative weight, without it
    none."""
    delta = {"e": 0.01, "g": 0.02, "i": 0.03}
    df, _ = _seeded_table(delta, ["a", "c"])
    cells = seed_means(df)
    pooled = np.sqrt(2 * (0.01**2 + 0.02**2 + 0.03**2) / 3)
    sigma, absolute, how = seed_sigma(cells)
    by = dict(zip(cells["sample"], sigma))
    assert absolute and "pooled seed SD 0.0306" in how
    for s in delta:
        assert by[s] == pytest.approx(pooled / np.sqrt(2), rel=1e-9)
    assert by["a"] == pytest.approx(pooled, rel=1e-9) and by["c"] == pytest.approx(0.030551, abs=1e-6)
    own = dict(zip(cells["sample"], seed_sigma(cells, per_sample=True)[0]))
    for s, dl in delta.items():
        assert own[s] == pytest.approx(dl, rel=1e-9)
    assert own["a"] == pytest.approx(pooled, rel=1e-9)
    one = seed_means(results_table({"jkr+vdw": {"a": [0.2], "c": [0.3]}}, phi_std=0.02))
    sigma, absolute, how = seed_sigma(one)
    assert not absolute and np.allclose(sigma, 0.02) and "sub-box" in how
    assert seed_sigma(one.assign(phi_std_sub=np.nan))[0] is None


@pytest.mark.parametrize("free, per_sample", [(False, False), (True, False), (False, True)])
def test_seed_weighted_fit_errors_are_the_closed_form(free, per_sample):
    """Seed means exactly on Eq. 12 (Phi_inf 0.64, C 1.2, alpha 1.1) at the nine published
    sizes, seeds +- delta on five samples, one seed on four: the fit returns the true
    parameters (to 1e-6) and, its sigmas being absolute, the covariance (J^T W J)^-1 of the
    linearised least squares, with J the analytic derivatives of Eq. 12 at the truth,
    dPhi/dPhi_inf = 1, dPhi/dC = -d^-alpha, dPhi/dalpha = C d^-alpha ln d, and
    W = 1/sigma^2 of the seed rule (pooled SD sqrt(2 mean(delta^2)) over sqrt(n); with
    per_sample delta on the seeded samples), to 1e-5."""
    delta = {"a": 0.004, "c": 0.006, "e": 0.01, "g": 0.008, "i": 0.012}
    singles = ["b", "d", "f", "h"]
    df, d = _seeded_table(delta, singles)
    f = fit_results(df, "jkr+vdw", free_phi_inf=free, per_sample=per_sample)
    assert f.weighted and f.absolute_sigma and "pooled" in f.weighting
    for key in ("C", "alpha") + (("phi_inf",) if free else ()):
        assert getattr(f, key) == pytest.approx(TRUE[key], rel=1e-6), key
    pooled = np.sqrt(2 * np.mean(np.square(list(delta.values()))))
    sig = {k: (dl if per_sample else pooled / np.sqrt(2)) for k, dl in delta.items()}
    sig.update({k: pooled for k in singles})
    x = d.to_numpy(float)
    s = np.array([sig[k] for k in d.index])
    power = x ** -TRUE["alpha"]
    cols = [-power, TRUE["C"] * power * np.log(x)]
    J = np.column_stack(([np.ones_like(x)] if free else []) + cols)
    cov = np.linalg.inv(J.T @ (J / s[:, None] ** 2))
    np.testing.assert_allclose(f.covariance, cov, rtol=1e-5)
    assert f.alpha_err == pytest.approx(np.sqrt(cov[-1, -1]), rel=1e-5)


@pytest.mark.slow
def test_seed_weighted_fit_errors_cover_the_truth():
    """Known noise: 200 synthetic tables, three seeds of SD 0.016 (finest) to 0.004
    (coarsest) on each of the nine published sizes about Eq. 12 (TRUE, Phi_inf fixed).
    With the pooled seed SD, about 68 % of the intervals alpha +- alpha_err and
    C +- C_err hold the truth (200 draws: 0.55-0.80; the binomial SD is 0.033) and the
    pulls have mean ~ 0 (within +-0.25); with each sample's own SD of three seeds the
    errors are too small and fewer than half hold it, the reason for the pooled rule."""
    rng = np.random.default_rng(49)
    d = load_samples()["mean_d_um"]
    true = eq12(d.to_numpy(float), **TRUE)
    sd = np.interp(d.to_numpy(float), [3.9, 52.0], [0.016, 0.004])
    pulls = {False: [], True: []}
    for _ in range(200):
        by = {s: list(p + sd_k * rng.standard_normal(3))
              for s, p, sd_k in zip(d.index, true, sd)}
        df = results_table({"jkr+vdw": by})
        for per_sample in pulls:
            f = fit_results(df, "jkr+vdw", per_sample=per_sample)
            pulls[per_sample].append(((f.alpha - TRUE["alpha"]) / f.alpha_err,
                                      (f.C - TRUE["C"]) / f.C_err))
    pooled, own = np.array(pulls[False]), np.array(pulls[True])
    covered = (np.abs(pooled) < 1).mean(axis=0)
    assert np.all((covered > 0.55) & (covered < 0.80)), covered
    assert np.all(np.abs(pooled.mean(axis=0)) < 0.25), pooled.mean(axis=0)
    assert np.all((np.abs(own) < 1).mean(axis=0) < 0.5)
