"""Fit of docs/study.md Eq. 12, ``Phi = Phi_inf - C / <d>^alpha``, to packing fractions.

The paper describes both the experiment and model set III by Eq. 12 with
``Phi_inf ~ 0.64`` (random close packing) and two free parameters ``C`` and ``alpha``.
:func:`fit_eq12` does that fit by (weighted) least squares *in Phi*
(:func:`scipy.optimize.curve_fit`), either with ``Phi_inf`` fixed (default 0.64) or free.

Units
-----
``<d>`` is in **micrometres** here (the paper's convention: ``C`` then has the units
``um^alpha`` and its value depends on that choice); ``Phi`` is dimensionless.

Uncertainties
-------------
The standard uncertainties are the square roots of the diagonal of the covariance
matrix of :func:`scipy.optimize.curve_fit`.  With ``absolute_sigma=True`` the ``sigma``
given are standard errors and the covariance follows from them alone; with
``absolute_sigma=False`` (the default of :func:`fit_eq12`) they are relative weights and
the covariance is scaled by the reduced chi-square, i.e. the scatter of the points about
the fit sets the size of the errors.

Weights of a results table
--------------------------
:func:`fit_results` fits one point per sample: the mean of Eq. 11's ``phi_mean`` over
its ``n`` seeds (:func:`seed_means`), weighted by the seed scatter (:func:`seed_sigma`):

* every sample of a model set has ``sigma = s_pool / sqrt(n)``, the standard error of its
  mean, with ``s_pool^2 = sum (n_i - 1) s_i^2 / sum (n_i - 1)`` the pooled seed variance
  (``ddof = 1``) of the set's samples that have seeds: a sample with one seed scatters
  about its mean as the seeds of the other samples do, and one of three seeds weighs
  three times as much;
* these ``sigma`` are standard errors (``absolute_sigma=True``): the parameter errors
  follow from them alone, ``cov = (J^T W J)^-1`` with ``W = diag(1 / sigma^2)``;
* the pooled SD, not each sample's own: an SD of two or three seeds is itself uncertain
  by 50 % or more, and weights ``1 / s_i^2`` from it favour the samples whose seeds agree
  by chance.  On synthetic tables with three seeds per sample (noise SD 0.004-0.016,
  Eq. 12 with ``alpha = 1.1``), the own-SD weights give parameter errors about three
  times too small (36 % of the 1-sigma intervals hold the truth), the pooled SD 64 %
  (68 % expected); ``per_sample=True`` selects the own SDs;
* a set whose samples have no seeds at all is weighted by the runs' sub-box spread
  ``phi_std`` as relative weights (covariance scaled by the reduced chi-square), and
  unweighted where that spread is missing.

Undetermined fits
-----------------
When the data show no size dependence, a fit with ``Phi_inf`` free runs to
``alpha -> 0``, where Eq. 12 is the constant ``Phi_inf - C``: only that difference is
fixed by the data, and the covariance is singular (uncertainties of 1e5 and more).
Such a fit is flagged ``determined = False`` (the correlation matrix of the
parameters has a condition number above 1e8, about ``1/sqrt(eps)``, beyond which its
inverse has no significant digits), and ``phi_const +- phi_const_err``, the
(weighted) mean of the data, states what the data do fix.  When the finest size alone
lies below a flat rest, the fit runs the other way, to ``alpha -> inf``: Eq. 12 becomes
a step, ``Phi_inf`` at every size but the finest, which ``C / <d>^alpha`` meets alone,
and C and alpha again trade one for the other.  Such a fit (undetermined with
``alpha > 1``) is flagged ``step = True``, and ``phi_const`` is then the plateau
``Phi_inf``: the (weighted) mean of the data above the finest size.  With ``Phi_inf``
fixed, data at or above it are reached by such a step or by ``C < 0``; either is flagged
``above_phi_inf`` (Eq. 12 with ``C > 0`` stays below ``Phi_inf``), ``phi_const`` the same
mean above the finest size.

Per-sample statistics
---------------------
:func:`seed_means` reduces a results table to one cell per model set and sample: the
mean of Eq. 11's ``phi_mean`` over the seeds and its standard error; Fig. 3 draws these
cells and the report tabulates them.  :func:`rms_to_experiment` is the RMS distance of
those means to the measured ``Phi``, and :func:`fit_sets` the Eq. 12 fits of the
experiment and of every set, with ``Phi_inf`` fixed and free, that both show.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import optimize

from analysis.errors import ParameterError, plain
from analysis.model.parameters import MODELS
from analysis.paths import SAMPLES_CSV

__all__ = ["Eq12Fit", "adhesion_rule", "eq12", "fit_cells", "fit_eq12", "fit_experiment", "fit_results", "fit_sets",
           "read_results", "seed_means", "seed_sigma", "rms_to_experiment", "MODELS", "PHI_INF_DEFAULT",
           "SET_NAME"]

PHI_INF_DEFAULT = 0.64
"""Random close packing, the ``Phi_inf`` of the paper's fits."""

SET_NAME = {"none": "I", "jkr": "II", "jkr+vdw": "III"}
"""The paper's name (set I-III) of each model of :data:`MODELS`."""


@dataclasses.dataclass(frozen=True)
class Eq12Fit:
    """Result of a fit of Eq. 12, ``Phi = phi_inf - C / d^alpha`` (d in um).

    Attributes
    ----------
    phi_inf, C, alpha : float
        Fitted (or, for ``phi_inf`` when fixed, given) parameters; ``C`` in
        ``um^alpha``.
    phi_inf_err, C_err, alpha_err : float
        Standard uncertainties (``phi_inf_err = 0`` when ``phi_inf`` is fixed).
    r : float
        Pearson correlation coefficient between the data and the fitted values.
    rms : float
        Root mean square of the (unweighted) residuals ``Phi - Phi_fit``.
    n : int
        Number of data points.
    free_phi_inf : bool
        Whether ``phi_inf`` was a fit parameter.
    weighted : bool
        Whether ``sigma`` was used.
    absolute_sigma : bool
        Whether ``sigma`` was taken as absolute standard errors.
    chi2_red : float
        Reduced chi-square (weighted if ``sigma`` was given), ``sum(res^2 / sigma^2) / dof``.
    covariance : ndarray, shape (p, p)
        Covariance of the free parameters, in the order ``(phi_inf,) C, alpha``.
    label : str
        What was fitted (e.g. ``"experiment"`` or ``"jkr+vdw"``).
    determined : bool
        Whether the data fix the parameters separately (see "Undetermined fits" in the
        module docstring); when false, ``phi_inf``, ``C``, ``alpha`` and their errors
        are not meaningful one by one.
    step : bool
        Undetermined with ``alpha -> inf``: a step at the finest size (module notes).
    phi_const, phi_const_err : float
        Mean of the data (weighted by ``1/sigma^2`` when ``sigma`` is given) and its
        standard error, scaled by the reduced chi-square of that constant unless
        ``absolute_sigma``: the ``alpha = 0`` limit of Eq. 12; when ``step``, the same
        over the data above the finest size, the plateau of the ``alpha -> inf`` limit.
    weighting : str
        How the points were weighted, in words (see :func:`seed_sigma`); empty when the
        fit was given its ``sigma`` directly.
    """

    phi_inf: float
    C: float
    alpha: float
    phi_inf_err: float
    C_err: float
    alpha_err: float
    r: float
    rms: float
    n: int
    free_phi_inf: bool
    weighted: bool
    absolute_sigma: bool
    chi2_red: float
    covariance: np.ndarray = dataclasses.field(repr=False, compare=False)
    label: str = ""
    determined: bool = True
    step: bool = False
    phi_const: float = math.nan
    phi_const_err: float = math.nan
    weighting: str = ""

    @property
    def above_phi_inf(self) -> bool:
        """``phi_inf`` fixed and the fit a step or ``C < 0``: the data above the finest size
        lie at or above that ``phi_inf``, which Eq. 12 with ``C > 0`` cannot reach."""
        return not self.free_phi_inf and (self.step or self.C < 0)

    def __call__(self, d_um):
        """Fitted ``Phi`` at the mean sizes ``d_um`` (um, array_like, any shape)."""
        return eq12(d_um, self.phi_inf, self.C, self.alpha)

    def as_dict(self) -> dict:
        """JSON-ready dict (floats, no arrays; NaN -> None)."""
        out = {}
        for f in dataclasses.fields(self):
            if f.name == "covariance":
                continue
            v = getattr(self, f.name)
            if isinstance(v, (np.floating, float)):
                v = float(v)
                v = v if math.isfinite(v) else None
            elif isinstance(v, np.integer):
                v = int(v)
            out[f.name] = v
        return out

    def describe(self, digits: int = 3) -> str:
        """One-line text, e.g. ``Phi_inf = 0.64 (fixed), C = 1.05 +- 0.11, ...``."""
        if self.above_phi_inf:
            how = "alpha -> inf, singular covariance" if self.step else "C < 0"
            return (f"C, alpha not determined ({how}): the data "
                    f"above the finest size lie at or above the fixed Phi_inf = "
                    f"{self.phi_inf:g} (mean {self.phi_const:.{digits}f} +- "
                    f"{self.phi_const_err:.{digits}f}), n = {self.n}")
        if self.step:
            return (f"Phi_inf, C, alpha not determined (alpha -> inf, a step at the finest "
                    f"size, singular covariance); the data fix only the plateau Phi_inf = "
                    f"{self.phi_const:.{digits}f} +- {self.phi_const_err:.{digits}f}, "
                    f"r = {self.r:.4f}, rms = {self.rms:.3g}, n = {self.n}")
        if not self.determined:
            return (f"Phi_inf, C, alpha not determined (alpha -> {self.alpha:.2g}, singular "
                    f"covariance); the data fix only Phi = {self.phi_const:.{digits}f} "
                    f"+- {self.phi_const_err:.{digits}f} (mean), r = {self.r:.4f}, "
                    f"rms = {self.rms:.3g}, n = {self.n}")
        pi = (f"Phi_inf = {self.phi_inf:.{digits}f} +- {self.phi_inf_err:.{digits}f}"
              if self.free_phi_inf else f"Phi_inf = {self.phi_inf:g} (fixed)")
        return (f"{pi}, C = {self.C:.{digits}g} +- {self.C_err:.2g} um^alpha, "
                f"alpha = {self.alpha:.{digits}g} +- {self.alpha_err:.2g}, r = {self.r:.4f}, "
                f"rms = {self.rms:.3g}, n = {self.n}")


_DETERMINED_MAX_COND = 1e8
"""Largest condition number of the parameters' correlation matrix for which the fit
counts as determined: about ``1/sqrt(eps)``; beyond it the inverse that gave the
covariance has no significant digits."""


def _unscaled_covariance(d, s, C, alpha, free_phi_inf) -> np.ndarray:
    """(J^T W J)^-1 of Eq. 12 at (C, alpha): the parameters' covariance before the scaling
    by the reduced chi-square, which is zero for data exactly on the curve. Columns of J:
    dPhi/dPhi_inf = 1 (when free), dPhi/dC = -d^-alpha, dPhi/dalpha = C d^-alpha ln d;
    rows weighted by 1/s. Inf where J^T W J is singular."""
    p = d ** -alpha
    cols = [-p, C * p * np.log(d)]
    jac = np.column_stack(([np.ones_like(d)] if free_phi_inf else []) + cols)
    if s is not None:
        jac = jac / s[:, None]
    try:
        return np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        return np.full((jac.shape[1],) * 2, np.inf)


def _parameters_determined(pcov) -> bool:
    """Whether a covariance ``pcov`` (shape (p, p)) is finite and regular."""
    pcov = np.asarray(pcov, dtype=float)
    with np.errstate(invalid="ignore"):    # a negative variance: an inverse without digits
        sd = np.sqrt(np.diag(pcov))
    if not (np.all(np.isfinite(pcov)) and np.all(sd > 0)):
        return False
    return bool(np.linalg.cond(pcov / np.outer(sd, sd)) < _DETERMINED_MAX_COND)


def _weighted_mean(y, s, absolute_sigma):
    """Mean of ``y`` (weights ``1/s^2``, or equal if ``s`` is None) and its standard
    error, scaled by the reduced chi-square about the mean unless ``absolute_sigma``
    (NaN for a single point)."""
    w = np.ones_like(y) if s is None else 1.0 / s ** 2
    mean = float(np.sum(w * y) / np.sum(w))
    if s is not None and absolute_sigma:
        return mean, float(np.sqrt(1.0 / np.sum(w)))
    if y.size < 2:
        return mean, math.nan
    chi2_red = np.sum(w * (y - mean) ** 2) / (y.size - 1)
    return mean, float(np.sqrt(chi2_red / np.sum(w)))


def _model(d, phi_inf, C, alpha):
    return phi_inf - C * np.power(d, -alpha)


def eq12(d_um, phi_inf, C, alpha):
    """Eq. 12 of docs/study.md: ``Phi = phi_inf - C / d^alpha``.

    Parameters
    ----------
    d_um : array_like
        Volume-weighted mean diameters ``<d>``, um, any shape, all > 0.
    phi_inf : float
        Packing fraction for ``<d> -> infinity``.
    C : float
        Amplitude, ``um^alpha``.
    alpha : float
        Exponent.

    Returns
    -------
    ndarray
        ``Phi``, same shape as ``d_um``.

    Raises
    ------
    ParameterError
        If a size is not a positive finite number.
    """
    d = np.asarray(d_um, dtype=float)
    if not np.all(np.isfinite(d) & (d > 0)):
        raise ParameterError(f"mean sizes d_um must be positive finite numbers, got {d_um!r}")
    return _model(d, float(phi_inf), float(C), float(alpha))


def _start(d, phi, phi_inf):
    """Starting (C, alpha) from the straight line ln(phi_inf - phi) = ln C - alpha ln d."""
    gap = phi_inf - phi
    ok = gap > 0
    if ok.sum() >= 2 and np.ptp(np.log(d[ok])) > 0:
        slope, icpt = np.polyfit(np.log(d[ok]), np.log(gap[ok]), 1)
        alpha = float(np.clip(-slope, 0.05, 5.0))
        C = float(np.exp(icpt))
        if math.isfinite(C) and C > 0:
            return C, alpha
    return max(float(np.mean(np.abs(gap))), 1e-3) * float(np.median(d)), 1.0


def fit_eq12(mean_d_um, phi, sigma=None, phi_inf=PHI_INF_DEFAULT, free_phi_inf=False,
             absolute_sigma=False, label=""):
    """Least-squares fit of Eq. 12, ``Phi = phi_inf - C / <d>^alpha``, in Phi.

    Parameters
    ----------
    mean_d_um : array_like, shape (n,)
        Volume-weighted mean diameters ``<d>``, um (> 0).
    phi : array_like, shape (n,)
        Packing fractions.
    sigma : array_like, shape (n,), optional
        Standard deviations of ``phi`` (> 0); the residuals are weighted by ``1/sigma``.
        None: unweighted.
    phi_inf : float
        ``Phi_inf`` when fixed (default 0.64); the starting value when free.
    free_phi_inf : bool
        Fit ``phi_inf`` too (needs >= 4 points), otherwise keep it fixed (>= 3 points).
    absolute_sigma : bool
        Take ``sigma`` as absolute standard errors (see the module notes); default False,
        the covariance is scaled by the reduced chi-square.
    label : str
        Stored in the result.

    Returns
    -------
    Eq12Fit

    Raises
    ------
    ParameterError
        Too few points (fewer than 3, or 4 with ``free_phi_inf``) or too few distinct
        sizes, a non-positive or non-finite size, a non-finite ``phi``, a non-positive
        ``sigma``, mismatched shapes, or a fit that does not converge.
    """
    what = f" ({label})" if label else ""
    d, y, s = _checked_points(mean_d_um, phi, sigma, phi_inf, free_phi_inf, what)
    n_par = 3 if free_phi_inf else 2
    pi, C, alpha, pi_err, C_err, a_err, pcov = _least_squares(d, y, s, phi_inf, free_phi_inf,
                                                              absolute_sigma, what)
    fitted = _model(d, pi, C, alpha)
    res = y - fitted
    w = 1.0 if s is None else 1.0 / s
    chi2_red = float(np.sum((res * w) ** 2) / (d.size - n_par))
    r = float(np.corrcoef(y, fitted)[0, 1]) if np.ptp(fitted) > 0 and np.ptp(y) > 0 else math.nan
    determined = _parameters_determined(_unscaled_covariance(d, s, C, alpha, free_phi_inf))
    step = bool(not determined and alpha > 1.0)
    above = not free_phi_inf and (step or C < 0)   # Eq. 12 with C > 0 cannot reach the data
    keep = d > d.min() if step or above else np.ones(d.size, bool)   # the plateau of a step
    phi_const, phi_const_err = _weighted_mean(y[keep], None if s is None else s[keep],
                                              absolute_sigma)
    return Eq12Fit(phi_inf=float(pi), C=float(C), alpha=float(alpha),
                   phi_inf_err=float(pi_err), C_err=float(C_err), alpha_err=float(a_err),
                   r=r, rms=float(np.sqrt(np.mean(res ** 2))), n=int(d.size),
                   free_phi_inf=bool(free_phi_inf), weighted=s is not None,
                   absolute_sigma=bool(absolute_sigma), chi2_red=chi2_red,
                   covariance=np.asarray(pcov, dtype=float), label=str(label),
                   determined=determined, step=step, phi_const=phi_const,
                   phi_const_err=phi_const_err)


def _checked_points(mean_d_um, phi, sigma, phi_inf, free_phi_inf, what):
    """The sizes, packing fractions and sigmas of an Eq. 12 fit as flat arrays (sigma
    None when unweighted); ParameterError naming the first bad value."""
    d = np.asarray(mean_d_um, dtype=float).ravel()
    y = np.asarray(phi, dtype=float).ravel()
    if d.shape != y.shape:
        raise ParameterError(f"mean_d_um and phi have different lengths ({d.size} and "
                             f"{y.size}){what}")
    n_par = 3 if free_phi_inf else 2
    need = n_par + 1
    if d.size < need:
        how = "free" if free_phi_inf else "fixed"
        raise ParameterError(f"Eq. 12 fit with Phi_inf {how} needs at least {need} points, "
                             f"got {d.size}{what}")
    if not np.all(np.isfinite(d) & (d > 0)):
        bad = d[~(np.isfinite(d) & (d > 0))][0]
        raise ParameterError(f"mean size <d> = {plain(bad)!r} um must be a positive number{what}")
    if not np.all(np.isfinite(y)):
        raise ParameterError(f"packing fractions must be finite numbers{what}")
    if np.unique(d).size < n_par:
        raise ParameterError(f"Eq. 12 fit needs at least {n_par} distinct sizes, got "
                             f"{np.unique(d).size}{what}")
    if not (isinstance(phi_inf, (int, float, np.floating)) and math.isfinite(phi_inf)):
        raise ParameterError(f"phi_inf={plain(phi_inf)!r} must be a finite number")
    if sigma is None:
        return d, y, None
    s = np.asarray(sigma, dtype=float).ravel()
    if s.shape != d.shape:
        raise ParameterError(f"sigma has {s.size} values for {d.size} points{what}")
    if not np.all(np.isfinite(s) & (s > 0)):
        raise ParameterError(f"sigma must be positive finite numbers{what}")
    return d, y, s


def _least_squares(d, y, s, phi_inf, free_phi_inf, absolute_sigma, what):
    """(phi_inf, C, alpha, their standard errors, covariance) of Eq. 12 by
    scipy.optimize.curve_fit, phi_inf fixed or free (its error 0 when fixed)."""
    C0, a0 = _start(d, y, phi_inf if not free_phi_inf else max(phi_inf, y.max() + 0.02))
    try:
        if free_phi_inf:
            p0 = (max(phi_inf, float(y.max()) + 0.02), C0, a0)
            popt, pcov = optimize.curve_fit(_model, d, y, p0=p0, sigma=s,
                                            absolute_sigma=absolute_sigma, maxfev=20000)
            pi, C, alpha = popt
            pi_err, C_err, a_err = np.sqrt(np.diag(pcov))
        else:
            pi = float(phi_inf)
            f = lambda x, C, alpha: _model(x, pi, C, alpha)  # noqa: E731
            popt, pcov = optimize.curve_fit(f, d, y, p0=(C0, a0), sigma=s,
                                            absolute_sigma=absolute_sigma, maxfev=20000)
            C, alpha = popt
            C_err, a_err = np.sqrt(np.diag(pcov))
            pi_err = 0.0
    except (RuntimeError, ValueError, optimize.OptimizeWarning) as exc:
        raise ParameterError(f"Eq. 12 fit did not converge{what}: {exc}") from None
    return pi, C, alpha, pi_err, C_err, a_err, pcov


def fit_experiment(samples=None, phi_inf=PHI_INF_DEFAULT, free_phi_inf=False,
                   exclude=()):
    """Fit Eq. 12 to the measured packing fractions (``data/samples.csv``).

    Parameters
    ----------
    samples : DataFrame, str, Path or None
        Sample table as from :func:`analysis.sample.psd.load_samples` (columns ``mean_d_um``,
        ``phi_exp``), or the path of such a CSV; None: ``data/samples.csv``.
    phi_inf, free_phi_inf
        As in :func:`fit_eq12`.
    exclude : sequence of str
        Sample letters to leave out.

    Returns
    -------
    Eq12Fit
        Unweighted fit (the paper gives no uncertainties), label ``"experiment"``.
    """
    from analysis.sample.psd import load_samples

    if samples is None:
        table = load_samples(SAMPLES_CSV)
    elif isinstance(samples, (str, Path)):
        table = load_samples(samples)
    else:
        table = samples
    for col in ("mean_d_um", "phi_exp"):
        if col not in table.columns:
            raise ParameterError(f"sample table lacks the column {col!r}")
    keep = ~pd.Index(table.index).astype(str).isin([str(e) for e in exclude])
    t = table[keep]
    return fit_eq12(t["mean_d_um"].to_numpy(float), t["phi_exp"].to_numpy(float),
                    phi_inf=phi_inf, free_phi_inf=free_phi_inf, label="experiment")


def _floats(values) -> np.ndarray:
    """``values`` (a number, None or an array of them, strings allowed) as floats, NaN
    where not a number."""
    flat = pd.to_numeric(pd.Series(np.ravel(np.asarray(values, dtype=object))), errors="coerce")
    return flat.to_numpy(float).reshape(np.shape(values))


def core_seconds(core_s, wall_s, mpi_ranks=1):
    """Core-seconds a run cost: its CPU time over all segments and ranks (``core_s``, s)
    where recorded, else wall time (s) x MPI ranks.  CPU time does not count the waits of
    a shared machine, where wall time does (a run beside two others on 2 cores takes
    1.5 times its CPU time in wall time, or far more if niced).

    Parameters
    ----------
    core_s, wall_s, mpi_ranks : float or array_like, broadcastable
        NaN, None or <= 0 in ``core_s`` means not recorded; ranks NaN or None count as 1.

    Returns
    -------
    float or ndarray
        Core-seconds; NaN where neither is known.
    """
    core, wall, ranks = (_floats(v) for v in (core_s, wall_s, mpi_ranks))
    ranks = np.where(np.isfinite(ranks) & (ranks > 0), ranks, 1.0)
    out = np.where(np.isfinite(core) & (core > 0), core, wall * ranks)
    return float(out) if out.ndim == 0 else out


def core_hours(res) -> pd.Series:
    """Measured core-hours of each run of a results table (``res`` has ``wall_s``, and
    ``core_s`` and ``mpi_ranks`` where recorded): :func:`core_seconds` / 3600."""
    missing = pd.Series(np.nan, index=res.index)
    return pd.Series(core_seconds(res.get("core_s", missing).to_numpy(), res["wall_s"].to_numpy(),
                                  res.get("mpi_ranks", missing).to_numpy()),
                     index=res.index) / 3600.0


def read_results(results) -> pd.DataFrame:
    """A results table (``results.csv`` of a batch) as a DataFrame.

    Parameters
    ----------
    results : DataFrame, str or Path
        The table itself or its path.

    Raises
    ------
    ParameterError
        If the file does not exist, cannot be parsed, or lacks ``model``, ``mean_d_um``
        or ``phi_mean``.
    """
    if isinstance(results, pd.DataFrame):
        df = results.copy()
        where = "results table"
    else:
        path = Path(results)
        where = str(path)
        if not path.exists():
            raise ParameterError(f"results table {path} does not exist")
        try:
            df = pd.read_csv(path)
        except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise ParameterError(f"{path}: cannot read results table ({exc})") from None
    missing = [c for c in ("model", "mean_d_um", "phi_mean") if c not in df.columns]
    if missing:
        raise ParameterError(f"{where}: missing column(s) {', '.join(missing)}")
    df["model"] = df["model"].astype(str).str.strip()
    if "sample" in df.columns:
        df["sample"] = df["sample"].astype(str).str.strip()
    if "relaxed" in df.columns:
        df["relaxed"] = df["relaxed"].map(_as_bool)
    return df


def _as_bool(v):
    if isinstance(v, str):
        return v.strip().lower() in ("true", "1", "yes")
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return False
    return bool(v)


def fit_results(results_df, model, phi_inf=PHI_INF_DEFAULT, free_phi_inf=False,
                use_sigma=True, relaxed_only=False, per_sample=False):
    """Fit Eq. 12 to the simulated packing fractions of one model set.

    One point per sample: the mean over its seeds (:func:`seed_means`) at the mean of the
    runs' ``<d>``, weighted by the seed scatter (:func:`seed_sigma`, the rule of the module
    notes).

    Parameters
    ----------
    results_df : DataFrame, str or Path
        Results table (one row per run; columns ``model``, ``mean_d_um``, ``phi_mean``
        and optionally ``sample``, ``phi_std``, ``relaxed``), or its path.
    model : {'none', 'jkr', 'jkr+vdw'}
        Model set whose samples are fitted.
    phi_inf, free_phi_inf
        As in :func:`fit_eq12`.
    use_sigma : bool
        Weight the samples (:func:`seed_sigma`); False: unweighted, errors scaled by the
        reduced chi-square.
    relaxed_only : bool
        Use only rows with ``relaxed == True``.
    per_sample : bool
        Weight the samples with seeds by their own seed SD (:func:`seed_sigma`).

    Returns
    -------
    Eq12Fit
        Label = ``model``; ``weighting`` says how the samples were weighted.

    Raises
    ------
    ParameterError
        Unknown model, a malformed table, or too few samples for the fit.
    """
    if model not in MODELS:
        raise ParameterError(f"unknown model {model!r} (choose from {', '.join(MODELS)})")
    df = read_results(results_df)
    sel = df[df["model"] == model]
    if relaxed_only and "relaxed" in sel.columns:
        sel = sel[sel["relaxed"]]
    return fit_cells(seed_means(sel), phi_inf=phi_inf, free_phi_inf=free_phi_inf,
                     use_sigma=use_sigma, per_sample=per_sample, label=model)


def fit_cells(cells, phi_inf=PHI_INF_DEFAULT, free_phi_inf=False, use_sigma=True,
              per_sample=False, label=""):
    """Eq. 12 fitted to the seed means of one curve (rows of :func:`seed_means`), each
    weighted by the seed scatter (:func:`seed_sigma`); the arguments as in
    :func:`fit_results` and :func:`fit_eq12`."""
    sigma, absolute, how = (seed_sigma(cells, per_sample) if use_sigma
                            else (None, False, "unweighted"))
    f = fit_eq12(cells["mean_d_um"].to_numpy(float), cells["phi"].to_numpy(float), sigma=sigma,
                 phi_inf=phi_inf, free_phi_inf=free_phi_inf, absolute_sigma=absolute,
                 label=label)
    return dataclasses.replace(f, weighting=how)


def seed_sigma(cells, per_sample=False):
    """Standard errors of the seed means of one model set, the weights of its Eq. 12 fit.

    Every cell: ``s_pool / sqrt(n)``, ``s_pool`` the pooled seed standard deviation of
    the cells with ``n >= 2`` seeds (module notes); ``per_sample``: a cell's own
    ``s / sqrt(n)`` where it has seeds that differ, ``s_pool / sqrt(n)`` elsewhere.  With
    no seed scatter in the set, the mean sub-box spread ``phi_std_sub / sqrt(n)`` as
    relative weights, when every cell has one.

    Parameters
    ----------
    cells : DataFrame
        Output of :func:`seed_means` for one model set (``phi_sem``, ``n_seeds``,
        ``phi_std_sub``).
    per_sample : bool
        Weight the cells with seeds by their own seed SD.

    Returns
    -------
    (ndarray or None, bool, str)
        ``sigma`` per cell (None: unweighted), whether it is absolute (standard errors)
        and the rule in words.
    """
    n = cells["n_seeds"].to_numpy(float)
    sd = cells["phi_sem"].to_numpy(float) * np.sqrt(n)
    seeded = (n >= 2) & np.isfinite(sd)
    if seeded.any() and np.sum((n[seeded] - 1) * sd[seeded] ** 2) > 0:
        s_pool = math.sqrt(np.sum((n[seeded] - 1) * sd[seeded] ** 2) / np.sum(n[seeded] - 1))
        own = seeded & (sd > 0) if per_sample else np.zeros(n.size, bool)
        sigma = np.where(own, sd, s_pool) / np.sqrt(n)
        how = (f"seed standard errors, pooled seed SD {s_pool:.3g} over "
               f"{int(seeded.sum())} sample(s) with seeds")
        return sigma, True, ("own " + how) if per_sample else how
    sub = cells["phi_std_sub"].to_numpy(float)
    if sub.size and np.all(np.isfinite(sub) & (sub > 0)):
        return sub / np.sqrt(n), False, "sub-box spread phi_std (relative; no seed scatter)"
    return None, False, "unweighted (no seed scatter, no sub-box spread)"


def fit_sets(results=None, samples=None, phi_inf=PHI_INF_DEFAULT):
    """Eq. 12 fits of the experiment and of every model set of a results table, each
    with ``Phi_inf`` fixed and free (:func:`fit_experiment`, :func:`fit_results`).

    Parameters
    ----------
    results : DataFrame, str, Path or None
        Results table (:func:`read_results`); None: the experiment only.
    samples : DataFrame, str, Path or None
        Sample table, as in :func:`fit_experiment`.
    phi_inf : float
        The fixed ``Phi_inf`` (and the start value of the free fits).

    Returns
    -------
    dict
        ``{(data, free_phi_inf): Eq12Fit or ParameterError}`` with ``data`` either
        ``"experiment"`` or a model of :data:`MODELS` present in ``results`` (in that
        order, fixed before free); a fit that cannot be made holds the ParameterError
        that says why (too few points, no convergence).
    """
    fits = {}
    for free in (False, True):
        try:
            fits["experiment", free] = fit_experiment(samples, phi_inf=phi_inf,
                                                      free_phi_inf=free)
        except ParameterError as exc:
            fits["experiment", free] = exc
    if results is None:
        return fits
    res = read_results(results)
    for model in (m for m in MODELS if m in set(res["model"])):
        for free in (False, True):
            try:
                fits[model, free] = fit_results(res, model, phi_inf=phi_inf,
                                                free_phi_inf=free)
            except ParameterError as exc:
                fits[model, free] = exc
    return fits


def adhesion_rule(results) -> str:
    """The adhesion scaling (``--adhesion-scaling``) the runs of a results table ran with,
    e.g. ``"similar"`` or ``"none, similar"``; a run that records none ran with γ and A_H
    kept, ``"none"`` (the rule of the runs made before the column existed)."""
    df = read_results(results)
    if "adhesion_scaling" not in df.columns:
        return "none"
    rules = sorted({str(v) for v in df["adhesion_scaling"].fillna("none")})
    return ", ".join(rules)


def seed_means(results, keys=()) -> pd.DataFrame:
    """Packing fraction of each model set and sample, averaged over its runs (seeds).

    For the ``n`` runs of one cell (model, sample) with finite ``phi_mean`` (Eq. 11):
    ``phi = mean(phi_mean)`` and ``phi_sem = s / sqrt(n)``, ``s`` their standard
    deviation with ``ddof = 1`` (NaN when ``n = 1``).  Without a ``sample`` column a cell
    is one ``mean_d_um``.

    Parameters
    ----------
    results : DataFrame, str or Path
        Results table (:func:`read_results`).
    keys : sequence of str
        Further columns of the table that split a cell (e.g. the release speed), kept in
        the output after ``sample``, in that order of sorting.

    Returns
    -------
    DataFrame
        One row per cell, models in the order of :data:`MODELS` (others after them),
        then ``keys``, sizes ascending; columns ``model``, ``sample``, ``mean_d_um`` (um, mean over the
        runs), ``phi``, ``phi_sem``, ``n_seeds`` (runs), ``phi_std_sub`` (mean of the
        runs' ``phi_std``, the spread over the four sub-boxes; NaN without that column)
        and ``relaxed`` (every run relaxed; True without that column).
    """
    df = read_results(results)
    runs = pd.DataFrame({
        "model": df["model"],
        "sample": (df["sample"] if "sample" in df.columns
                   else df["mean_d_um"].map(lambda v: f"{float(v):g}")),
        "mean_d_um": pd.to_numeric(df["mean_d_um"], errors="coerce"),
        "phi": pd.to_numeric(df["phi_mean"], errors="coerce"),
        "phi_std_sub": (pd.to_numeric(df["phi_std"], errors="coerce")
                        if "phi_std" in df.columns else np.nan),
        "relaxed": df["relaxed"] if "relaxed" in df.columns else True,
        **{k: df[k] for k in keys}})
    runs = runs[np.isfinite(runs["phi"])]
    cells = (runs.groupby(["model", "sample", *keys], sort=False)
             .agg(mean_d_um=("mean_d_um", "mean"), phi=("phi", "mean"),
                  phi_sd=("phi", "std"), n_seeds=("phi", "size"),
                  phi_std_sub=("phi_std_sub", "mean"), relaxed=("relaxed", "all"))
             .reset_index())
    cells["phi_sem"] = cells["phi_sd"] / np.sqrt(cells["n_seeds"])
    order = {m: k for k, m in enumerate(MODELS)}
    cells["_order"] = cells["model"].map(lambda m: order.get(m, len(order)))
    cells = cells.sort_values(["_order", "model", *keys, "mean_d_um"], kind="stable")
    return cells[["model", "sample", *keys, "mean_d_um", "phi", "phi_sem", "n_seeds",
                  "phi_std_sub", "relaxed"]].reset_index(drop=True)


def rms_to_experiment(cells, samples) -> pd.DataFrame:
    """RMS distance of each model set's seed means to the measured packing fraction,
    ``sqrt(mean over samples of (phi - phi_exp)^2)``, over the published samples present.

    Parameters
    ----------
    cells : DataFrame
        Output of :func:`seed_means`.
    samples : DataFrame
        Sample table indexed by letter with ``phi_exp`` (as from
        :func:`analysis.sample.psd.load_samples`).

    Returns
    -------
    DataFrame
        Indexed by model (in the order of ``cells``); columns ``n_samples`` (published
        samples with a mean) and ``rms`` (NaN when ``n_samples = 0``).
    """
    exp = cells["sample"].map(pd.to_numeric(samples["phi_exp"], errors="coerce"))
    sq = (cells["phi"] - exp) ** 2
    g = sq.groupby(cells["model"], sort=False)
    return pd.DataFrame({"n_samples": g.count(), "rms": np.sqrt(g.mean())})
