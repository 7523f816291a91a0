"""Packing under a release speed: the adhesion-number map and the size trend under pouring.

Runs released at a speed ``U0`` (``powderpack run --release-velocity``; or each particle at
its terminal speed with air drag, ``release_terminal``) carry ``release_velocity_m_s``,
``impact_speed_m_s`` (the ``U`` of Ad), ``adhesion_number`` (with the surface energy as
used) and ``adhesion_number_material`` (with the material's: the number that the
``similar`` softening reproduces, the Ad of this module), Ad = w / (2 rho_p U^2 R) with
w = 2 gamma (Liu, Li, Baule, Makse, Soft Matter 11 (2015) 6492).

* :func:`summary`: one cell per bed (a sample, or a one-size bed ``diameter_um``), model and
  release rule: mean of Eq. 11's ``phi_mean`` over the seeds, its standard error, the seed
  count and Ad (:func:`analysis.post.fit.seed_means`);
* :func:`figure_ad`: Phi against Ad (log), one marker per model, one colour per bed, the
  standard error over the seeds as error bars, and the regime boundaries of Liu et al.,
  Ad ~ 1 and Ad ~ 20 (:data:`LIU_BOUNDARIES`);
* :func:`curve_fits` and :func:`figure_size`: Phi against <d> like Fig. 3, one curve per
  model and rule, the experiment (data/samples.csv ``phi_exp``) marked, each curve's Eq. 12
  fit (Phi_inf = 0.64 fixed, weighted by the seed scatter:
  :func:`analysis.post.fit.fit_cells`; C, alpha, r) and the RMS distance of its seed means
  to the experiment (:func:`analysis.post.fit.rms_to_experiment`).

Command line (``make adhesion-number``, ``make pouring``)::

    python -m analysis.post.pouring --results runs/pouring/results.csv --out figures [--stem S]

writes ``<stem>_ad.png/.pdf``, ``<stem>_size.png/.pdf`` (when the table holds published
samples) and the summary ``<stem>.csv`` into ``--out``, ``<stem>`` by default
``fig_<folder of the table>`` (``fig_pouring``, ``fig_adhesion_number``); the report takes
each table with ``python -m analysis.post.report --pouring RESULTS.csv`` (repeatable) and
finds its figures by that name.  Sizes in um, speeds in m/s.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from analysis.errors import ParameterError
from analysis.post.canvas import save_figure
from analysis.post.figures import sample_letters
from analysis.post.fit import (PHI_INF_DEFAULT, SET_NAME, core_hours, fit_cells, read_results,
                               rms_to_experiment, seed_means)
from analysis.sample.rebound import run_rebound_share

__all__ = ["LIU_BOUNDARIES", "AD_COLUMN", "read_pouring", "rule_label", "summary",
           "curve_fits", "ad_figure", "size_figure", "figure_ad", "figure_size", "default_stem",
           "main"]

AD_COLUMN = "adhesion_number_material"
"""The Ad of the analysis: with the material's surface energy (module notes)."""

LIU_BOUNDARIES = (1.0, 20.0)
"""Ad at which Liu et al. (2015) find the packing to leave the non-adhesive limit (~1)
and to saturate at its adhesive loose value (~20)."""

REQUIRED = ("release_velocity_m_s", AD_COLUMN)
_MARKERS = {"none": "s", "jkr": "^", "jkr+vdw": "D"}
_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
            "#7f7f7f", "#bcbd22", "#17becf")


def _is_true(v) -> bool:
    return str(v).strip().lower() in ("true", "1", "yes")


def drag_law(row) -> str:
    """The air drag law of a run, ``""`` when the drag is off."""
    drag = str(row.get("air_drag", "off"))
    return "" if drag.lower() in ("off", "nan", "none", "") else drag


def rule_label(row) -> str:
    """The release rule of a run: ``"U0 = 1 m/s"`` (``", drag <law>"`` when air drag is on)
    or ``"terminal speed, drag <law>"`` (``release_terminal``)."""
    drag = drag_law(row)
    if _is_true(row.get("release_terminal", False)):
        return f"terminal speed, drag {drag or 'on'}"
    u0 = pd.to_numeric(row.get("release_velocity_m_s", 0.0), errors="coerce")
    u0 = 0.0 if pd.isna(u0) else float(u0)
    return f"U0 = {u0:g} m/s" + (f", drag {drag}" if drag else "")


def _bed_label(row) -> str:
    """A one-size bed is named by its diameter, a sample by its letter."""
    d = pd.to_numeric(row.get("diameter_um", math.nan), errors="coerce")
    return f"{float(d):g} µm" if pd.notna(d) else str(row.get("sample", "?"))


def read_pouring(results) -> pd.DataFrame:
    """A results table of released runs, one row per run, with the columns ``bed`` (sample
    letter or ``"<d> µm"``), ``rule`` (:func:`rule_label`), ``air_drag_on``, ``u0_m_s`` (NaN
    when released at the terminal speed) and, when ``results`` is a file whose run folders lie
    beside it, ``rebound_share`` (analysis.sample.rebound.run_rebound_share: NaN for a run
    without snapshots); ParameterError naming the file and a missing column."""
    df = read_results(results)
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        where = results if isinstance(results, (str, Path)) else "results table"
        raise ParameterError(f"{where}: missing column(s) {', '.join(missing)} (runs of "
                             "powderpack run --release-velocity)")
    rows = [r for _, r in df.iterrows()]
    df["sample"] = [_bed_label(r) for r in rows]
    df["rule"] = [rule_label(r) for r in rows]
    df["air_drag_on"] = [bool(drag_law(r)) for r in rows]
    u0 = pd.to_numeric(df["release_velocity_m_s"], errors="coerce").fillna(0.0)
    terminal = np.array([_is_true(r.get("release_terminal", False)) for r in rows], bool)
    df["u0_m_s"] = u0.where(~terminal, np.nan)
    if isinstance(results, (str, Path)) and "name" in df.columns:    # run folders beside the table
        folder = Path(results).parent
        df["rebound_share"] = [run_rebound_share(folder / str(name)) for name in df["name"]]
    return df


def summary(runs) -> pd.DataFrame:
    """One row per bed, model and rule: ``n_seeds``, ``phi`` and ``phi_sem`` (seed mean of
    ``phi_mean`` and its standard error), ``mean_d_um``, ``ad``, ``air_drag_on`` (1 where
    the air drag is on), ``impact_speed_m_s``,
    ``rebound_share`` (when the runs carry it) and ``core_min`` (the measured cost of a
    run in core-minutes, analysis.post.fit.core_hours; means over the seeds), models in the order
    of ``analysis.post.fit.MODELS``, rules, sizes."""
    runs = read_pouring(runs) if not {"rule", "u0_m_s"} <= set(getattr(runs, "columns", ())) else runs
    cells = seed_means(runs, keys=("rule",))
    extra = {"ad": (AD_COLUMN, "mean"), "u0_m_s": ("u0_m_s", "first"),
             "air_drag_on": ("air_drag_on", "max")}
    if "impact_speed_m_s" in runs.columns:
        extra["impact_speed_m_s"] = ("impact_speed_m_s", "mean")
    if "rebound_share" in runs.columns:
        extra["rebound_share"] = ("rebound_share", "mean")
    if "wall_s" in runs.columns:
        runs = runs.assign(core_min=core_hours(runs) * 60.0)
        extra["core_min"] = ("core_min", "mean")
    numeric = runs.assign(**{c: pd.to_numeric(runs[c], errors="coerce")
                             for c, _ in extra.values()})
    per_cell = numeric.groupby(["model", "sample", "rule"], sort=False).agg(**extra).reset_index()
    return cells.merge(per_cell, on=["model", "sample", "rule"], how="left")


def curve_fits(cells, samples, phi_inf=PHI_INF_DEFAULT) -> pd.DataFrame:
    """Per curve (model and rule) over the published samples: the Eq. 12 fit with
    ``Phi_inf`` fixed, weighted by the seed scatter (``fit``: an Eq12Fit, or the
    ParameterError that says why there is none), and the RMS distance to the experiment."""
    pub = cells[cells["sample"].isin(samples.index.astype(str))]
    rows = []
    for (model, rule), sub in pub.groupby(["model", "rule"], sort=False):
        try:
            f = fit_cells(sub, phi_inf=phi_inf, label=f"{model}, {rule}")
        except ParameterError as exc:
            f = exc
        rms = rms_to_experiment(sub, samples)
        rows.append({"model": model, "rule": rule, "n_samples": len(sub),
                     "rms": float(rms["rms"].iloc[0]), "fit": f})
    return pd.DataFrame(rows, columns=["model", "rule", "n_samples", "rms", "fit"])


def _set(model) -> str:
    return f"set {SET_NAME.get(model, model)}"


def ad_figure(cells) -> Figure:
    """Phi against Ad (log x): marker per model, colour per bed (one bed's release speeds
    joined by a thin line; a rule with air drag as open markers), seed standard errors as
    bars, the regime boundaries of Liu et al. as dotted lines."""
    fig = Figure(figsize=(8.4, 5.2), layout="constrained")
    ax = fig.add_subplot(111)
    beds = list(dict.fromkeys(cells.sort_values("mean_d_um")["sample"]))
    colour = {b: _COLOURS[k % len(_COLOURS)] for k, b in enumerate(beds)}
    ok = cells[np.isfinite(cells["ad"]) & (cells["ad"] > 0)]
    drag = ok["rule"].str.contains("drag")
    for (model, bed), sub in ok[~drag].groupby(["model", "sample"], sort=False):
        sub = sub.sort_values("ad")   # a thin line joins one bed's release speeds
        ax.errorbar(sub["ad"], sub["phi"], yerr=sub["phi_sem"].where(sub["n_seeds"] >= 2),
                    fmt=_MARKERS.get(model, "o") + "-", color=colour[bed], mec="k", mew=0.4,
                    ms=6, lw=0.6, capsize=2.5, label=f"{bed}, {_set(model)}")
    for (model, bed, rule), sub in ok[drag].groupby(["model", "sample", "rule"], sort=False):
        ax.errorbar(sub["ad"], sub["phi"], yerr=sub["phi_sem"].where(sub["n_seeds"] >= 2),
                    fmt=_MARKERS.get(model, "o"), color=colour[bed], mfc="none", mew=1.2, ms=7,
                    capsize=2.5, ls="none", label=f"{bed}, {_set(model)}, {rule}")
    for ad in LIU_BOUNDARIES:
        ax.axvline(ad, color="0.4", ls=":", lw=1.0)
        ax.text(ad, 0.02, f" Ad ≈ {ad:g}", transform=ax.get_xaxis_transform(), fontsize=8,
                color="0.3")
    ax.set_xscale("log")
    ax.set_xlabel("adhesion number Ad = w / (2 ρ_p U² R) (material γ; U: impact speed)")
    ax.set_ylabel("packing fraction Φ (Eq. 11; mean over seeds)")
    ax.set_title("Φ against the adhesion number (dotted: regime boundaries of Liu et al. 2015)",
                 fontsize=10)
    ax.grid(True, which="major", lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig


def _fit_cells_text(row) -> list:
    f = row["fit"]
    name = f"{_set(row['model'])}, {row['rule']}"
    if isinstance(f, ParameterError) or not f.determined:
        return [name, "–", "–", "–", f"{row['rms']:.3f}"]
    return [name, f"{f.C:.3g} ± {f.C_err:.2g}", f"{f.alpha:.3g} ± {f.alpha_err:.2g}",
            f"{f.r:.3f}", f"{row['rms']:.3f}"]


def size_figure(cells, samples, phi_inf=PHI_INF_DEFAULT, curves="release rule") -> Figure:
    """Phi against <d> like Fig. 3: the experiment as open circles, one curve per model
    and rule (seed means, standard errors) with its Eq. 12 fit (Phi_inf fixed), the fit
    parameters and the RMS to the experiment in a table under the plot; ``curves`` names
    what a rule is in the title."""
    fig = Figure(figsize=(10.5, 7.6), layout="constrained")
    ax, ax_tab = fig.subplots(2, 1, height_ratios=(4.4, 1.6))
    ax.scatter(samples["mean_d_um"], samples["phi_exp"], s=55, facecolors="none",
               edgecolors="k", linewidths=1.4, zorder=5, label="experiment")
    sample_letters(ax, samples)
    fits = curve_fits(cells, samples, phi_inf)
    grid = np.linspace(0.8 * float(samples["mean_d_um"].min()),
                       1.1 * float(samples["mean_d_um"].max()), 300)
    pub = cells[cells["sample"].isin(samples.index.astype(str))]
    for k, row in fits.iterrows():
        sub = pub[(pub["model"] == row["model"]) & (pub["rule"] == row["rule"])]
        c = _COLOURS[k % len(_COLOURS)]
        ax.errorbar(sub["mean_d_um"], sub["phi"], yerr=sub["phi_sem"].where(sub["n_seeds"] >= 2),
                    fmt=_MARKERS.get(row["model"], "o"), color=c, mec="k", mew=0.4, ms=6,
                    capsize=2.5, label=f"{_set(row['model'])}, {row['rule']}", zorder=4)
        if not isinstance(row["fit"], ParameterError) and row["fit"].determined:
            ax.plot(grid, row["fit"](grid), color=c, lw=1.2, zorder=3)
    ax.axhline(phi_inf, color="0.5", lw=0.8, ls=":")
    ax.set_ylim(0.0, max(0.7, ax.get_ylim()[1]))    # a fit extrapolated below Phi = 0 is cut off
    ax.set_xlabel(r"volume-weighted mean particle diameter $\langle d\rangle$ (µm)")
    ax.set_ylabel("packing fraction Φ (Eq. 11; mean over seeds)")
    ax.set_title(f"Φ against ⟨d⟩ per {curves}; lines: Eq. 12, Φ∞ = {phi_inf:g} fixed, "
                 "weighted by the seed scatter", fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax_tab.axis("off")
    if len(fits):
        tab = ax_tab.table(cellText=[_fit_cells_text(r) for _, r in fits.iterrows()],
                           colLabels=["curve", "C (µm^α)", "α", "r", "RMS Φ − Φ exp"],
                           loc="upper center", cellLoc="center")
        tab.auto_set_font_size(False)
        tab.set_fontsize(7.6)
    return fig


def figure_ad(cells, path_stem):
    """:func:`ad_figure` written as ``<path_stem>.png`` and ``.pdf``."""
    return save_figure(ad_figure(cells), path_stem)


def figure_size(cells, samples, path_stem, phi_inf=PHI_INF_DEFAULT):
    """:func:`size_figure` written as ``<path_stem>.png`` and ``.pdf``."""
    return save_figure(size_figure(cells, samples, phi_inf), path_stem)


def default_stem(results) -> str:
    """``fig_<folder of the table>``: runs/pouring/results.csv -> ``fig_pouring``."""
    return f"fig_{Path(results).resolve().parent.name}"


def main(argv=None) -> int:
    """``python -m analysis.post.pouring``: the summary table and the two figures."""
    from analysis.sample.psd import load_samples

    p = argparse.ArgumentParser(prog="python -m analysis.post.pouring",
                                description="Phi against Ad and against <d> of released runs.")
    p.add_argument("--results", required=True, help="results.csv of released runs")
    p.add_argument("--out", default="figures", help="output folder (default figures/)")
    p.add_argument("--stem", default=None,
                   help="file stem: <stem>_ad, <stem>_size, <stem>.csv (default "
                        "fig_<folder of --results>, the name the report looks for)")
    args = p.parse_args(argv)
    out = Path(args.out)
    args.stem = args.stem or default_stem(args.results)
    try:
        cells = summary(args.results)
        if cells.empty:
            raise ParameterError(f"{args.results}: no run with a finite phi_mean")
        out.mkdir(parents=True, exist_ok=True)
        cells.to_csv(out / f"{args.stem}.csv", index=False)   # the table first: kept if a figure fails
        print(f"wrote {out / f'{args.stem}.csv'}")
        samples = load_samples()
        written = list(figure_ad(cells, out / f"{args.stem}_ad"))
        if cells["sample"].isin(samples.index.astype(str)).any():
            written += figure_size(cells, samples, out / f"{args.stem}_size")
    except ParameterError as exc:
        print(f"analysis.post.pouring: error: {exc}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
