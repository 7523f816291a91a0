"""Reconstruction of a published sample's distribution from its four numbers (d1, d50, d99
and <d>): the log-S_B fit, the two-fraction blend, and how well a fit meets the numbers."""
from __future__ import annotations

import functools
import math

import numpy as np
import pandas as pd
from scipy import optimize, special

from analysis.errors import ParameterError, plain
from analysis.sample.psd.families import (PSD, UM, Z_MAX, Z_QUANT, LogJohnsonSB, TwoFractions,
                                          composite_gauss_legendre)
from analysis.sample.psd.tables import load_samples


_GAP_MIN, _GAP_LO_MAX, _GAP_HI_MAX = 1e-6, math.log(100.0), math.log(10.0)


# PSD shapes a run can ask for: "exact" meets the four published numbers (the fit may be
# U-shaped, see the module notes); "unimodal" forbids the U (delta >= 1/sqrt(2)) and
# misses <d> by 0.5-3.3 %.
PSD_SHAPES = {"exact": {}, "unimodal": {"delta_min": 1.0 / math.sqrt(2.0)}}


def shape_options(shape: str) -> dict:
    """fit_psd options of a named PSD shape (``PSD_SHAPES``); ParameterError if unknown."""
    if shape not in PSD_SHAPES:
        raise ParameterError(f"psd shape {shape!r} is not one of {', '.join(PSD_SHAPES)}")
    return dict(PSD_SHAPES[shape])


@functools.lru_cache(maxsize=64)
def _fit_log_sb(d1, d50, d99, mean, weights=(1.0, 1.0, 1.0, 1.0), delta_min=0.02):
    """Least-squares log-S_B fit; returns (gamma, delta, ln_dmin, ln_dmax, cost)."""
    target = np.log([d1, d50, d99, mean])
    wts = np.sqrt(np.asarray(weights, dtype=float))
    x1, x99 = target[0], target[2]
    z_q, w_q = composite_gauss_legendre(-Z_MAX, Z_MAX)
    phi_w = w_q * np.exp(-0.5 * z_q * z_q) / math.sqrt(2 * math.pi)

    def unpack(p):
        gamma, ln_delta, ln_a, ln_b = p
        return gamma, math.exp(ln_delta), x1 - math.exp(ln_a), x99 + math.exp(ln_b)

    def residuals(p):
        gamma, delta, lo, hi = unpack(p)
        lam = hi - lo
        xq = lo + lam * special.expit((Z_QUANT - gamma) / delta)
        m = np.sum(phi_w * np.exp(lo + lam * special.expit((z_q - gamma) / delta)))
        return wts * (np.concatenate((xq, [math.log(m)])) - target)

    def start(frac_a, frac_b):
        # support gaps as fractions of the ln(d99/d1) span; gamma, delta from d1 and d99
        span = x99 - x1
        lo, hi = x1 - frac_a * span, x99 + frac_b * span
        L = np.log((target[:3] - lo) / (hi - target[:3]))
        delta = (Z_QUANT[2] - Z_QUANT[0]) / (L[2] - L[0])
        gamma = Z_QUANT[0] - delta * L[0]
        return np.array([gamma, math.log(delta), math.log(frac_a * span),
                         math.log(frac_b * span)])

    lower = [-60.0, math.log(delta_min), math.log(_GAP_MIN), math.log(_GAP_MIN)]
    upper = [60.0, math.log(50.0), math.log(_GAP_LO_MAX), math.log(_GAP_HI_MAX)]
    best = None
    for fa in (0.003, 0.03, 0.3):
        for fb in (0.003, 0.03, 0.3):
            p0 = np.clip(start(fa, fb), np.array(lower) + 1e-9, np.array(upper) - 1e-9)
            sol = optimize.least_squares(residuals, p0, bounds=(lower, upper), method="trf",
                                         x_scale=1.0, xtol=1e-15, ftol=1e-15, gtol=1e-15,
                                         max_nfev=2000)
            if best is None or sol.cost < best.cost:
                best = sol
            if best.cost < 1e-24:
                break
        if best.cost < 1e-24:
            break
    gamma, delta, lo, hi = unpack(best.x)
    return gamma, delta, lo, hi, float(best.cost)


def fit_psd(d1_m, d50_m, d99_m, mean_d_m, d_cut_m=None, d_upper_m=None, label="",
            weights=(1.0, 1.0, 1.0, 1.0), delta_min=0.02):
    """Fit the log-S_B distribution to published ``d1, d50, d99`` and ``<d>``.

    Parameters
    ----------
    d1_m, d50_m, d99_m : float
        Quantiles of Q3 at 1, 50 and 99 % mass, m (``d1 < d50 < d99``).
    mean_d_m : float
        Volume-weighted mean ``integral d q3 dd``, m.
    d_cut_m : float or None
        Lower truncation; None or 0: untruncated.
    d_upper_m : float or None
        Optional upper truncation.
    label : str
        Name carried by the result.
    weights : sequence of 4 floats
        Weights of the squared log-errors of d1, d50, d99, <d> in the objective.
    delta_min : float
        Lower bound of the shape parameter ``delta``.  The default 0.02 leaves the fit
        free; ``delta_min = 1/sqrt(2)`` forbids the U-shaped (bimodal) solutions at the
        price of missing ``<d>`` (see the module docstring).

    Returns
    -------
    PSD
        See the module docstring for the family and the objective; the reproduction
        of the four numbers is reported by :func:`psd_summary`.
    """
    vals = {"d1_m": d1_m, "d50_m": d50_m, "d99_m": d99_m, "mean_d_m": mean_d_m}
    for name, v in vals.items():
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(f"{label or 'PSD'}: {name}={plain(v)!r} must be a positive number")
    if not d1_m < d50_m < d99_m:
        raise ParameterError(f"{label or 'PSD'}: need d1 < d50 < d99, got "
                             f"{d1_m / UM:.4g}, {d50_m / UM:.4g}, {d99_m / UM:.4g} um")
    if not d1_m < mean_d_m < d99_m:
        raise ParameterError(f"{label or 'PSD'}: <d>={mean_d_m / UM:.4g} um must lie "
                             f"between d1 and d99")
    if not (len(weights) == 4 and all(np.isfinite(w) and w >= 0 for w in weights)
            and sum(weights) > 0):
        raise ParameterError(f"weights={weights!r} must be 4 non-negative numbers")
    if not (np.isfinite(delta_min) and 0 < delta_min < 50):
        raise ParameterError(f"delta_min={delta_min!r} must lie in (0, 50)")
    gamma, delta, lo, hi, _ = _fit_log_sb(float(d1_m), float(d50_m), float(d99_m),
                                          float(mean_d_m), tuple(map(float, weights)),
                                          float(delta_min))
    base = LogJohnsonSB(gamma, delta, lo, hi)
    return PSD(base, d_cut_m, d_upper_m, label=label, published=vals)


# the fines fraction of a two-fraction blend: a bell (gamma 0, delta 1) in ln d centred on
# d1, of ln half-width FINES_HALF_WIDTH (d1/2.1 to 2.1 d1)
FINES_HALF_WIDTH = 0.75
RECONSTRUCTION_TOLERANCE = 0.01    # a fit missing a published number by more is not used


@functools.lru_cache(maxsize=16)
def _fit_two_fractions(d1, d50, d99, mean):
    """(fines weight, fines base, coarse base) of the blend that meets d1, d50, d99 and <d>
    with the least U-shaped coarse fraction (largest delta): SLSQP on (logit w, gamma,
    ln delta, support gaps) with the four numbers as equality constraints."""
    fines = LogJohnsonSB(0.0, 1.0, math.log(d1) - FINES_HALF_WIDTH, math.log(d1) + FINES_HALF_WIDTH)
    fines_mean = fines.partial_mean(*fines.support)
    grid = np.linspace(math.log(fines.support[0]), math.log(d99) + 1.0, 20001)
    target = np.log([d1, d50, d99, mean])

    def unpack(p):
        coarse = LogJohnsonSB(p[1], math.exp(p[2]), math.log(d1) + math.exp(p[3]),
                               math.log(d99) + math.exp(p[4]))
        return special.expit(p[0]), coarse

    def misses(p):
        w, coarse = unpack(p)
        cdf = w * fines.cdf(np.exp(grid)) + (1.0 - w) * coarse.cdf(np.exp(grid))
        q = np.interp([0.01, 0.5, 0.99], cdf, grid)
        m = w * fines_mean + (1.0 - w) * coarse.partial_mean(*coarse.support)
        return np.append(q, math.log(m)) - target

    p0 = [special.logit(0.02), 0.5, math.log(0.4), math.log(math.log(d50 / d1)), math.log(0.02)]
    sol = optimize.minimize(lambda p: -p[2], p0, method="SLSQP",
                            constraints=[{"type": "eq", "fun": misses}],
                            options={"maxiter": 500, "ftol": 1e-14})
    w, coarse = unpack(sol.x)
    return w, fines, coarse


def fit_two_fractions(d1_m, d50_m, d99_m, mean_d_m, d_cut_m=None, d_upper_m=None, label=""):
    """A blend of a fines fraction and a coarse fraction that meets all four published
    numbers, for samples no single log-S_B can (sample f: d1 far below d50 and <d> above
    it).

    Q3 = w Q3_f + (1 - w) Q3_c: the fines a bell in ln d centred on d1 (gamma 0, delta 1,
    ln half-width FINES_HALF_WIDTH), the coarse fraction a log-S_B. Five unknowns (w and
    the coarse fraction's four) meet the four numbers; of that one-parameter family the
    fit takes the coarse fraction closest to single-peaked (largest delta). For f: w =
    2.0 %, coarse delta 0.44 on 20.3-45.5 um, the four numbers to 1e-7 (the grid of the
    inverse).

    Parameters and result as for :func:`fit_psd`.
    """
    w, fines, coarse = _fit_two_fractions(float(d1_m), float(d50_m), float(d99_m), float(mean_d_m))
    vals = {"d1_m": d1_m, "d50_m": d50_m, "d99_m": d99_m, "mean_d_m": mean_d_m}
    return PSD(TwoFractions(w, fines, coarse), d_cut_m, d_upper_m, label=label, published=vals)


def _largest_miss(psd: PSD) -> float:
    """Largest relative miss of the untruncated PSD on d1, d50, d99 and <d>."""
    full = psd.untruncated()
    got = np.append(full.quantile([0.01, 0.5, 0.99]), full.mean_d_m)
    want = np.array([psd.published[k] for k in ("d1_m", "d50_m", "d99_m", "mean_d_m")])
    return float(np.max(np.abs(got / want - 1.0)))


def reconstruct(sample: str, d_cut_m: float | None = None, d_upper_m: float | None = None,
                samples: pd.DataFrame | None = None, **fit_options) -> PSD:
    """Reconstructed q3 of a published sample, truncated at its ``d1`` by default.

    Parameters
    ----------
    sample : str
        Sample letter, ``'a'`` ... ``'i'``.
    d_cut_m : float or None
        Lower truncation, m.  None (default): the published ``d1`` (drops ~1 % of the
        mass); 0: untruncated.
    d_upper_m : float or None
        Optional upper truncation, m (default none; the fitted support is bounded).
    samples : DataFrame or None
        Table as from :func:`load_samples`; default ``data/samples.csv``.
    **fit_options
        ``weights``, ``delta_min``: passed to :func:`fit_psd`.

    Returns
    -------
    PSD
    """
    table = load_samples() if samples is None else samples
    key = str(sample).strip()
    if key not in table.index:
        raise ParameterError(f"unknown sample {sample!r}; known samples: "
                             f"{', '.join(map(str, table.index))}")
    row = table.loc[key]
    d1 = row["d1_3_um"] * UM
    cut = d1 if d_cut_m is None else d_cut_m
    numbers = (d1, row["d50_3_um"] * UM, row["d99_3_um"] * UM, row["mean_d_um"] * UM)
    psd = fit_psd(*numbers, d_cut_m=cut, d_upper_m=d_upper_m, label=key, **fit_options)
    if fit_options or _largest_miss(psd) <= RECONSTRUCTION_TOLERANCE:
        return psd
    # the "exact" shape must meet the numbers: a blend of two fractions does (sample f)
    return fit_two_fractions(*numbers, d_cut_m=cut, d_upper_m=d_upper_m, label=key)


def psd_summary(psd: PSD, published: dict | None = None) -> dict:
    """How well a PSD reproduces the published numbers, and its truncation.

    Parameters
    ----------
    psd : PSD
        Truncated or not; the quantiles and the mean are of the *untruncated*
        distribution (those are what the published numbers describe).
    published : dict, optional
        ``{'d1_m', 'd50_m', 'd99_m', 'mean_d_m'}`` in metres; default ``psd.published``.

    Returns
    -------
    dict
        ``label, family, params, d1_um, d50_um, d99_um, mean_d_um`` (reconstructed),
        ``published_d1_um, ...`` and ``rel_err_d1, rel_err_d50, rel_err_d99,
        rel_err_mean_d`` (None without published values), ``d_cut_um`` (lower truncation,
        None if untruncated), ``d_upper_um``, ``lost_mass_fraction`` and
        ``truncated_mean_d_um`` (the ``<d>`` of the truncated distribution that is
        actually sampled).
    """
    full = psd.untruncated()
    recon = {
        "d1": float(full.quantile(0.01)),
        "d50": float(full.quantile(0.50)),
        "d99": float(full.quantile(0.99)),
        "mean_d": full.mean_d_m,
    }
    pub = psd.published if published is None else published
    out = {"label": psd.label, "family": psd.family,
           "params": {k: float(v) for k, v in psd.params.items()}}
    for key, val in recon.items():
        out[f"{key}_um"] = val / UM
    for key, val in recon.items():
        p = None if pub is None else pub.get(f"{key}_m")
        out[f"published_{key}_um"] = None if p is None else p / UM
        out[f"rel_err_{key}"] = None if p is None else (val - p) / p
    out["d_cut_um"] = None if psd.d_cut_m is None else psd.d_cut_m / UM
    out["d_upper_um"] = None if psd.d_upper_m is None else psd.d_upper_m / UM
    out["lost_mass_fraction"] = psd.lost_mass_fraction
    out["truncated_mean_d_um"] = psd.mean_d_m / UM
    return out
