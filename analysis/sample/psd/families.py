"""The distribution families of a particle-size distribution, untruncated, diameters in
metres (log-Johnson-S_B, tabulated, a blend of two fractions), and :class:`PSD`, a family
truncated to ``[d_cut, d_upper]`` and renormalised."""
from __future__ import annotations

import math

import numpy as np
from scipy import special

from analysis.errors import ParameterError, plain


UM = 1e-6
"""One micrometre in metres."""


P_QUANT = np.array([0.01, 0.50, 0.99])
Z_QUANT = special.ndtri(P_QUANT)
Z_MAX = 9.0  # |z| beyond which the normal density (< 1e-18) is neglected in quadrature


# composite Gauss-Legendre rule on [-1, 1]: nodes/weights of one 16-point panel
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


def composite_gauss_legendre(a, b, n_panels=96):
    """Nodes and weights of a composite 16-point Gauss-Legendre rule on [a, b]."""
    edges = np.linspace(a, b, n_panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    nodes = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
    weights = (half[:, None] * _GL_W[None, :]).ravel()
    return nodes, weights


class LogJohnsonSB:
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
        z_lo = float(np.clip(special.ndtri(self.cdf(d_lo)), -Z_MAX, Z_MAX))
        z_hi = float(np.clip(special.ndtri(self.cdf(d_hi)), -Z_MAX, Z_MAX))
        if z_hi <= z_lo:
            return 0.0
        z, w = composite_gauss_legendre(z_lo, z_hi)
        return float(np.sum(w * self._d_of_z(z) * np.exp(-0.5 * z * z)) / math.sqrt(2 * math.pi))


class PiecewiseLinearQ3:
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


class TwoFractions:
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
                f"truncation to [{um_text(self.d_cut_m)}, {um_text(self.d_upper_m)}] um keeps no mass "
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
            cut = (f", d >= {um_text(self.d_cut_m)} um, d <= {um_text(self.d_upper_m)} um, "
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


def um_text(d_m):
    return "-" if d_m is None else f"{d_m / UM:.4g}"
