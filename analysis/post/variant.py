"""A named variant of the quick table beside it: Phi per sample, paired by seed, and Eq. 12.

A variant table (``studies/quick_cjkr.csv``: the quick table's rows with one reading of the
contact law changed) runs the particles of the reference table's row of the same sample and
seed, so the difference of the two runs of a seed is free of the seed-to-seed scatter.

* :func:`curves`: the seed means of both tables, the reference at the variant's cells;
* :func:`variant_cells`: per model and sample of the variant: the seed means of both tables
  (Eq. 11, ``phi_mean``; the reference over all its seeds), the paired dPhi = Phi(variant) -
  Phi(reference) over the seeds both hold and its standard error
  (:func:`analysis.post.paired.paired_difference`), and the experiment's Phi;
* :func:`variant_fits`: per model and table, Eq. 12 (Phi_inf fixed, weighted by the seed
  scatter: :func:`analysis.post.pouring.curve_fits`) and the RMS distance to the
  experiment, both over the samples the variant holds, so the two tables are compared on
  the same samples;
* :func:`markdown`: both as Markdown tables; the figure is Phi against <d>, one curve per
  model and table (:func:`analysis.post.pouring.size_figure`).

Command line (``make quick-cjkr``)::

    python -m analysis.post.variant --variant results/quick_cjkr/results.csv \
        --label "classic JKR" --reference results/quick/results.csv \
        --reference-label "paper's JKR" --figure figures/fig_quick_cjkr.png \
        [--markdown docs/results.md --target quick-cjkr]
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import pandas as pd

from analysis.errors import ParameterError
from analysis.paths import SAMPLES_CSV
from analysis.post.canvas import save_figure
from analysis.post.fit import MODELS, SET_NAME, read_results, seed_means
from analysis.post.paired import paired_difference
from analysis.post.pouring import curve_fits, size_figure
from analysis.sample.psd import load_samples

__all__ = ["curves", "variant_cells", "variant_fits", "markdown", "main"]


def _finished(results) -> pd.DataFrame:
    """The runs of a results table with a finite Eq. 11 Phi, and their seeds as integers."""
    df = read_results(results)
    df = df[pd.to_numeric(df["phi_mean"], errors="coerce").notna()].copy()
    df["seed"] = pd.to_numeric(df["seed"], errors="coerce").astype("Int64")
    return df


def _by_seed(runs: pd.DataFrame, model: str, sample: str) -> dict:
    sel = runs[(runs["model"] == model) & (runs["sample"].astype(str) == sample)]
    return dict(zip(sel["seed"].astype(int), sel["phi_mean"].astype(float)))


def curves(variant, reference, label, reference_label) -> pd.DataFrame:
    """Both tables as curves of seed means (the columns of :func:`seed_means` and ``rule``,
    the table's label), the reference only at the models and samples the variant holds."""
    var = seed_means(_finished(variant)).assign(rule=label)
    ref = seed_means(_finished(reference)).assign(rule=reference_label)
    held = ref.set_index(["model", "sample"]).index.isin(var.set_index(["model", "sample"]).index)
    return pd.concat([var, ref[held]], ignore_index=True)


def variant_cells(variant, reference, label, reference_label, samples=None) -> pd.DataFrame:
    """One row per model and sample of ``variant`` (results tables or DataFrames):
    ``mean_d_um``, ``phi`` / ``phi_sem`` / ``n_seeds`` of the variant and ``phi_ref`` /
    ``phi_ref_sem`` / ``n_ref`` of the reference (seed means, Eq. 11), ``dphi`` and
    ``dphi_se`` (paired over the ``n_pairs`` seeds both hold; se NaN for one pair) and
    ``phi_exp`` (NaN for a sample not in ``samples``). Models in the order of MODELS,
    sizes ascending."""
    samples = load_samples(SAMPLES_CSV) if samples is None else samples
    var, ref = _finished(variant), _finished(reference)
    both = curves(var, ref, label, reference_label)
    ref_cells = both[both["rule"] == reference_label].set_index(["model", "sample"])
    rows = []
    for c in both[both["rule"] == label].itertuples():
        key = (c.model, str(c.sample))
        r = ref_cells.loc[key] if key in ref_cells.index else None
        diff = paired_difference(_by_seed(var, *key), _by_seed(ref, *key))
        rows.append({"model": c.model, "sample": str(c.sample), "mean_d_um": c.mean_d_um,
                     "phi": c.phi, "phi_sem": c.phi_sem, "n_seeds": c.n_seeds,
                     "phi_ref": math.nan if r is None else float(r["phi"]),
                     "phi_ref_sem": math.nan if r is None else float(r["phi_sem"]),
                     "n_ref": 0 if r is None else int(r["n_seeds"]),
                     "dphi": diff.mean, "dphi_se": diff.se, "n_pairs": diff.n_pairs,
                     "phi_exp": float(samples["phi_exp"].get(str(c.sample), math.nan))})
    return pd.DataFrame(rows)


def variant_fits(both, samples=None) -> pd.DataFrame:
    """Per model and table (``rule`` of :func:`curves`): the Eq. 12 fit and the RMS
    distance to the experiment over the variant's samples
    (:func:`analysis.post.pouring.curve_fits`)."""
    return curve_fits(both, load_samples(SAMPLES_CSV) if samples is None else samples)


def _pm(mean, se, digits=3) -> str:
    if not math.isfinite(mean):
        return "–"
    return f"{mean:.{digits}f} ± {se:.{digits}f}" if math.isfinite(se) else f"{mean:.{digits}f}"


def markdown(cells, fits, label, reference_label) -> str:
    """The per-sample table (seed means, their count in brackets, the paired dPhi) and the
    fits table (C, alpha, r of Eq. 12 and the RMS to the experiment)."""
    lines = [f"| set | sample | ⟨d⟩ (µm) | {reference_label} | {label} | ΔΦ (paired seeds) | experiment |",
             "|---|---|---|---|---|---|---|"]
    order = {m: k for k, m in enumerate(MODELS)}
    for c in cells.sort_values(["model", "mean_d_um"], key=lambda s: s.map(order)
                               if s.name == "model" else s).itertuples():
        dphi = (f"{c.dphi:+.3f} ± {c.dphi_se:.3f} ({c.n_pairs})" if math.isfinite(c.dphi_se)
                else f"{c.dphi:+.3f} (1)" if math.isfinite(c.dphi) else "–")
        lines.append(f"| {SET_NAME.get(c.model, c.model)} | {c.sample} | {c.mean_d_um:.1f} | "
                     f"{_pm(c.phi_ref, c.phi_ref_sem)} ({c.n_ref}) | {_pm(c.phi, c.phi_sem)} "
                     f"({c.n_seeds}) | {dphi} | {c.phi_exp:.2f} |")
    lines += ["", "| set | table | samples | C (µm^α) | α | r | RMS Φ − Φ_exp |",
              "|---|---|---|---|---|---|---|"]
    for f in fits.itertuples():
        fit = f.fit
        shown = (not isinstance(fit, ParameterError)) and fit.determined
        params = (f"{fit.C:.3g} ± {fit.C_err:.2g} | {fit.alpha:.3g} ± {fit.alpha_err:.2g} | "
                  f"{fit.r:.3f}") if shown else "– | – | –"
        lines.append(f"| {SET_NAME.get(f.model, f.model)} | {f.rule} | {f.n_samples} | "
                     f"{params} | {f.rms:.3f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variant", required=True, help="the variant's results.csv")
    p.add_argument("--label", required=True, help="the variant's name in tables and figure")
    p.add_argument("--reference", default="results/quick/results.csv")
    p.add_argument("--reference-label", default="quick table")
    p.add_argument("--out", default=None, help="the per-sample cells as CSV")
    p.add_argument("--figure", default=None, help="Phi against <d> (PNG and PDF)")
    p.add_argument("--markdown", default=None, metavar="FILE",
                   help="also write the tables into FILE between the markers of --target")
    p.add_argument("--target", default="quick-cjkr", help="the make target named in the markers")
    args = p.parse_args(argv)
    try:
        samples = load_samples(SAMPLES_CSV)
        cells = variant_cells(args.variant, args.reference, args.label, args.reference_label,
                              samples)
        if cells.empty:
            raise ParameterError(f"{args.variant}: no finished run")
        both = curves(args.variant, args.reference, args.label, args.reference_label)
        fits = variant_fits(both, samples)
    except (ParameterError, OSError, KeyError) as exc:
        print(f"analysis.post.variant: {exc}", file=sys.stderr)
        return 2
    table = markdown(cells, fits, args.label, args.reference_label)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        cells.to_csv(args.out, index=False, float_format="%.5f")
    if args.figure:
        path = Path(args.figure)
        path.parent.mkdir(parents=True, exist_ok=True)
        save_figure(size_figure(both, samples, curves="table"), path.with_suffix(""))
    from analysis.post.report import publish_generated

    publish_generated(table, args.markdown, args.target)
    return 0


if __name__ == "__main__":
    sys.exit(main())
