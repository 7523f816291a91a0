"""The model-choice study: paired packing-fraction differences against the defaults.

Each row of ``studies/sensitivity.csv`` is named ``<sample>_<choice>_s<seed>``; every
choice of a seed runs the same particles as that seed's reference, so the difference
dPhi = Phi(choice) - Phi(reference) is paired and the seed-to-seed scatter of the
packings (0.01-0.02 in these small beds) cancels.  The reference of a jkr+vdw choice is
``default``; of ``jkr`` (set II) it is ``default`` too (the Hamaker term's effect); of
``jkr-fn-total`` it is ``jkr``.  A cell run at another preset or adhesion rule carries it
as the prefix of its name (``similar-cjkr``) and pairs with that prefix's own reference
(``similar-default``), unless REFERENCE names another: one aspect of the contact law
changes per cell (classic JKR against the paper's, its hysteresis and cap against classic
JKR with hysteresis, set II's readings against set II).

Per sample and choice: mean dPhi over the seeds and its standard error
s / sqrt(n), on both measures of the packing fraction (Eq. 11, ``phi_mean``, and the
sphere-slab Phi, ``phi_exact_mean``), and the mean Phi beside the experiment.

Command line::

    python -m analysis.post.sensitivity [--results results/sensitivity/results.csv ...] [--reference realY] \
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

from analysis.errors import ParameterError
from analysis.post.paired import paired_difference, standard_error
from analysis.paths import SAMPLES_CSV
from analysis.sample.psd import load_samples

NAME = re.compile(r"^(?P<sample>[a-z])_(?P<choice>[A-Za-z0-9.+-]+)_s(?P<seed>\d+)$")
REFERENCE = {"default": None, "jkr": "default", "jkr-fn-total": "jkr",
             "similar-set2-cjkr": "similar-set2", "similar-set2-dmt": "similar-set2",
             "similar-cjkr-nohyst": "similar-cjkr", "similar-cjkr-fn-pulloff": "similar-cjkr",
             "similar-cjkr-fn-total": "similar-cjkr"}
REFERENCE_CELL = "default"    # each preset/adhesion rule's reference: <prefix>-default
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


def own_reference(choice: str, choices, default_reference: str | None = "default") -> str | None:
    """The reference of a choice not listed in REFERENCE: None for a ``<prefix>-default``
    cell (the reference of its preset/adhesion rule), ``<prefix>-default`` for a choice
    ``<prefix>-...`` when ``choices`` hold that cell, else ``default_reference``."""
    prefix, _, rest = choice.partition("-")
    if rest == REFERENCE_CELL:
        return None
    own = f"{prefix}-{REFERENCE_CELL}"
    return own if rest and own in choices else default_reference


def paired_differences(runs: pd.DataFrame, reference: dict | None = None,
                       default_reference: str | None = "default") -> pd.DataFrame:
    """One row per sample and choice: n (seeds with both runs), mean Phi on both measures,
    and mean +- standard error of the paired dPhi against the choice's reference
    (``reference``: choice -> its reference, None for a reference itself; default
    REFERENCE, where choices not in it are paired with their own preset's reference,
    :func:`own_reference`; choices not in a given ``reference`` are paired with
    ``default_reference``)."""
    choices = set(runs["choice"]) if reference is None else set()
    reference = REFERENCE if reference is None else reference
    out = []
    for (sample, choice), group in runs.groupby(["sample", "choice"], sort=False):
        ref = (reference[choice] if choice in reference
               else own_reference(choice, choices, default_reference))
        rec = {"sample": sample, "choice": choice, "reference": ref or "", "n_seeds": len(group),
               "n_relaxed": int(group["relaxed"].sum())}
        ref_runs = runs[(runs["sample"] == sample) & (runs["choice"] == ref)]
        for key in MEASURES:
            rec[f"phi_{key}"] = float(group[key].mean())
            rec[f"phi_{key}_se"] = standard_error(group[key])
            if ref is None:
                rec[f"dphi_{key}"], rec[f"dphi_{key}_se"], rec["n_pairs"] = 0.0, 0.0, len(group)
                continue
            diff = paired_difference(dict(zip(group["seed"], group[key])),
                                     dict(zip(ref_runs["seed"], ref_runs[key])))
            rec["n_pairs"], rec[f"dphi_{key}"], rec[f"dphi_{key}_se"] = diff.n_pairs, diff.mean, diff.se
        out.append(rec)
    return pd.DataFrame(out)


def markdown_table(summary: pd.DataFrame) -> str:
    """The summary as a Markdown table: dPhi (mean +- s.e.) on both measures, and how many
    of the cell's runs relaxed (the others ended at the time limit, 5 fall times)."""
    lines = ["| sample | choice | seeds | relaxed | Phi sphere-slab | dPhi sphere-slab | dPhi Eq. 11 |",
             "|---|---|---|---|---|---|---|"]
    def cell(mean, se, reference, n_pairs):
        if not reference:
            return "(reference)"
        if n_pairs == 0:
            return f"({reference} not run for these seeds)"
        return f"{mean:+.3f} ± {se:.3f}" if math.isfinite(se) else f"{mean:+.3f} (one seed)"

    for r in summary.itertuples():
        lines.append(f"| {r.sample} | {r.choice} | {r.n_pairs} | {r.n_relaxed} of {r.n_seeds} | "
                     f"{r.phi_slab:.3f} | "
                     f"{cell(r.dphi_slab, r.dphi_slab_se, r.reference, r.n_pairs)} | "
                     f"{cell(r.dphi_eq11, r.dphi_eq11_se, r.reference, r.n_pairs)} |")
    return "\n".join(lines) + "\n"


def _distance(phi: pd.Series, exp: pd.DataFrame) -> dict:
    """Per-sample Phi (indexed by sample) against the experiment: residuals r (array), the
    RMS of r, its mean, and the rise of Phi from the finest to the coarsest sample beside
    the experiment's."""
    sizes = exp.loc[phi.index, "mean_d_um"]
    finest, coarsest = sizes.idxmin(), sizes.idxmax()
    r = (phi - exp.loc[phi.index, "phi_exp"]).to_numpy(float)
    return {"r": r, "rms": float(np.sqrt(np.mean(r ** 2))), "mean_offset": float(r.mean()),
            "rise": float(phi[coarsest] - phi[finest]),
            "rise_exp": float(exp.at[coarsest, "phi_exp"] - exp.at[finest, "phi_exp"])}


def distance_to_experiment(summary: pd.DataFrame, samples_csv=SAMPLES_CSV,
                           measure: str = "slab", min_seeds: int = 2) -> pd.DataFrame:
    """One row per choice that holds every sample of the summary with at least
    ``min_seeds`` runs (so that every s.e. is finite): the RMS over samples of
    Phi(choice) - Phi_exp (mean over seeds, ``measure`` slab or eq11), its standard error
    (first-order propagation of each sample's s.e.: sigma_RMS = sqrt(sum (r_k s_k)^2) /
    (n RMS)), the mean offset, and the rise of Phi from the finest to the coarsest sample
    beside the experiment's (the size trend a uniform shift cannot fix)."""
    exp = load_samples(samples_csv)
    samples = list(dict.fromkeys(summary["sample"]))
    out = []
    for choice, group in summary.groupby("choice", sort=False):
        group = group.set_index("sample")
        if set(group.index) != set(samples) or (group["n_seeds"] < min_seeds).any():
            continue
        d = _distance(group[f"phi_{measure}"], exp)
        r, rms = d.pop("r"), d["rms"]
        se = group[f"phi_{measure}_se"].to_numpy(float)
        out.append({"choice": choice, "n_samples": len(r), "rms": rms,
                    "rms_se": float(np.sqrt(np.sum((r * se) ** 2)) / (len(r) * rms)) if rms else 0.0,
                    "mean_offset": d["mean_offset"], "rise": d["rise"], "rise_exp": d["rise_exp"]})
    return pd.DataFrame(out)


# the setting each choice changes: two choices of one setting exclude each other in a
# combination; set II (jkr, jkr-fn-total) is another model, not a reading of set III
SETTING = {"fn-total": "friction_normal", "td-clip": "tension_damping",
           "vdwc-off": "vdw_contact", "mu0.2": "friction", "gamma0.02": "surface_energy",
           "e0.7": "restitution", "e0.97": "restitution"}


def additive_combinations(summary: pd.DataFrame, samples_csv=SAMPLES_CSV, measure: str = "slab",
                          top: int = 5, min_seeds: int = 2) -> pd.DataFrame:
    """The ``top`` combinations of choices (at most one per setting of SETTING, each
    measured on every sample of the summary with at least ``min_seeds`` pairs) that come
    closest to the experiment when their effects add: Phi(combination) = Phi(default) +
    sum of the choices' paired dPhi, per sample.  Additivity is an assumption, not a
    measurement: a combination chosen from this table is run before it is trusted.
    Columns: choices ('+'-joined, 'default' for none), rms, mean_offset, rise (finest to
    coarsest sample), rise_exp."""
    import itertools

    exp = load_samples(samples_csv)
    samples = list(dict.fromkeys(summary["sample"]))
    table = summary.pivot(index="choice", columns="sample", values=f"dphi_{measure}")
    base = summary[summary["choice"] == "default"].set_index("sample")[f"phi_{measure}"]
    if set(base.index) != set(samples):
        return pd.DataFrame(columns=["choices", "rms", "mean_offset", "rise", "rise_exp"])
    pairs = summary.pivot(index="choice", columns="sample", values="n_pairs")
    choices = [c for c in dict.fromkeys(summary["choice"])    # in the table's order
               if c in SETTING and table.loc[c, samples].notna().all()
               and (pairs.loc[c, samples] >= min_seeds).all()]
    out = []
    for k in range(len(choices) + 1):
        for combo in itertools.combinations(choices, k):
            if len({SETTING[c] for c in combo}) < k:
                continue
            d = _distance(base[samples] + table.loc[list(combo), samples].sum(axis=0), exp)
            d.pop("r")
            out.append({"choices": "+".join(combo) or "default", **d})
    return pd.DataFrame(out).sort_values("rms", kind="stable").head(top).reset_index(drop=True)


def choices_to_extend(summary: pd.DataFrame, samples=("i", "e"), threshold: float = 0.01,
                      measure: str = "slab", seeds: int = 3) -> pd.DataFrame:
    """The rule that keeps the table affordable: a choice runs on the next sample only if
    it moves Phi on one of ``samples`` by more than ``threshold`` (|mean paired dPhi| on
    ``measure``, sphere-slab by default: Eq. 11 jumps when one large particle crosses the
    window edge).  One row per setting's choice (SETTING; set II's cells, ``jkr`` and
    ``jkr-fn-total``, belong to i and e only): ``moves`` (the samples where it does,
    comma-joined), ``complete`` (every one of ``samples`` has ``seeds`` pairs) and
    ``verdict``: 'extend' if it moves any sample, 'stop' if it is complete and moves none,
    'open' otherwise."""
    cells = summary[summary["choice"].isin(SETTING) & summary["sample"].isin(samples)]
    out = []
    for choice, group in cells.groupby("choice", sort=False):
        full = group[group["n_pairs"] >= seeds]
        moves = full.loc[full[f"dphi_{measure}"].abs() > threshold, "sample"].tolist()
        complete = set(full["sample"]) >= set(samples)
        out.append({"choice": choice, "moves": ",".join(moves), "complete": complete,
                    "verdict": "extend" if moves else ("stop" if complete else "open")})
    return pd.DataFrame(out, columns=["choice", "moves", "complete", "verdict"])


def extend_markdown(rule: pd.DataFrame, samples=("i", "e"), threshold: float = 0.01) -> str:
    """The rule's outcome in one sentence per verdict."""
    names = {v: ", ".join(f"`{c}`" for c in rule.loc[rule["verdict"] == v, "choice"]) or "none"
             for v in ("extend", "stop", "open")}
    return (f"Choices that move {' or '.join(samples)} by more than {threshold} (sphere-slab, "
            f"paired mean), and so run on d as well: {names['extend']}. Measured on both and "
            f"below it: {names['stop']}. Not yet measured on both: {names['open']}.\n")


def distance_markdown(distance: pd.DataFrame, samples: list[str]) -> str:
    """The distance table in Markdown (samples named in the header)."""
    lines = [f"| choice | RMS Φ − Φ_exp over {', '.join(samples)} | mean offset | "
             "rise finest → coarsest (experiment) |", "|---|---|---|---|"]
    for r in distance.sort_values("rms").itertuples():
        lines.append(f"| {r.choice} | {r.rms:.3f} ± {r.rms_se:.3f} | {r.mean_offset:+.3f} | "
                     f"{r.rise:+.3f} ({r.rise_exp:+.3f}) |")
    return "\n".join(lines) + "\n"


def combinations_markdown(combos: pd.DataFrame) -> str:
    """The additive combinations in Markdown."""
    lines = ["| combination (effects added) | predicted RMS | mean offset | rise (experiment) |",
             "|---|---|---|---|"]
    for r in combos.itertuples():
        lines.append(f"| {r.choices} | {r.rms:.3f} | {r.mean_offset:+.3f} | "
                     f"{r.rise:+.3f} ({r.rise_exp:+.3f}) |")
    return "\n".join(lines) + "\n"


# what each choice name of the tables changes (docs/results.md, docs/model.md)
CHOICE_MEANING = {
    "default": "the defaults, γ kept", "fn-total": "Coulomb cap on the total normal force",
    "td-clip": "tension damping clipped", "e0.7": "restitution 0.7", "e0.97": "restitution 0.97",
    "mu0.2": "friction μ = 0.2", "gamma0.02": "γ = 0.02 J/m²", "vdwc-off": "no vdW at contact",
    "jkr": "set II (no Hamaker)", "jkr-fn-total": "set II, cap on the total force",
    "null": "e = 0.9001 (noise floor)", "realY": "real Y (S = 1)",
    "similar": "adhesion scaled with Y", "gamma0.0032": "γ kept, γ and A_H / 15.8",
    "box6": "box 6 ⟨d⟩, bed 10 ⟨d⟩", "box4.5": "box 4.5 ⟨d⟩, bed 6 ⟨d⟩",
    "box4.5bed10": "box 4.5 ⟨d⟩, bed 10 ⟨d⟩", "box6bed6": "box 6 ⟨d⟩, bed 6 ⟨d⟩",
    "similar-default": "similar, set III, paper's JKR", "similar-set2": "similar, set II",
    "similar-cjkr": "similar, classic JKR", "similar-set2-cjkr": "similar, set II, classic JKR",
    "similar-cjkr-nohyst": "classic JKR, no hysteresis",
    "similar-cjkr-fn-pulloff": "classic JKR, cap μ|F_ne + 2F_po|",
    "similar-cjkr-fn-total": "classic JKR, cap on the total force",
    "similar-set2-dmt": "similar, set II, DMT", "similar-roll0.01": "rolling sds, μ_r = 0.01",
    "similar-roll0.1": "rolling sds, μ_r = 0.1",
}


def runs_setting(paths) -> str:
    """The box, preset and adhesion scaling of the runs of results tables, as a line for
    a figure's title (each as its distinct values)."""
    table = pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)

    def values(col, fmt="{}"):
        if col not in table.columns:
            return "–"
        return ", ".join(fmt.format(v) for v in sorted(table[col].dropna().unique()))

    rule = (values("adhesion_scaling") if "adhesion_scaling" in table.columns else "none")
    rule = "none (γ and A_H kept)" if rule == "none" else rule
    return (f"box {values('box_factor', '{:g}')} ⟨d⟩, preset {values('preset')}, "
            f"adhesion scaling {rule}")


def figure(summary: pd.DataFrame, path, samples_csv=SAMPLES_CSV,
           title="Model choices, one at a time from the defaults", setting=None):
    """Phi (sphere-slab, mean over seeds +- s.e.) per choice and sample, with the measured
    Phi of each sample as a dashed line, each choice's name explained under its tick and
    ``setting`` (:func:`runs_setting`) in the title; writes path (PNG) and the PDF beside
    it."""
    from matplotlib.figure import Figure

    from analysis.post.canvas import save_figure

    exp = load_samples(samples_csv)["phi_exp"]
    samples = list(dict.fromkeys(summary["sample"]))
    choices = list(dict.fromkeys(summary["choice"]))
    fig = Figure(figsize=(9.0, 5.2), layout="tight")
    ax = fig.add_subplot(111)
    width = 0.5 / max(1, len(samples))    # the samples side by side within a choice's slot
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]
    for k, s in enumerate(samples):
        sub = summary[summary["sample"] == s].set_index("choice")
        x = np.array([choices.index(c) for c in sub.index]) + (k - (len(samples) - 1) / 2) * width
        ax.errorbar(x, sub["phi_slab"], yerr=sub["phi_slab_se"].fillna(0), fmt="o",
                    color=colors[k % 4], label=f"sample {s}", capsize=2)
        ax.axhline(float(exp[s]), color=colors[k % 4], ls="--", lw=1,
                   label=f"sample {s}: experiment {float(exp[s]):.2f}")
    ax.set_xlim(-0.5, len(choices) - 0.5)
    ax.set_xticks(range(len(choices)))
    ax.set_xticklabels([f"{c}\n({CHOICE_MEANING[c]})" if c in CHOICE_MEANING else c
                        for c in choices], rotation=30, ha="right", fontsize=7.5)
    ax.set_xlabel("choice (one setting changed; docs/results.md names each)")
    ax.set_ylabel("packing fraction Φ (sphere-slab, mean of seeds ± s.e.)")
    ax.set_title(title + ("" if setting is None else f"\n{setting}"), fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    path = Path(path)
    save_figure(fig, path.with_suffix(""))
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
    p.add_argument("--markdown", default=None, metavar="FILE",
                   help="also write the table into FILE between the markers "
                        "'<!-- BEGIN GENERATED BY make TARGET -->' and its END "
                        "(the rest of FILE is kept)")
    p.add_argument("--target", default="sensitivity",
                   help="the make target named in the markers (default sensitivity)")
    args = p.parse_args(argv)
    try:
        runs = pd.concat([read_runs(f) for f in args.results or ["results/sensitivity/results.csv"]],
                         ignore_index=True)
        if args.choices:
            runs = runs[runs["choice"].isin([c.strip() for c in args.choices.split(",")])]
        summary = (paired_differences(runs) if args.reference is None else
                   paired_differences(runs, {args.reference: None}, args.reference))
    except ParameterError as exc:
        print(f"analysis.post.sensitivity: {exc}", file=sys.stderr)
        return 2
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    summary.to_csv(args.out, index=False, float_format="%.5f")
    setting = runs_setting(args.results or ["results/sensitivity/results.csv"])
    figure(summary, args.figure, setting=setting,
           **({} if args.reference is None else
              {"title": f"Each choice and {args.reference}, the same seeds"}))
    table = markdown_table(summary)
    rule = choices_to_extend(summary)
    if len(rule):
        table += "\n" + extend_markdown(rule)
    distance = distance_to_experiment(summary)
    if len(distance):
        table += "\n" + distance_markdown(distance, list(dict.fromkeys(summary["sample"])))
        combos = additive_combinations(summary)
        if len(combos):
            table += "\n" + combinations_markdown(combos)
    from analysis.post.report import publish_generated

    publish_generated(table, args.markdown, args.target)
    return 0


if __name__ == "__main__":
    sys.exit(main())
