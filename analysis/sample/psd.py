"""Particle-size distributions (PSD) of the glass powders: reconstruction and sampling.

STUDY.md ("Deposition protocol") requires the particle sizes of each simulated bed to be
drawn so that the *mass* fraction of each size follows the sample's volume density
``q3(d)``.  Only four numbers per sample are published (``data/samples.csv``): the
quantiles ``d1``, ``d50``, ``d99`` of ``Q3`` and the volume-weighted mean
``<d> = integral d q3(d) dd`` (the D[4,3] of laser diffraction).  This module

* fits a four-parameter distribution to those four numbers (:func:`reconstruct`,
  :func:`fit_psd`) and reports how well it reproduces them (:func:`psd_summary`);
* reads a user's tabulated PSD (:func:`psd_from_table`, :func:`read_psd_csv`);
* truncates the fine tail (:meth:`PSD.truncated`), because the number density
  ``q3(d)/d^3`` makes the finest particles dominate the particle count and the time step;
* draws particle diameters whose mass fractions follow ``q3`` (:func:`sample_diameters`).

Distribution family
-------------------
The reconstruction is a Johnson S_B distribution on ``x = ln d`` ("log-S_B")::

    u = (ln d - ln d_min) / (ln d_max - ln d_min)  in (0, 1)
    z = gamma + delta * ln(u / (1 - u))  ~  N(0, 1)          Q3(d) = Phi(z)

with parameters ``gamma``, ``delta > 0`` and the support ``d_min < d < d_max``.  Why:

* four parameters for four numbers: location/scale of the support plus two shape
  parameters (skewness and *tail weight*, from bell-shaped to U-shaped);
* the quantiles are closed form, ``d_p = exp(ln d_min + lambda expit((z_p - gamma)/delta))``,
  so three of the four conditions are analytic;
* bounded support: all moments exist (``<d>`` is finite) and no giant particles are
  generated.  The unbounded Johnson S_U on ``ln d`` (the other obvious choice) has an
  *infinite* ``<d>`` (its tails in ``ln d`` are exponential in ``z``, so ``E[d]``
  diverges) and cannot match a finite mean at all;
* the published means demand it: for every sample ``<d>`` exceeds the log-normal value
  implied by ``d1``, ``d99`` *and even* the mean of a distribution uniform in ``ln d`` on
  ``[d1, d99]`` (e.g. sample i: log-normal 48.5 um, log-uniform 49.3 um, published
  52.0 um).  A distribution confined to about ``[d1, d99]`` can only reach that mean with
  more weight near both ends than a uniform one (``delta < 1/sqrt(2)`` at ``gamma ~ 0``):
  the fitted ``q3`` is U-shaped in ``ln d`` (the alternative, an extended coarse tail
  carrying 1 % of the mass at several hundred micrometres, would put particles as large
  as the whole simulation box into it).  Eight samples (a-e, g-i) are reproduced to
  machine precision (relative errors < 1e-14).  Caveat: for the narrow samples the U is extreme; within
  2 % of ``d1`` and of ``d99`` lie 10-28 % of the mass for c, d, e, g, i (1-5 % for a, b,
  h), i.e. these reconstructions are close to a mixture of two narrow fractions at ``d1``
  and ``d99`` on a flat background.  ``delta_min=1/sqrt(2)`` in :func:`fit_psd` forbids
  the U shape; then ``<d>`` is missed by 0.5 % (a) to 3.3 % (g, i) and ``d50`` by
  0.3-2.3 %.
* Sample f (``d1`` = 2.87 um far below ``d50`` = 24.47 um, yet ``<d>`` = 27.21 um above
  ``d50``) is not met by this family: its best fit misses d50 by 5.6 % and <d> by 7.0 %
  (a left-skewed bell with ``d_min`` at its bound ``d1/100``). With 49 % of the mass
  spread evenly between d1 and d50 the mean cannot exceed about 24.5 um; it needs the
  mass below d50 close to d50 and a small fines fraction far below it, i.e. a blend of
  two fractions (:func:`fit_two_fractions`): 2.0 % fines in a bell centred on d1 and a
  U-shaped log-S_B coarse fraction on 20.3-45.5 um (delta 0.44, the largest delta that
  meets the numbers), exact to 1e-7. :func:`reconstruct` uses the blend for any sample
  whose single fit misses a published number by more than 1 % (only f).

Fitting minimises the sum of squared ``ln(reconstructed / published)`` of the four
numbers (bounded trust-region least squares, a few deterministic starts).

Truncation
----------
Below ``d1`` the reconstruction is constrained only by the 1 % of mass it must hold, so
the default truncation is at the published ``d1``: the sample keeps ``d >= d1`` and is
renormalised, which drops 1 % of the mass (``lost_mass_fraction`` reports the exact
value of the fit).  The fitted support is bounded above, so no upper cut is needed; an
optional ``d_upper_m`` exists (e.g. the 99.9 % quantile).  All cuts are relative to the
untruncated distribution.

Units: metres inside; micrometres only at the user-facing edges (``*_um`` arguments and
dictionary keys, CSV files, the command line).
"""
from __future__ import annotations

import csv
import functools
import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import optimize, special

from analysis.errors import ParameterError, plain
from analysis.paths import SAMPLES_CSV

UM = 1e-6
"""One micrometre in metres."""

SAMPLE_COLUMNS = ("d1_3_um", "d50_3_um", "d99_3_um", "mean_d_um", "phi_exp")
_P_QUANT = np.array([0.01, 0.50, 0.99])
_Z_QUANT = special.ndtri(_P_QUANT)
_Z_MAX = 9.0  # |z| beyond which the normal density (< 1e-18) is neglected in quadrature

# composite Gauss-Legendre rule on [-1, 1]: nodes/weights of one 16-point panel
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


def _composite_gl(a, b, n_panels=96):
    """Nodes and weights of a composite 16-point Gauss-Legendre rule on [a, b]."""
    edges = np.linspace(a, b, n_panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    nodes = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
    weights = (half[:, None] * _GL_W[None, :]).ravel()
    return nodes, weights


# ---------------------------------------------------------------------------
# published samples
# ---------------------------------------------------------------------------
def load_samples(path: str | Path = SAMPLES_CSV) -> pd.DataFrame:
    """Read the published sample table (``data/samples.csv``).

    Parameters
    ----------
    path : str or Path
        CSV with a ``sample`` column and the columns ``d1_3_um, d50_3_um, d99_3_um,
        mean_d_um, phi_exp`` (diameters in micrometres); lines starting with ``#``
        are comments.

    Returns
    -------
    pandas.DataFrame
        Indexed by the sample letter, one row per sample, the five columns as floats.

    Raises
    ------
    ParameterError
        If the file lacks a column or holds a non-numeric or non-positive diameter.
    """
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ParameterError(f"{path}: cannot read sample table ({exc})") from None
    df.columns = [str(c).strip() for c in df.columns]
    missing = [c for c in ("sample",) + SAMPLE_COLUMNS if c not in df.columns]
    if missing:
        raise ParameterError(f"{path}: missing column(s) {', '.join(missing)}")
    df["sample"] = df["sample"].astype(str).str.strip()
    df = df.set_index("sample")[list(SAMPLE_COLUMNS)]
    for col in SAMPLE_COLUMNS:
        values = pd.to_numeric(df[col], errors="coerce")
        bad = ~np.isfinite(values.to_numpy(float))
        if col != "phi_exp":
            bad |= ~(values.to_numpy(float) > 0)
        if bad.any():
            s = df.index[np.argmax(bad)]
            raise ParameterError(
                f"{path}: sample {plain(s)!r}: {col}={plain(df.loc[s, col])!r} must be a positive number"
            )
        df[col] = values.astype(float)
    return df


# ---------------------------------------------------------------------------
# distribution bases (untruncated), diameters in metres
# ---------------------------------------------------------------------------
class _LogJohnsonSB:
    """Johnson S_B distribution of ``ln d`` on ``(d_min, d_max)`` (mass distribution Q3)."""

    family = "log-Johnson-SB"

    def __init__(self, gamma, delta, ln_dmin, ln_dmax):
        self.gamma = float(gamma)
        self.delta = float(delta)
        self.ln_dmin = float(ln_dmin)
        self.ln_dmax = float(ln_dmax)
        self.lam = self.ln_dmax - self.ln_dmin

    @property
    def support(self):
        return math.exp(self.ln_dmin), math.exp(self.ln_dmax)

    @property
    def params(self):
        lo, hi = self.support
        return {"gamma": self.gamma, "delta": self.delta, "d_min_m": lo, "d_max_m": hi}

    def _z(self, d):
        x = np.log(np.asarray(d, dtype=float))
        with np.errstate(divide="ignore", invalid="ignore"):
            logit = np.log(x - self.ln_dmin) - np.log(self.ln_dmax - x)
        return self.gamma + self.delta * logit

    def cdf(self, d):
        d = np.asarray(d, dtype=float)
        lo, hi = self.support
        with np.errstate(invalid="ignore"):
            out = special.ndtr(self._z(np.clip(d, lo, hi)))
        return np.where(d <= lo, 0.0, np.where(d >= hi, 1.0, out))

    def pdf(self, d):
        d = np.asarray(d, dtype=float)
        lo, hi = self.support
        inside = (d > lo) & (d < hi)
        dc = np.where(inside, d, math.sqrt(lo * hi))
        x = np.log(dc)
        u = (x - self.ln_dmin) / self.lam
        z = self._z(dc)
        dens = np.exp(-0.5 * z * z) / math.sqrt(2 * math.pi) * self.delta / (
            self.lam * u * (1.0 - u) * dc
        )
        return np.where(inside, dens, 0.0)

    def ppf(self, p):
        p = np.asarray(p, dtype=float)
        u = special.expit((special.ndtri(p) - self.gamma) / self.delta)
        return np.exp(self.ln_dmin + self.lam * u)

    def _d_of_z(self, z):
        return np.exp(self.ln_dmin + self.lam * special.expit((z - self.gamma) / self.delta))

    def partial_mean(self, d_lo, d_hi):
        """``integral_{d_lo}^{d_hi} d q3(d) dd`` in metres (Gauss-Legendre in z)."""
        z_lo = float(np.clip(special.ndtri(self.cdf(d_lo)), -_Z_MAX, _Z_MAX))
        z_hi = float(np.clip(special.ndtri(self.cdf(d_hi)), -_Z_MAX, _Z_MAX))
        if z_hi <= z_lo:
            return 0.0
        z, w = _composite_gl(z_lo, z_hi)
        return float(np.sum(w * self._d_of_z(z) * np.exp(-0.5 * z * z)) / math.sqrt(2 * math.pi))


class _PiecewiseLinearQ3:
    """Tabulated cumulative mass distribution, linear in d between the nodes."""

    family = "tabulated (piecewise-linear Q3)"

    def __init__(self, d_m, Q3):
        self.d = np.asarray(d_m, dtype=float)
        self.Q = np.asarray(Q3, dtype=float)
        first = np.searchsorted(self.Q, 0.0, side="right") - 1  # last node with Q = 0
        last = np.searchsorted(self.Q, 1.0, side="left")  # first node with Q = 1
        self._lo = float(self.d[max(first, 0)])
        self._hi = float(self.d[min(last, self.d.size - 1)])

    @property
    def support(self):
        return self._lo, self._hi

    @property
    def params(self):
        return {"n_nodes": int(self.d.size), "d_min_m": self._lo, "d_max_m": self._hi}

    def cdf(self, d):
        return np.interp(np.asarray(d, dtype=float), self.d, self.Q, left=0.0, right=1.0)

    def pdf(self, d):
        d = np.asarray(d, dtype=float)
        slope = np.diff(self.Q) / np.diff(self.d)
        k = np.clip(np.searchsorted(self.d, d, side="right") - 1, 0, slope.size - 1)
        inside = (d >= self.d[0]) & (d < self.d[-1])
        return np.where(inside, slope[k], 0.0)

    def ppf(self, p):
        p = np.asarray(p, dtype=float)
        n = self.d.size
        k = np.clip(np.searchsorted(self.Q, p, side="left"), 1, n - 1)
        q0, q1 = self.Q[k - 1], self.Q[k]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(q1 > q0, (p - q0) / (q1 - q0), 0.0)
        out = self.d[k - 1] + np.clip(t, 0.0, 1.0) * (self.d[k] - self.d[k - 1])
        return np.where(p <= 0.0, self._lo, out)

    def partial_mean(self, d_lo, d_hi):
        """Exact ``integral d q3 dd`` on [d_lo, d_hi] (q3 constant between nodes)."""
        if d_hi <= d_lo:
            return 0.0
        inner = self.d[(self.d > d_lo) & (self.d < d_hi)]
        nodes = np.concatenate(([d_lo], inner, [d_hi]))
        dQ = np.diff(self.cdf(nodes))
        return float(np.sum(dQ * 0.5 * (nodes[:-1] + nodes[1:])))


class _TwoFractions:
    """A blend of two fractions, ``Q3 = w Q3_fines + (1 - w) Q3_coarse`` (each a base of
    this module); the inverse is tabulated on a log grid of the joint support."""

    family = "two fractions (log-Johnson-SB each)"
    _GRID = 20001

    def __init__(self, fines_weight, fines, coarse):
        self.w = float(fines_weight)
        self.fines, self.coarse = fines, coarse
        lo = min(fines.support[0], coarse.support[0])
        hi = max(fines.support[1], coarse.support[1])
        self._support = (lo, hi)
        self._ln_grid = np.linspace(math.log(lo), math.log(hi), self._GRID)
        self._Q_grid = self.cdf(np.exp(self._ln_grid))

    @property
    def support(self):
        return self._support

    @property
    def params(self):
        return {"fines_weight": self.w,
                **{f"fines_{k}": v for k, v in self.fines.params.items()},
                **{f"coarse_{k}": v for k, v in self.coarse.params.items()}}

    def cdf(self, d):
        return self.w * self.fines.cdf(d) + (1.0 - self.w) * self.coarse.cdf(d)

    def pdf(self, d):
        return self.w * self.fines.pdf(d) + (1.0 - self.w) * self.coarse.pdf(d)

    def ppf(self, p):
        """Linear in ln d inside the grid cell that holds p, then two Newton steps on Q3
        (kept inside the cell): to round-off where q3 > 0."""
        p = np.asarray(p, dtype=float)
        k = np.clip(np.searchsorted(self._Q_grid, p, side="left"), 1, self._GRID - 1)
        lo, hi = self._ln_grid[k - 1], self._ln_grid[k]
        x = np.interp(p, self._Q_grid, self._ln_grid)
        for _ in range(2):
            d = np.exp(x)
            slope = self.pdf(d) * d                      # dQ3/d(ln d)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(slope > 0, (self.cdf(d) - p) / slope, 0.0)
            x = np.clip(x - step, lo, hi)
        return np.exp(x)

    def partial_mean(self, d_lo, d_hi):
        return (self.w * self.fines.partial_mean(d_lo, d_hi)
                + (1.0 - self.w) * self.coarse.partial_mean(d_lo, d_hi))


# ---------------------------------------------------------------------------
# the PSD object
# ---------------------------------------------------------------------------
class PSD:
    """Volume (mass) size distribution, optionally truncated to ``[d_cut, d_upper]``.

    Instances are created by :func:`reconstruct`, :func:`fit_psd`, :func:`psd_from_table`
    or :func:`read_psd_csv`; all diameters are in metres.  A truncated PSD is the
    untruncated one restricted to ``d_cut_m <= d <= d_upper_m`` and renormalised, i.e.
    ``Q3_t(d) = (Q3(d) - Q3(d_cut)) / (Q3(d_upper) - Q3(d_cut))``.

    Attributes
    ----------
    family : str
        Name of the distribution family.
    params : dict
        Parameters of the untruncated distribution (SI).
    label : str
        Sample letter or file name.
    published : dict or None
        Published ``d1_m, d50_m, d99_m, mean_d_m`` the fit was made to (metres).
    d_cut_m, d_upper_m : float or None
        Lower / upper truncation sizes (m), None when not truncated on that side.
    lost_mass_fraction : float
        Mass fraction of the untruncated distribution removed by the truncation.
    """

    def __init__(self, base, d_cut_m=None, d_upper_m=None, label="", published=None):
        self._base = base
        self.label = str(label)
        self.published = None if published is None else dict(published)
        lo, hi = base.support
        if d_cut_m is not None and not (np.isfinite(d_cut_m) and d_cut_m >= 0):
            raise ParameterError(f"truncation size d_cut_m={plain(d_cut_m)!r} must be >= 0")
        if d_upper_m is not None and not (np.isfinite(d_upper_m) and d_upper_m > 0):
            raise ParameterError(f"upper truncation size d_upper_m={plain(d_upper_m)!r} must be > 0")
        self.d_cut_m = None if not d_cut_m else float(d_cut_m)
        self.d_upper_m = None if d_upper_m is None else float(d_upper_m)
        self._lo = lo if self.d_cut_m is None else max(lo, self.d_cut_m)
        self._hi = hi if self.d_upper_m is None else min(hi, self.d_upper_m)
        self._F_lo = float(base.cdf(self._lo)) if self.d_cut_m is not None else 0.0
        self._F_hi = float(base.cdf(self._hi)) if self.d_upper_m is not None else 1.0
        kept = self._F_hi - self._F_lo
        if not (self._hi > self._lo and kept > 0):
            raise ParameterError(
                f"truncation to [{_um(self.d_cut_m)}, {_um(self.d_upper_m)}] um keeps no mass "
                f"of the {self.label or 'PSD'} distribution (support "
                f"{lo / UM:.4g}-{hi / UM:.4g} um)"
            )
        self._mass = kept

    # -- description -------------------------------------------------------
    @property
    def family(self) -> str:
        return self._base.family

    @property
    def params(self) -> dict:
        return self._base.params

    @property
    def lost_mass_fraction(self) -> float:
        """Mass fraction removed by the truncation, ``1 - (Q3(d_upper) - Q3(d_cut))``."""
        return 1.0 - self._mass

    @property
    def d_min_m(self) -> float:
        """Smallest diameter of the (truncated) support, m."""
        return float(self._lo)

    @property
    def d_max_m(self) -> float:
        """Largest diameter of the (truncated) support, m."""
        return float(self._hi)

    @property
    def is_truncated(self) -> bool:
        return self.d_cut_m is not None or self.d_upper_m is not None

    def __repr__(self):
        cut = ""
        if self.is_truncated:
            cut = (f", d >= {_um(self.d_cut_m)} um, d <= {_um(self.d_upper_m)} um, "
                   f"lost mass {self.lost_mass_fraction:.4f}")
        return (f"PSD({self.label!r}, {self.family}, <d> = {self.mean_d_m / UM:.4g} um"
                f"{cut})")

    # -- distribution functions -------------------------------------------
    def Q3(self, d_m):
        """Cumulative mass fraction below ``d_m``.

        Parameters
        ----------
        d_m : array_like
            Diameters, m, any shape.

        Returns
        -------
        ndarray
            ``Q3`` in [0, 1], same shape as ``d_m``.
        """
        F = self._base.cdf(d_m)
        return np.clip((F - self._F_lo) / self._mass, 0.0, 1.0)

    def q3(self, d_m):
        """Mass density ``q3 = dQ3/dd``, 1/m, same shape as ``d_m`` (0 outside the support)."""
        d = np.asarray(d_m, dtype=float)
        inside = (d >= self._lo) & (d <= self._hi)
        return np.where(inside, self._base.pdf(d) / self._mass, 0.0)

    def quantile(self, p):
        """Diameter (m) below which the mass fraction ``p`` lies (inverse of :meth:`Q3`).

        Parameters
        ----------
        p : array_like
            Mass fractions in [0, 1], any shape.
        """
        p = np.asarray(p, dtype=float)
        if np.any((p < 0) | (p > 1)):
            raise ParameterError(f"quantile p must lie in [0, 1], got {p}")
        d = self._base.ppf(self._F_lo + p * self._mass)
        return np.clip(d, self._lo, self._hi)

    @property
    def mean_d_m(self) -> float:
        """Volume-weighted mean diameter ``<d> = integral d q3(d) dd`` (D[4,3]), m."""
        return self._base.partial_mean(self._lo, self._hi) / self._mass

    # -- truncation --------------------------------------------------------
    def truncated(self, d_cut_m, d_upper_m=None) -> "PSD":
        """The distribution restricted to ``d_cut_m <= d (<= d_upper_m)``, renormalised.

        Cuts refer to the untruncated distribution (they replace any earlier cut);
        ``d_cut_m=0`` or None removes the lower cut.  ``lost_mass_fraction`` of the result
        is the removed mass fraction.
        """
        return PSD(self._base, d_cut_m, d_upper_m, label=self.label, published=self.published)

    def untruncated(self) -> "PSD":
        """The fitted / tabulated distribution without any truncation."""
        return PSD(self._base, None, None, label=self.label, published=self.published)


def _um(d_m):
    return "-" if d_m is None else f"{d_m / UM:.4g}"


# ---------------------------------------------------------------------------
# reconstruction from (d1, d50, d99, <d>)
# ---------------------------------------------------------------------------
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
    z_q, w_q = _composite_gl(-_Z_MAX, _Z_MAX)
    phi_w = w_q * np.exp(-0.5 * z_q * z_q) / math.sqrt(2 * math.pi)

    def unpack(p):
        gamma, ln_delta, ln_a, ln_b = p
        return gamma, math.exp(ln_delta), x1 - math.exp(ln_a), x99 + math.exp(ln_b)

    def residuals(p):
        gamma, delta, lo, hi = unpack(p)
        lam = hi - lo
        xq = lo + lam * special.expit((_Z_QUANT - gamma) / delta)
        m = np.sum(phi_w * np.exp(lo + lam * special.expit((z_q - gamma) / delta)))
        return wts * (np.concatenate((xq, [math.log(m)])) - target)

    def start(frac_a, frac_b):
        # support gaps as fractions of the ln(d99/d1) span; gamma, delta from d1 and d99
        span = x99 - x1
        lo, hi = x1 - frac_a * span, x99 + frac_b * span
        L = np.log((target[:3] - lo) / (hi - target[:3]))
        delta = (_Z_QUANT[2] - _Z_QUANT[0]) / (L[2] - L[0])
        gamma = _Z_QUANT[0] - delta * L[0]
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
    base = _LogJohnsonSB(gamma, delta, lo, hi)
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
    fines = _LogJohnsonSB(0.0, 1.0, math.log(d1) - FINES_HALF_WIDTH, math.log(d1) + FINES_HALF_WIDTH)
    fines_mean = fines.partial_mean(*fines.support)
    grid = np.linspace(math.log(fines.support[0]), math.log(d99) + 1.0, 20001)
    target = np.log([d1, d50, d99, mean])

    def unpack(p):
        coarse = _LogJohnsonSB(p[1], math.exp(p[2]), math.log(d1) + math.exp(p[3]),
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
    return PSD(_TwoFractions(w, fines, coarse), d_cut_m, d_upper_m, label=label, published=vals)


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


# ---------------------------------------------------------------------------
# tabulated PSDs
# ---------------------------------------------------------------------------
def _validate_table(d_um, values, kind, where, source):
    """Check a (d, q3 or Q3) table; return (d_m, Q3 fraction). ``where[k]`` names row k."""
    d_um = np.asarray(d_um, dtype=float)
    values = np.asarray(values, dtype=float)
    pre = f"{source}: " if source else ""
    if d_um.ndim != 1 or values.shape != d_um.shape:
        raise ParameterError(f"{pre}d_um and {kind} must be 1-d arrays of equal length")
    if d_um.size < 2:
        raise ParameterError(f"{pre}a PSD table needs at least 2 rows, got {d_um.size}")
    for k in range(d_um.size):
        if not np.isfinite(d_um[k]) or d_um[k] <= 0:
            raise ParameterError(f"{pre}{where[k]}: d_um={plain(d_um[k])!r} must be a finite "
                                 f"positive size")
        if not np.isfinite(values[k]) or values[k] < 0:
            raise ParameterError(f"{pre}{where[k]}: {kind}={plain(values[k])!r} must be a finite "
                                 f"number >= 0")
    dec = np.flatnonzero(np.diff(d_um) <= 0)
    if dec.size:
        k = dec[0] + 1
        raise ParameterError(f"{pre}{where[k]}: d_um={plain(d_um[k])!r} is not larger than the "
                             f"previous size {plain(d_um[k - 1])!r} (sizes must increase)")
    if kind == "Q3":
        percent = values.max() > 1.0 + 1e-9
        top = 100.0 if percent else 1.0
        unit = "percent" if percent else "fraction"
        over = np.flatnonzero(values > top * (1 + 1e-9))
        if over.size:
            k = over[0]
            raise ParameterError(f"{pre}{where[k]}: Q3={plain(values[k])!r} outside [0, {top:g}] "
                                 f"({unit})")
        dec = np.flatnonzero(np.diff(values) < 0)
        if dec.size:
            k = dec[0] + 1
            raise ParameterError(f"{pre}{where[k]}: Q3={plain(values[k])!r} is smaller than the "
                                 f"previous value {plain(values[k - 1])!r} (Q3 must not decrease)")
        Q = values / top
        if Q[0] > 0.02 or Q[-1] < 0.98:
            k = 0 if Q[0] > 0.02 else d_um.size - 1
            raise ParameterError(f"{pre}{where[k]}: Q3={plain(values[k])!r}: the table must cover "
                                 f"the distribution (first Q3 <= 2 %, last >= 98 % of {top:g})")
        Q = (Q - Q[0]) / (Q[-1] - Q[0])
    else:  # density q3: trapezoid rule, any normalisation
        incr = 0.5 * (values[1:] + values[:-1]) * np.diff(d_um)
        total = incr.sum()
        if not total > 0:
            raise ParameterError(f"{pre}q3 is zero everywhere")
        Q = np.concatenate(([0.0], np.cumsum(incr) / total))
    Q[-1] = 1.0
    return d_um * UM, Q


def psd_from_table(d_um, q3=None, Q3=None, label="table", _where=None) -> PSD:
    """PSD from a user's table of sizes and a density or cumulative mass distribution.

    Parameters
    ----------
    d_um : array_like, shape (n,)
        Strictly increasing positive diameters, micrometres.
    q3 : array_like, shape (n,), optional
        Mass density at ``d_um`` in any normalisation (e.g. %/um); integrated with the
        trapezoid rule to a cumulative Q3.  Give either ``q3`` or ``Q3``.
    Q3 : array_like, shape (n,), optional
        Cumulative mass fraction, non-decreasing, as a fraction in [0, 1] or in percent
        [0, 100] (detected from the maximum); it must start at <= 2 % and end at >= 98 %
        and is stretched linearly onto [0, 1].
    label : str
        Name carried by the PSD.

    Returns
    -------
    PSD
        Untruncated, ``Q3`` linear in ``d`` between the nodes (q3 constant in each
        interval).

    Raises
    ------
    ParameterError
        For empty, non-numeric, non-positive or non-increasing sizes, negative q3, or Q3
        decreasing / out of range; the message names the row and the bad value.
    """
    if (q3 is None) == (Q3 is None):
        raise ParameterError("psd_from_table: give exactly one of q3 (density) or Q3 "
                             "(cumulative)")
    kind, values = ("q3", q3) if q3 is not None else ("Q3", Q3)
    try:
        d_arr = np.asarray(d_um, dtype=float)
        v_arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{label}: non-numeric entry in the PSD table ({exc})") from None
    where = _where or [f"row {k + 1}" for k in range(d_arr.size)]
    d_m, Q = _validate_table(d_arr, v_arr, kind, where, label if _where else "")
    return PSD(_PiecewiseLinearQ3(d_m, Q), label=label)


def read_psd_csv(path: str | Path) -> PSD:
    """Read a tabulated PSD (e.g. a laser-diffraction export) from a CSV file.

    The file has a header line with a column ``d_um`` (diameter, micrometres) and either
    a column ``q3`` (mass density, any normalisation) or ``Q3`` (cumulative mass, fraction
    or percent); other columns are ignored.  Lines starting with ``#`` and blank lines
    are skipped; the delimiter may be ``,``, ``;`` or a tab.

    Returns
    -------
    PSD
        As :func:`psd_from_table`, labelled with the file name.

    Raises
    ------
    ParameterError
        Unreadable file, missing columns, no data rows, or a bad value (non-numeric,
        non-positive size, non-increasing size, Q3 decreasing or outside [0, 1] /
        [0, 100]); the message names the file, the line (and data row) and the value.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path}: cannot read PSD file ({exc})") from None
    lines = [(n + 1, ln) for n, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ParameterError(f"{path}: no header line (file is empty or only comments)")
    header_no, header = lines[0]
    delim = max((",", ";", "\t"), key=header.count)
    names = [c.strip() for c in next(csv.reader([header], delimiter=delim))]
    if "d_um" not in names:
        raise ParameterError(f"{path}: line {header_no}: no column 'd_um' in header {names}")
    has_q, has_Q = "q3" in names, "Q3" in names
    if has_q == has_Q:
        why = "both" if has_q else "neither"
        raise ParameterError(f"{path}: line {header_no}: need exactly one of the columns "
                             f"'q3' (density) or 'Q3' (cumulative), found {why}")
    kind = "Q3" if has_Q else "q3"
    i_d, i_v = names.index("d_um"), names.index(kind)
    rows = lines[1:]
    if not rows:
        raise ParameterError(f"{path}: no data rows after the header (line {header_no})")
    d_vals, v_vals, where = [], [], []
    for k, (line_no, ln) in enumerate(rows):
        cells = next(csv.reader([ln], delimiter=delim))
        loc = f"line {line_no} (data row {k + 1})"
        for col, idx, store in (("d_um", i_d, d_vals), (kind, i_v, v_vals)):
            raw = cells[idx].strip() if idx < len(cells) else ""
            try:
                store.append(float(raw))
            except ValueError:
                raise ParameterError(f"{path}: {loc}: {col}={raw!r} is not a number") from None
        where.append(loc)
    kwargs = {kind: v_vals}
    return psd_from_table(d_vals, label=str(path), _where=where, **kwargs)


# ---------------------------------------------------------------------------
# sampling
# ---------------------------------------------------------------------------
def _number_grid(psd, n_grid):
    """Log grid, cumulative number fraction Q0 at its nodes and Z = int q3/d^3 dd."""
    d = np.geomspace(psd.d_min_m, psd.d_max_m, n_grid)
    dQ3 = np.diff(psd.Q3(d))
    d_mid = np.sqrt(d[:-1] * d[1:])
    w = dQ3 / d_mid**3  # number in each cell, up to the constant 6/pi
    Z = w.sum()
    Q0 = np.concatenate(([0.0], np.cumsum(w) / Z))
    return d, Q0, Z


def number_mean_volume_m3(psd: PSD, n_grid: int = 16384) -> float:
    """Mean particle volume of the number distribution, ``(pi/6) / integral q3 d^-3 dd``, m^3."""
    _, _, Z = _number_grid(psd, n_grid)
    return math.pi / 6.0 / Z


def sample_diameters(psd: PSD, total_solid_volume_m3: float | None = None,
                     n_particles: int | None = None, rng=None, n_grid: int = 16384,
                     max_particles: int = 5_000_000) -> np.ndarray:
    """Draw particle diameters whose *mass* fractions follow ``psd.q3``.

    The number density of sizes is ``q0(d) ~ q3(d) / d^3``.  Its cumulative ``Q0`` is
    tabulated on a log grid of ``n_grid`` nodes between ``psd.d_min_m`` and ``psd.d_max_m``
    (cell masses from exact ``Q3`` differences) and inverted: a uniform variate picks the
    cell, ``ln d`` is linear inside it.

    Parameters
    ----------
    psd : PSD
        Distribution to sample (normally truncated, see :meth:`PSD.truncated`).
    total_solid_volume_m3 : float, optional
        Draw particles until their summed volume ``sum (pi/6) d^3`` is as close as
        possible to this value (the last particle is kept if that brings the sum
        closer), m^3.
    n_particles : int, optional
        Draw exactly this many particles.  Give exactly one of the two.
    rng : numpy.random.Generator, int or None
        Random source (an int is a seed for ``numpy.random.default_rng``).
    n_grid : int
        Nodes of the log grid; a drawn size lies in its exact mass cell, of relative
        width ``ln(d_max/d_min) / n_grid`` (< 2e-4 for all truncated samples).
    max_particles : int
        Refuse (ParameterError) to draw more particles than this.

    Returns
    -------
    ndarray, shape (N,)
        Diameters, m, in the random order drawn.
    """
    if (total_solid_volume_m3 is None) == (n_particles is None):
        raise ParameterError("sample_diameters: give exactly one of total_solid_volume_m3 "
                             "or n_particles")
    rng = np.random.default_rng(rng)
    d_grid, Q0, Z = _number_grid(psd, int(n_grid))
    ln_grid = np.log(d_grid)

    def draw(n):
        u = rng.random(n)
        return np.exp(np.interp(u, Q0, ln_grid))

    if n_particles is not None:
        n = int(n_particles)
        if n < 0 or n != n_particles:
            raise ParameterError(f"n_particles={plain(n_particles)!r} must be a non-negative integer")
        if n > max_particles:
            raise ParameterError(f"n_particles={n} exceeds max_particles={max_particles}")
        return draw(n)

    V = float(total_solid_volume_m3)
    if not (np.isfinite(V) and V > 0):
        raise ParameterError(f"total_solid_volume_m3={plain(total_solid_volume_m3)!r} must be > 0")
    v_mean = math.pi / 6.0 / Z
    n_expected = V / v_mean
    if n_expected > max_particles:
        raise ParameterError(
            f"total_solid_volume_m3={V:.4g} needs about {n_expected:.4g} particles of the "
            f"{psd.label or 'PSD'} distribution (> max_particles={max_particles}); raise the "
            f"truncation size (now {psd.d_min_m / UM:.4g} um) or shrink the box")
    chunks, total = [], 0.0
    while total < V:
        extra = max(64, int(1.1 * (V - total) / v_mean) + 64)
        chunk = draw(extra)
        chunks.append(chunk)
        total += math.pi / 6.0 * float(np.sum(chunk**3))
        if sum(c.size for c in chunks) > 1.2 * max_particles + 1000:
            raise ParameterError(f"sample_diameters: more than max_particles={max_particles}")
    d = np.concatenate(chunks)
    cum = np.cumsum(math.pi / 6.0 * d**3)
    k = int(np.searchsorted(cum, V))  # cum[k] >= V first
    n = k + 1 if (k == 0 or cum[k] - V <= V - cum[k - 1]) else k
    return d[:n]


# ---------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------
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
