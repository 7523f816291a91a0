"""Stiffness (and box, seed) convergence of the quick preset.

The quick preset softens Y by a factor S per sample.  It stands for the paper preset only
if Phi no longer depends on S there: ``studies/convergence.csv`` runs jkr+vdw depositions
of samples a, e, i at several ``stiffness_scale`` = 1/S (and a larger box, and other
seeds), and this module reads their results table.

* :func:`convergence_table`: one row per run (scale, box, seed, Phi, std, how it relaxed);
* :func:`convergence_summary`: per sample, Phi at each scale against the stiffest one, with
  the seed-to-seed scatter and the standard error of the 4 sub-boxes as yardsticks;
* :func:`stiffness_trend`: per sample, the least-squares line Phi = Phi_1 + b log10(Y_used/Y)
  through the runs of the main box and bed (one intercept per seed), extrapolated to the
  real stiffness;
* :func:`paired_differences`: Phi(scale) - Phi(quick) over the seeds run at both (the
  same particles and placement, so the seed-to-seed scatter cancels);
* :func:`tolerance_verdict`: whether a difference and its standard error meet the issue's
  tolerance, fail it, or leave it open;
* :func:`figure_convergence`: Phi versus Y_used/Y (PNG and PDF).

Phi is Eq. 11 (``phi_mean``); ``phi_std`` is the std over the 4 lateral sub-boxes, so the
standard error of the mean is ``phi_std / 2``.  NumPy/pandas/matplotlib only.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.errors import ParameterError
from analysis.post.fit import adhesion_rule, read_results
from analysis.post.paired import paired_difference

__all__ = ["convergence_table", "convergence_summary", "stiffness_trend", "paired_differences",
           "tolerance_verdict", "figure_convergence", "TOLERANCE"]

TOLERANCE = 0.02
"""|Phi(quick) - Phi(converged)| the issue allows."""

SUB_BOXES = 4


def _main_box(g: pd.DataFrame) -> tuple[float, pd.DataFrame]:
    """A sample's most common box_factor and its runs in its most common bed depth (the
    geometry the stiffness comparisons use; other boxes and beds are shown apart)."""
    box = g["box_factor"].mode().iloc[0]
    g = g[g["box_factor"] == box]
    beds = g["bed_depth_factor"]
    if beds.notna().any():
        bed = beds.mode().iloc[0]
        g = g[beds.fillna(bed) == bed]
    return box, g


def convergence_table(results) -> pd.DataFrame:
    """One row per run of a convergence batch, sorted by sample, box, scale, seed.

    Parameters
    ----------
    results : str, Path or DataFrame
        ``results.csv`` of ``powderpack batch studies/convergence.csv``.

    Returns
    -------
    DataFrame
        Columns ``sample, stiffness_scale`` (Y_used/Y), ``softening`` (S = 1/scale),
        ``box_factor, bed_depth_factor`` (NaN when the table has none), ``seed,
        n_particles, phi, phi_std, phi_sem`` (std/2),
        ``phi_exact, relaxed_by, wall_min``.
    """
    df = read_results(results)
    need = ("sample", "stiffness_scale", "box_factor", "seed", "phi_mean", "phi_std")
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ParameterError(f"convergence table lacks column(s) {', '.join(missing)}")
    out = pd.DataFrame({
        "sample": df["sample"].astype(str),
        "stiffness_scale": df["stiffness_scale"].astype(float),
        "softening": 1.0 / df["stiffness_scale"].astype(float),
        "box_factor": df["box_factor"].astype(float),
        "bed_depth_factor": df.get("bed_depth_factor", pd.Series(np.nan, index=df.index)).astype(float),
        "seed": df["seed"].astype(int),
        "n_particles": df.get("n_particles", pd.Series(np.nan, index=df.index)),
        "phi": df["phi_mean"].astype(float),
        "phi_std": df["phi_std"].astype(float),
        "phi_sem": df["phi_std"].astype(float) / np.sqrt(SUB_BOXES),
        "phi_exact": df.get("phi_exact_mean", pd.Series(np.nan, index=df.index)),
        "relaxed_by": df.get("relaxed_by", pd.Series("", index=df.index)),
        "wall_min": df.get("wall_s", pd.Series(np.nan, index=df.index)) / 60.0,
    })
    return out.sort_values(["sample", "box_factor", "bed_depth_factor", "stiffness_scale",
                            "seed"]).reset_index(drop=True)


def convergence_summary(results, quick_scales: dict | None = None) -> pd.DataFrame:
    """Per sample and scale (in the sample's most common box), Phi against the stiffest.

    Parameters
    ----------
    results : str, Path or DataFrame
        Convergence results table.
    quick_scales : dict, optional
        ``{sample: stiffness_scale}`` of the quick preset (e.g. from
        ``results/quick/results.csv``); marks the quick row.

    Returns
    -------
    DataFrame
        ``sample, box_factor, stiffness_scale, n_seeds, phi`` (mean over seeds),
        ``seed_std`` (std over seeds, ddof = 1, NaN for one seed), ``phi_sem`` (of the
        seed-1 run), ``delta_to_stiffest`` and ``is_quick``.  The difference is resolved
        only where it exceeds both yardsticks; ``TOLERANCE`` is the issue's 0.02.
    """
    tab = convergence_table(results)
    rows = []
    for sample, g in tab.groupby("sample"):
        box, g = _main_box(g)
        per = g.groupby("stiffness_scale")
        stiffest = max(per.groups)
        phi_ref = per.get_group(stiffest)["phi"].mean()
        for scale, h in per:
            s1 = h[h["seed"] == h["seed"].min()]
            rows.append({
                "sample": sample, "box_factor": box, "stiffness_scale": scale,
                "n_seeds": len(h), "phi": h["phi"].mean(),
                "seed_std": h["phi"].std(ddof=1) if len(h) > 1 else np.nan,
                "phi_sem": float(s1["phi_sem"].iloc[0]),
                "delta_to_stiffest": h["phi"].mean() - phi_ref,
                "is_quick": bool(quick_scales and np.isclose(quick_scales.get(sample, np.nan), scale)),
            })
    return pd.DataFrame(rows)


def tolerance_verdict(difference, standard_error, tolerance: float = TOLERANCE) -> np.ndarray:
    """Does |difference| <= tolerance hold, at one standard error?

    ``"yes"`` where |d| + se <= tolerance, ``"no"`` where |d| - se > tolerance, ``"open"``
    where the one-s.e. interval straddles the tolerance; ``"–"`` where d or se is NaN.

    Parameters
    ----------
    difference, standard_error : array_like, shape (n,)
        E.g. quick - Phi(Y) and its standard error (packing fraction, dimensionless).
    tolerance : float
        The allowed |difference| (the issue's 0.02).

    Returns
    -------
    ndarray of str, shape (n,)
    """
    d = np.abs(np.atleast_1d(np.asarray(difference, dtype=float)))
    se = np.atleast_1d(np.asarray(standard_error, dtype=float))
    if np.any(se < 0):
        raise ParameterError(f"standard_error={se[se < 0][0]}: must be >= 0")
    out = np.where(d + se <= tolerance, "yes", np.where(d - se > tolerance, "no", "open"))
    return np.where(np.isfinite(d) & np.isfinite(se), out, "–")


def stiffness_trend(results, quick_scales: dict | None = None, measure: str = "phi",
                    seed_effects: bool = True) -> pd.DataFrame:
    """Per sample, Phi = Phi_1,seed + b log10(Y_used/Y) fitted by least squares to the runs
    of the sample's most common box and bed (equal weights), and what it says about the
    quick preset.

    With ``seed_effects`` (default) each seed has its own intercept, so the slope b is
    measured within seeds, as a paired difference is: a seed fixes the particles, and
    the stiffness changes only the dynamics.  Seeds run at a single scale carry no
    information on b and are left out (they would otherwise pull b by their packing's
    scatter).  Without it, one line through all runs (the seed scatter enters b).

    Phi_1 is the line at Y_used = Y (the paper's stiffness), an extrapolation beyond the
    stiffest run; with seed effects, the mean of the seeds' intercepts.  The standard
    errors come from the residual scatter, not from the sub-box std.

    Parameters
    ----------
    results : str, Path or DataFrame
        Convergence results table.
    quick_scales : dict, optional
        ``{sample: stiffness_scale}`` of the quick preset.
    measure : {"phi", "phi_exact"}
        Eq. 11 (whole spheres by centre) or the sphere-slab intersection.

    Returns
    -------
    DataFrame
        ``sample, n_runs, n_seeds, n_scales, scale_min, scale_max, slope_per_decade, slope_se,
        phi_at_Y, phi_at_Y_se, residual_std, quick_scale, quick_minus_phi_at_Y`` and
        ``quick_minus_phi_at_Y_se`` (= b log10(quick) and its s.e.; NaN without a quick
        scale), and ``within_tolerance`` (:func:`tolerance_verdict` of the two).  Samples
        with fewer than two scales, or no residual degree of freedom, are left out.
    """
    if measure not in ("phi", "phi_exact"):
        raise ParameterError(f"measure={measure!r}: use 'phi' (Eq. 11) or 'phi_exact'")
    tab = convergence_table(results)
    rows = []
    for sample, g in tab.groupby("sample"):
        box, g = _main_box(g)
        x = np.log10(g["stiffness_scale"].to_numpy())
        y = g[measure].to_numpy(dtype=float)
        seeds = g["seed"].to_numpy()
        if seed_effects:    # a seed that has one scale only informs its own intercept
            keep = np.isin(seeds, [k for k in np.unique(seeds) if len(np.unique(x[seeds == k])) > 1])
            x, y, seeds = x[keep], y[keep], seeds[keep]
            levels = np.unique(seeds)
            intercepts = (seeds[:, None] == levels[None, :]).astype(float)
        else:
            intercepts = np.ones((len(y), 1))
        if len(np.unique(x)) < 2 or len(y) < intercepts.shape[1] + 2:
            continue
        design = np.column_stack([intercepts, x])
        coef, *_ = np.linalg.lstsq(design, y, rcond=None)
        resid = y - design @ coef
        dof = len(y) - design.shape[1]
        sigma2 = float(resid @ resid) / dof
        cov = sigma2 * np.linalg.inv(design.T @ design)
        k = intercepts.shape[1]
        mean_of = np.r_[np.full(k, 1.0 / k), 0.0]    # Phi(Y): the mean of the seeds' intercepts
        q = (quick_scales or {}).get(sample, np.nan)
        lq = np.log10(q) if np.isfinite(q) else np.nan
        rows.append({
            "sample": sample, "box_factor": box, "n_runs": len(y), "n_seeds": len(np.unique(seeds)), "n_scales": len(np.unique(x)),
            "scale_min": float(10 ** x.min()), "scale_max": float(10 ** x.max()),
            "slope_per_decade": float(coef[-1]), "slope_se": float(np.sqrt(cov[-1, -1])),
            "phi_at_Y": float(mean_of @ coef), "phi_at_Y_se": float(np.sqrt(mean_of @ cov @ mean_of)),
            "residual_std": float(np.sqrt(sigma2)), "quick_scale": q,
            "quick_minus_phi_at_Y": float(coef[-1] * lq),
            "quick_minus_phi_at_Y_se": float(abs(lq) * np.sqrt(cov[-1, -1])),
        })
    out = pd.DataFrame(rows)
    if len(out):
        out["within_tolerance"] = tolerance_verdict(out["quick_minus_phi_at_Y"],
                                                    out["quick_minus_phi_at_Y_se"])
    return out


def paired_differences(results, quick_scales: dict) -> pd.DataFrame:
    """Per sample and scale, Phi(scale) - Phi(quick scale) averaged over the seeds run at
    both, in the sample's most common box.

    A seed fixes the particles and their placement, and the stiffness changes only the
    dynamics, so the paired difference is free of the seed-to-seed scatter of the
    packing (which is what limits an unpaired comparison).

    Returns
    -------
    DataFrame
        ``sample, stiffness_scale, quick_scale, n_pairs, seeds`` (comma-separated),
        ``mean_difference``, ``difference_se`` (std / sqrt(n), ddof = 1; NaN for one
        pair) and ``differences`` (comma-separated, seed order).
    """
    tab = convergence_table(results)
    rows = []
    for sample, g in tab.groupby("sample"):
        q = (quick_scales or {}).get(sample)
        if q is None:
            continue
        box, g = _main_box(g)
        quick = g[np.isclose(g["stiffness_scale"], q)]
        ref = dict(zip(quick["seed"], quick["phi"]))
        for scale, h in g.groupby("stiffness_scale"):
            if np.isclose(scale, q):
                continue
            diff = paired_difference(dict(zip(h["seed"], h["phi"])), ref)
            if not diff.n_pairs:
                continue
            rows.append({"sample": sample, "stiffness_scale": scale, "quick_scale": q,
                         "n_pairs": diff.n_pairs, "seeds": ",".join(map(str, diff.seeds)),
                         "mean_difference": diff.mean, "difference_se": diff.se,
                         "differences": ",".join(f"{v:+.4f}" for v in diff.differences)})
    return pd.DataFrame(rows)


def parse_quick_scales(text: str | None) -> dict:
    """``"a=0.05,b=0.02"`` -> ``{"a": 0.05, "b": 0.02}`` (stiffness_scale = Y used / Y).

    For samples whose quick run is not in the quick results table yet (sample a: its quick
    scale was run in the convergence study only).  Empty or None gives ``{}``."""
    out = {}
    for item in filter(None, (t.strip() for t in (text or "").split(","))):
        sample, sep, value = item.partition("=")
        try:
            scale = float(value) if sep and sample.strip() else np.nan
        except ValueError:
            scale = np.nan
        if not (np.isfinite(scale) and 0.0 < scale <= 1.0):
            raise ParameterError(f"quick scale {item!r}: use SAMPLE=S with 0 < S <= 1, "
                                 "e.g. a=0.05")
        out[sample.strip()] = scale
    return out


def quick_scales_from(results, extra: dict | None = None) -> dict:
    """``{sample: stiffness_scale}`` of a quick results table (first row per sample), plus
    ``extra`` for samples the table lacks.  An ``extra`` scale that contradicts the table is
    an error: the table holds what the quick preset actually ran."""
    out = {}
    if results is not None:
        df = read_results(results)
        if "stiffness_scale" in df.columns:
            out = {str(s): float(g["stiffness_scale"].iloc[0]) for s, g in df.groupby("sample")}
    for sample, scale in (extra or {}).items():
        if sample in out and not np.isclose(out[sample], scale):
            raise ParameterError(f"quick scale {sample}={scale:g} contradicts the quick "
                                 f"results table, which ran {sample} at {out[sample]:g}")
        out.setdefault(sample, float(scale))
    return out


def figure_convergence(results, path_stem, quick_scales: dict | None = None,
                       quick_label="quick preset"):
    """Phi (Eq. 11) versus Y_used/Y, one panel per sample; writes PNG and PDF.

    Filled circles: seed 1 in the sample's main box and bed, error bar = sub-box standard
    error; open circles: other seeds; other markers: other boxes or beds (shifted right by
    a factor 1.12 per geometry, so as not to hide the seeds at the same scale); dashed: the line of
    :func:`stiffness_trend`.  The dotted line marks the quick preset's scale, labelled
    ``quick_label`` (which table it is taken from); the title names the adhesion scaling
    the runs ran with.  Returns the two paths."""
    from analysis.post.canvas import save_figure
    from matplotlib.figure import Figure
    from matplotlib.ticker import NullFormatter

    tab = convergence_table(results)
    trend = stiffness_trend(results, quick_scales)
    samples = sorted(tab["sample"].unique())
    all_scales = tab["stiffness_scale"].to_numpy()
    x_lo, x_hi = all_scales.min() / 1.6, all_scales.max() * 1.6
    x_ticks = [v for v in (1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
               if x_lo <= v <= x_hi]
    fig = Figure(figsize=(max(6.0, 3.2 * len(samples) + 0.6), 3.6))
    axes = fig.subplots(1, len(samples), sharey=True, squeeze=False)[0]
    for ax, sample in zip(axes, samples):
        g = tab[tab["sample"] == sample]
        box, in_main = _main_box(g)
        seed1 = g["seed"].min()
        main = in_main[in_main["seed"] == seed1]
        other_seeds = in_main[in_main["seed"] != seed1]
        other_geometry = g.drop(in_main.index)
        bed = main["bed_depth_factor"].iloc[0] if len(main) else np.nan
        ax.errorbar(main["stiffness_scale"], main["phi"], yerr=main["phi_sem"], fmt="o", color="#2ca02c",
                    ms=5, capsize=2, label=f"seed {int(seed1)}, box {box:g}⟨d⟩"
                    + ("" if not np.isfinite(bed) else f", bed {bed:g}⟨d⟩"))
        if len(other_seeds):
            ax.plot(other_seeds["stiffness_scale"], other_seeds["phi"], "o", mfc="none", color="#2ca02c",
                    ms=6, label="other seeds")
        markers = iter("sD^v<>")
        for k, ((b, d), h) in enumerate(other_geometry.groupby(["box_factor", "bed_depth_factor"],
                                                                dropna=False)):
            # drawn a little right of their scale, so as not to hide the seeds there
            ax.errorbar(h["stiffness_scale"] * 1.12 ** (k + 1), h["phi"], yerr=h["phi_sem"],
                        fmt=next(markers, "s"),
                        color="#9467bd" if b != box else "#d62728", ms=5, capsize=2,
                        label=f"box {b:g}⟨d⟩" + ("" if not np.isfinite(d) else f", bed {d:g}⟨d⟩"))
        line = trend[trend["sample"] == sample]
        if len(line):
            t = line.iloc[0]
            xs = np.geomspace(t["scale_min"], t["scale_max"], 20)
            ax.plot(xs, t["phi_at_Y"] + t["slope_per_decade"] * np.log10(xs), "--", color="#2ca02c", lw=1,
                    label=f"fit, {t['slope_per_decade']:+.3f} per decade")
        if quick_scales and sample in quick_scales:
            ax.axvline(quick_scales[sample], color="0.4", ls=":", lw=1, label=quick_label)
        ax.set_xlim(x_lo, x_hi)    # one range for all panels: a single-scale sample too
        ax.set_xscale("log")
        ax.set_xticks(x_ticks, [f"{v:g}" for v in x_ticks])
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_title(f"sample {sample}, jkr+vdw", fontsize=10)
        ax.set_xlabel(r"stiffness used $Y_\mathrm{used}/Y$")
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(fontsize=7, loc="best")
    axes[0].set_ylabel(r"packing fraction $\Phi$ (Eq. 11)")
    rule = adhesion_rule(results)
    kept = " (γ and A_H kept)" if rule == "none" else ""
    fig.suptitle(f"Fig. 4  Quick preset: packing fraction versus stiffness, adhesion scaling "
                 f"{rule}{kept}", fontsize=11)
    fig.tight_layout()
    return save_figure(fig, path_stem)

