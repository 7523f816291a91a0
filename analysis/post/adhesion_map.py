"""The adhesion-number map (studies/adhesion_number.csv): Phi and the contacts per particle
of beds of one size against Ad = w / (2 rho_p U^2 R) (analysis.model.adhesion_number).

Per model, diameter and release speed: the mean over the seeds and its standard error of
the sphere-slab Phi (``phi_exact_mean``) and of Z = 2 n_contacts / N (``n_contacts``
counts adhesive overlaps and gaps up to 1e-3 R; floor contacts are not in it), with the
cell's Ad. The test of the collapse: cells of different diameters whose Ad agree within
a factor (1.5 by default) should give one Phi within their seed scatter; each such pair
is listed with dPhi and its standard error sqrt(se1^2 + se2^2).

Command line::

    python -m analysis.post.adhesion_map --results runs/adhesion_number/results.csv \
        [--ad adhesion_number|adhesion_number_material] --out summary.csv \
        --figure figures/fig_adhesion_number.png [--markdown docs/results.md]
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.errors import ParameterError
from analysis.post.paired import standard_error

AD_KEYS = ("adhesion_number", "adhesion_number_material")
COLUMNS = ("model", "diameter_um", "release_velocity_m_s", "seed", "phi_exact_mean", "n_contacts",
           "n_particles", *AD_KEYS)
CELL = ["model", "diameter_um", "release_velocity_m_s"]
TARGET = "adhesion-number"
"""The make target whose markers hold the tables in the Markdown file."""


def read_runs(path) -> pd.DataFrame:
    """The finished runs of a results.csv with the columns the map needs (ParameterError
    names the file and a missing column, or a row without a diameter)."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"results table {path} does not exist")
    table = pd.read_csv(path)
    missing = [c for c in COLUMNS if c not in table.columns]
    if missing:
        raise ParameterError(f"{path}: no column {', '.join(missing)} (a table of powderpack runs "
                             "with --diameter-um)")
    if table["diameter_um"].isna().any():
        raise ParameterError(f"{path}: row {table.index[table['diameter_um'].isna()][0] + 1} has no "
                             "diameter_um: the map takes beds of one size")
    runs = table[list(COLUMNS)].copy()
    runs["contacts_per_particle"] = 2.0 * runs["n_contacts"] / runs["n_particles"]
    return runs


def summarize(runs: pd.DataFrame, ad_key: str = "adhesion_number") -> pd.DataFrame:
    """One row per (model, diameter, U0): seeds, Ad, Phi and Z (mean, standard error)."""
    if ad_key not in AD_KEYS:
        raise ParameterError(f"ad={ad_key!r} is not one of {', '.join(AD_KEYS)}")
    rows = []
    for cell, group in runs.groupby(CELL, sort=True):
        rows.append({**dict(zip(CELL, cell)), "n_seeds": len(group), "ad": float(group[ad_key].mean()),
                     "phi": float(group["phi_exact_mean"].mean()),
                     "phi_se": standard_error(group["phi_exact_mean"]),
                     "z": float(group["contacts_per_particle"].mean()),
                     "z_se": standard_error(group["contacts_per_particle"])})
    return pd.DataFrame(rows)


def same_ad_pairs(summary: pd.DataFrame, factor: float = 1.5) -> pd.DataFrame:
    """Pairs of cells of one model and different diameters whose Ad agree within
    ``factor``: dPhi = Phi(larger d) - Phi(smaller d) and its standard error."""
    rows = []
    for model, cells in summary.groupby("model"):
        cells = cells.reset_index(drop=True)
        for i, j in ((i, j) for i in range(len(cells)) for j in range(len(cells))
                     if cells["diameter_um"][i] < cells["diameter_um"][j]):
            a, b = cells.iloc[i], cells.iloc[j]
            if a["ad"] > 0 and b["ad"] > 0 and max(a["ad"] / b["ad"], b["ad"] / a["ad"]) <= factor:
                rows.append({"model": model, "d1_um": a["diameter_um"], "u1_m_s": a["release_velocity_m_s"],
                             "d2_um": b["diameter_um"], "u2_m_s": b["release_velocity_m_s"],
                             "ad1": a["ad"], "ad2": b["ad"], "dphi": b["phi"] - a["phi"],
                             "dphi_se": math.hypot(a["phi_se"], b["phi_se"])})
    return pd.DataFrame(rows, columns=["model", "d1_um", "u1_m_s", "d2_um", "u2_m_s", "ad1", "ad2",
                                       "dphi", "dphi_se"])


def _pm(value: float, se: float, digits: int = 3) -> str:
    return f"{value:.{digits}f}" + ("" if math.isnan(se) else f" ± {se:.{digits}f}")


def markdown(summary: pd.DataFrame, pairs: pd.DataFrame) -> str:
    """The map's table and the pairs at equal Ad, as Markdown."""
    lines = ["| model | d (µm) | U0 (m/s) | seeds | Ad | Φ (sphere-slab) | Z |", "|---|---|---|---|---|---|---|"]
    for r in summary.itertuples():
        lines.append(f"| {r.model} | {r.diameter_um:g} | {r.release_velocity_m_s:g} | {r.n_seeds} | "
                     f"{r.ad:.3g} | {_pm(r.phi, r.phi_se)} | {_pm(r.z, r.z_se, 2)} |")
    lines += ["", "| model | d, U0 | d, U0 | Ad | ΔΦ |", "|---|---|---|---|---|"]
    for r in pairs.itertuples():
        lines.append(f"| {r.model} | {r.d1_um:g} µm, {r.u1_m_s:g} m/s | {r.d2_um:g} µm, {r.u2_m_s:g} m/s | "
                     f"{r.ad1:.3g}, {r.ad2:.3g} | {_pm(r.dphi, r.dphi_se)} |")
    return "\n".join(lines) + "\n"


def figure(summary: pd.DataFrame, path, ad_label: str = "Ad"):
    """Phi (top) and Z (bottom) against Ad, one column per model, one colour per diameter;
    writes path (PNG) and the PDF beside it."""
    from matplotlib.figure import Figure

    from analysis.post.canvas import save_figure

    models = list(dict.fromkeys(summary["model"]))
    fig = Figure(figsize=(4.2 * len(models), 6.4), layout="tight")
    axes = fig.subplots(2, len(models), squeeze=False, sharex=True)
    colors = dict(zip(sorted(summary["diameter_um"].unique()), ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                                               "#9467bd", "#8c564b"]))
    for k, model in enumerate(models):
        sub = summary[(summary["model"] == model) & (summary["ad"] > 0)]
        for d, cells in sub.groupby("diameter_um"):
            for row, (key, se) in enumerate((("phi", "phi_se"), ("z", "z_se"))):
                axes[row, k].errorbar(cells["ad"], cells[key], yerr=cells[se].fillna(0), fmt="o-",
                                      color=colors[d], label=f"d = {d:g} µm", capsize=2, ms=4)
        axes[0, k].set_title(model)
        axes[1, k].set_xscale("log")
        axes[1, k].set_xlabel(ad_label)
        axes[0, k].set_ylabel("Φ (sphere-slab)")
        axes[1, k].set_ylabel("Z = 2 contacts / N")
        axes[0, k].legend(fontsize=7)
    path = Path(path)
    save_figure(fig, path.with_suffix(""))
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", default="runs/adhesion_number/results.csv")
    p.add_argument("--ad", default="adhesion_number", choices=AD_KEYS,
                   help="Ad of the material as used (default) or of the unscaled material")
    p.add_argument("--factor", type=float, default=1.5, help="equal Ad: within this factor")
    p.add_argument("--out", default=None, help="summary CSV (default: beside the results)")
    p.add_argument("--figure", default="figures/fig_adhesion_number.png")
    p.add_argument("--markdown", default=None, metavar="FILE",
                   help=f"also put the tables into FILE between the markers of make {TARGET}")
    args = p.parse_args(argv)
    try:
        if not (args.factor >= 1 and math.isfinite(args.factor)):
            raise ParameterError(f"factor={args.factor!r} must be a number >= 1")
        summary = summarize(read_runs(args.results), args.ad)
    except ParameterError as exc:
        print(f"analysis.post.adhesion_map: {exc}", file=sys.stderr)
        return 2
    pairs = same_ad_pairs(summary, args.factor)
    out = Path(args.out) if args.out else Path(args.results).with_name("summary.csv")
    summary.to_csv(out, index=False, float_format="%.6g")
    figure(summary, args.figure, "Ad" if args.ad == "adhesion_number" else "Ad (unscaled material)")
    table = markdown(summary, pairs)
    from analysis.post.report import publish_generated

    publish_generated(table, args.markdown, TARGET)
    return 0


if __name__ == "__main__":
    sys.exit(main())
