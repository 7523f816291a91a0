"""The model-choice study: paired packing-fraction differences against the defaults.

Each row of ``studies/sensitivity.csv`` is named ``<sample>_<choice>_s<seed>``; every
choice of a seed runs the same particles as that seed's reference, so the difference
dPhi = Phi(choice) - Phi(reference) is paired and the seed-to-seed scatter of the
packings (0.01-0.02 in these small beds) cancels.  The reference of a jkr+vdw choice is
``default``; of ``jkr`` (set II) it is ``default`` too (the Hamaker term's effect); of
``jkr-fn-total`` it is ``jkr``.

Per sample and choice: mean dPhi over the seeds and its standard error
s / sqrt(n), on both measures of the packing fraction (Eq. 11, ``phi_mean``, and the
sphere-slab Phi, ``phi_exact_mean``), and the mean Phi beside the experiment.

Command line::

    python -m analysis.sensitivity [--results results/sensitivity/results.csv ...] [--reference realY] \
        --out results/sensitivity/summary.csv --figure figures/fig_sensitivity.png
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.material import ParameterError, SAMPLES_CSV
from analysis.psd import load_samples

NAME = re.compile(r"^(?P<sample>[a-z])_(?P<choice>[A-Za-z0-9.+-]+)_s(?P<seed>\d+)$")
REFERENCE = {"default": None, "jkr": "default", "jkr-fn-total": "jkr"}
MEASURES = {"eq11": "phi_mean", "slab": "phi_exact_mean"}


def read_runs(path) -> pd.DataFrame:
    """Finished rows of a sensitivity results.csv as columns sample, choice, seed, eq11,
    slab, relaxed; ParameterError names a row whose name is not <sample>_<choice>_s<seed>."""
    path = Path(path)
    if not path.exists():
        raise ParameterError(f"results table {path} does not exist")
    table = pd.read_csv(path)
    rows = []
    for _, r in table.iterrows():
        m = NAME.match(str(r["name"]))
        if m is None:
            raise ParameterError(f"{path}: row name {r['name']!r} is not <sample>_<choice>_s<seed>")
        rows.append({"sample": m["sample"], "choice": m["choice"], "seed": int(m["seed"]),
                     "eq11": float(r["phi_mean"]), "slab": float(r["phi_exact_mean"]),
                     "relaxed": bool(r.get("relaxed", True))})
    return pd.DataFrame(rows, columns=["sample", "choice", "seed", "eq11", "slab", "relaxed"])


def paired_differences(runs: pd.DataFrame, reference: dict | None = None,
                       default_reference: str | None = "default") -> pd.DataFrame:
    """One row per sample and choice: n (seeds with both runs), mean Phi on both measures,
    and mean +- standard error of the paired dPhi against the choice's reference
    (``reference``: choice -> its reference, None for a reference itself; default
    REFERENCE; choices not in it are paired with ``default_reference``)."""
    reference = REFERENCE if reference is None else reference
    out = []
    by_key = {(r.sample, r.choice, r.seed): r for r in runs.itertuples()}
    for (sample, choice), group in runs.groupby(["sample", "choice"], sort=False):
        ref = reference.get(choice, default_reference)
        rec = {"sample": sample, "choice": choice, "reference": ref or "", "n_seeds": len(group)}
        for key in MEASURES:
            rec[f"phi_{key}"] = float(group[key].mean())
            rec[f"phi_{key}_se"] = _se(group[key].to_numpy())
            if ref is None:
                rec[f"dphi_{key}"], rec[f"dphi_{key}_se"], rec["n_pairs"] = 0.0, 0.0, len(group)
                continue
            diffs = np.array([getattr(r, key) - getattr(by_key[(sample, ref, r.seed)], key)
                              for r in group.itertuples() if (sample, ref, r.seed) in by_key])
            rec["n_pairs"] = len(diffs)
            rec[f"dphi_{key}"] = float(diffs.mean()) if len(diffs) else math.nan
            rec[f"dphi_{key}_se"] = _se(diffs)
        out.append(rec)
    return pd.DataFrame(out)


def _se(x) -> float:
    """Standard error of the mean, s / sqrt(n) (NaN for fewer than two values)."""
    x = np.asarray(x, dtype=float)
    return float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 else math.nan


def markdown_table(summary: pd.DataFrame) -> str:
    """The summary as a Markdown table: dPhi (mean +- s.e.) on both measures."""
    lines = ["| sample | choice | seeds | Phi sphere-slab | dPhi sphere-slab | dPhi Eq. 11 |",
             "|---|---|---|---|---|---|"]
    for r in summary.itertuples():
        d = ("(reference)" if not r.reference else f"{r.dphi_slab:+.3f} ± {r.dphi_slab_se:.3f}")
        e = ("(reference)" if not r.reference else f"{r.dphi_eq11:+.3f} ± {r.dphi_eq11_se:.3f}")
        lines.append(f"| {r.sample} | {r.choice} | {r.n_pairs} | {r.phi_slab:.3f} | {d} | {e} |")
    return "\n".join(lines) + "\n"


def figure(summary: pd.DataFrame, path, samples_csv=SAMPLES_CSV):
    """Phi (sphere-slab, mean over seeds +- s.e.) per choice and sample, with the measured
    Phi of each sample as a dashed line; writes path (PNG) and the PDF beside it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    exp = load_samples(samples_csv)["phi_exp"]
    samples = list(dict.fromkeys(summary["sample"]))
    choices = list(dict.fromkeys(summary["choice"]))
    fig = Figure(figsize=(8.0, 4.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(111)
    width = 0.8 / max(1, len(samples))
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]
    for k, s in enumerate(samples):
        sub = summary[summary["sample"] == s].set_index("choice")
        x = np.array([choices.index(c) for c in sub.index]) + (k - (len(samples) - 1) / 2) * width
        ax.errorbar(x, sub["phi_slab"], yerr=sub["phi_slab_se"].fillna(0), fmt="o",
                    color=colors[k % 4], label=f"sample {s}", capsize=2)
        ax.axhline(float(exp[s]), color=colors[k % 4], ls="--", lw=1,
                   label=f"sample {s}: experiment {float(exp[s]):.2f}")
    ax.set_xticks(range(len(choices)))
    ax.set_xticklabels(choices, rotation=30, ha="right")
    ax.set_ylabel("packing fraction Φ (sphere-slab)")
    ax.set_title("Model choices, one at a time from the defaults (mean of seeds ± s.e.)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=200)
    fig.savefig(path.with_suffix(".pdf"))
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", action="append", default=None,
                   help="a results.csv (repeatable: the rows of all are paired together); "
                        "default results/sensitivity/results.csv")
    p.add_argument("--reference", default=None, metavar="CHOICE",
                   help="pair every choice with this one (default: each with its own, "
                        "jkr-fn-total with jkr, the others with default)")
    p.add_argument("--choices", default=None,
                   help="comma-separated choices to keep (default: every choice in the tables)")
    p.add_argument("--out", default="results/sensitivity/summary.csv")
    p.add_argument("--figure", default="figures/fig_sensitivity.png")
    args = p.parse_args(argv)
    try:
        runs = pd.concat([read_runs(f) for f in args.results or ["results/sensitivity/results.csv"]],
                         ignore_index=True)
        if args.choices:
            runs = runs[runs["choice"].isin([c.strip() for c in args.choices.split(",")])]
        summary = (paired_differences(runs) if args.reference is None else
                   paired_differences(runs, {args.reference: None}, args.reference))
    except ParameterError as exc:
        print(f"analysis.sensitivity: {exc}", file=sys.stderr)
        return 2
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    summary.to_csv(args.out, index=False, float_format="%.5f")
    figure(summary, args.figure)
    print(markdown_table(summary), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
