"""Report section: the Eq. 12 fits of the experiment and of each model set, with each set's
RMS distance to the experiment (and that of a compared results table)."""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from analysis.errors import ParameterError
from analysis.post.fit import MODELS, fit_sets, read_results, rms_to_experiment, seed_means
from analysis.post.report.document import paragraph, heading, table
from analysis.post.report.text import distinct_values, fmt, model_label, plus_minus


def _fit_columns(f, free, phi_inf):
    """The table cells of one Eq. 12 fit (an Eq12Fit, or the ParameterError of a fit
    that could not be made): Phi_inf (free fits only), C, alpha, r."""
    tag = "Φ∞ free" if free else f"Φ∞ = {phi_inf:g}"
    if isinstance(f, ParameterError):
        status, C, alpha, r = "not fitted‡", "–", "–", "–"
    elif f.above_phi_inf:
        status, C, alpha, r = None, "above Φ∞†", "→ ∞" if f.step else "–", "–"
    elif f.step:
        # a step at the finest size: only the plateau Phi_inf is fixed
        status, C, alpha, r = f"{plus_minus(f.phi_const, f.phi_const_err)}†", "–", "→ ∞", f"{f.r:.4f}"
    elif not f.determined:
        # a singular covariance: the printed errors would be 1e5 and more
        status, C, alpha, r = "not determined†", "–", f"→ {f.alpha:.2g}", f"{f.r:.4f}"
    else:
        status = plus_minus(f.phi_inf, f.phi_inf_err) if free else None
        C, alpha, r = plus_minus(f.C, f.C_err), plus_minus(f.alpha, f.alpha_err), f"{f.r:.4f}"
    if not free and status is not None:
        C = status
    cols = {f"C (µm^α), {tag}": C, f"α, {tag}": alpha, f"r, {tag}": r}
    return {"Φ∞ (free)": status, **cols} if free else cols


def _rms_columns(rms, model, cells):
    """Samples, runs and RMS distance to the experiment of one model set."""
    runs = int(cells.loc[cells["model"] == model, "n_seeds"].sum())
    n = int((cells["model"] == model).sum())
    value = rms["rms"].get(model, math.nan)
    return {"samples": n, "runs": runs, "RMS Φ − Φ exp": fmt(value, ".3f")}


def _fit_notes(fits, phi_inf):
    """The footnotes of the fit table: undetermined (†) and failed (‡) fits."""
    constant, step, above, failed = [], [], [], []
    for (data, free), f in fits.items():
        what = ("experiment" if data == "experiment" else model_label(data)) + (
            ", Φ∞ free" if free else ", Φ∞ fixed")
        if isinstance(f, ParameterError):
            failed.append(f"{what}: {f}")
        elif f.above_phi_inf:
            above.append(f"{what}: Φ = {f.phi_const:.3f} ± {f.phi_const_err:.3f}")
        elif not f.determined:
            (step if f.step else constant).append(
                f"{what}: {'Φ∞' if f.step else 'Φ'} = {f.phi_const:.3f} ± {f.phi_const_err:.3f}")
    blocks, why = [], []
    if constant:
        why.append("Where the fit runs to α → 0, Eq. 12 is the constant Φ∞ − C: the data "
                   "show no size dependence and fix only the mean Φ (weighted as the fit, "
                   "± its standard error): " + "; ".join(constant) + ".")
    if step:
        why.append("Where it runs to α → ∞, Eq. 12 is a step: Φ∞ at every sample but the "
                   "finest, which C/⟨d⟩^α meets alone; the data fix only the plateau Φ∞, "
                   "the mean of the runs above the finest sample (weighted as the fit, ± its "
                   "standard error): " + "; ".join(step) + ".")
    if above:
        why.append(f"Where the fit with Φ∞ = {phi_inf:g} runs to α → ∞ or to C < 0, the runs "
                   "above the "
                   f"finest sample lie at or above Φ∞ = {phi_inf:g} (their mean, weighted as "
                   "the fit, ± its standard error), which Eq. 12 with C > 0 cannot reach: "
                   + "; ".join(above) + ".")
    if why:
        blocks.append(paragraph("† Eq. 12's parameters are not fixed one by one by these data (their "
                                "covariance is singular). " + " ".join(why)
                                + " Fig. 3 does not draw such a fit with Φ∞ free."))
    if failed:
        blocks.append(paragraph("‡ Not fitted (and not drawn in Fig. 3):\n"
                                + "\n".join(f"- {n}" for n in failed)))
    return blocks


def _previous_section(previous, samples, rms_here, cells):
    """One line per model set of a second results table (``--previous``): its RMS
    distance to the experiment beside that of this one."""
    if previous is None or not Path(previous).is_file():
        return []
    other = read_results(previous)
    prev_cells = seed_means(other)
    rms_prev = rms_to_experiment(prev_cells, samples)
    rows = []
    for m in (m for m in MODELS if m in rms_prev.index):
        here = (_rms_columns(rms_here, m, cells) if cells is not None
                else {"samples": 0, "RMS Φ − Φ exp": "–"})
        rows.append({"set": model_label(m),
                     "samples, compared table": int(rms_prev.loc[m, "n_samples"]),
                     "RMS Φ − Φ exp, compared table": fmt(rms_prev.loc[m, "rms"], ".3f"),
                     "samples, this table": here["samples"],
                     "RMS Φ − Φ exp, this table": here["RMS Φ − Φ exp"]})
    if not rows:
        return []
    rule = (f" (adhesion scaling {distinct_values(other, 'adhesion_scaling')})"
            if "adhesion_scaling" in other.columns else "")
    return [paragraph(f"Compared table `{previous}`{rule}: the RMS distance to the experiment "
                      "of its seed means, as above, one line per set; its set III is drawn in "
                      "Fig. 3 as faint open markers."), table(pd.DataFrame(rows))]


def fit_section(res, samples, phi_inf, cells, previous=None):
    fits = fit_sets(res, samples, phi_inf)
    rms = (rms_to_experiment(cells, samples) if cells is not None
           else pd.DataFrame(columns=["n_samples", "rms"]))
    rows = []
    for data in dict.fromkeys(d for d, _ in fits):
        if data == "experiment":
            row = {"data": "experiment", "samples": len(samples), "runs": "–",
                   "RMS Φ − Φ exp": "–"}
        else:
            row = {"data": model_label(data), **_rms_columns(rms, data, cells)}
        for free in (False, True):
            row.update(_fit_columns(fits[data, free], free, phi_inf))
        rows.append(row)
    blocks = [heading(2, "Fits of Eq. 12: Φ = Φ∞ − C / ⟨d⟩^α (⟨d⟩ in µm)"),
              table(pd.DataFrame(rows)),
              paragraph("One row per data set. samples: the samples with runs of the set, one fit "
                        "point each; runs: its runs (seeds); RMS Φ − Φ exp: root mean square over the "
                        "published samples present of the set's mean Φ over the seeds (Eq. 11, "
                        "`phi_mean`, the points of Fig. 3) minus the measured Φ of "
                        "data/samples.csv. Eq. 12 by least squares in Φ (scipy.optimize.curve_fit), "
                        f"with Φ∞ fixed at {phi_inf:g} and with Φ∞ free; r: Pearson correlation "
                        "between data and fitted values. Experiment: published ⟨d⟩ and Φ, "
                        "unweighted, uncertainties from the covariance scaled by the reduced χ². "
                        "Models: one point per sample, its mean Φ over the n seeds at the runs' "
                        "mean ⟨d⟩, weighted by σ = s_pool/√n, s_pool the pooled seed standard "
                        "deviation of the set (√(Σ(n_i − 1)s_i² / Σ(n_i − 1)) over its samples with "
                        "seeds): a sample of one seed scatters as the seeds of the others do. These "
                        "σ are standard errors, so the parameter uncertainties follow from them "
                        "alone (absolute σ, not rescaled by χ²). The pooled SD, not each sample's "
                        "own: an SD of two or three seeds is itself uncertain by 50 % and more, and "
                        "weights from it make the parameter errors about three times too small "
                        "(tested on synthetic tables of known noise). A set without any seed "
                        "scatter is weighted by the runs' sub-box spread phi_std, as relative "
                        "weights. Fig. 3 draws the fits, Φ∞ fixed solid and Φ∞ free dashed.")]
    weights = [f"{model_label(m)}: {fits[m, False].weighting}" for m in MODELS
               if not isinstance(fits.get((m, False), ParameterError()), ParameterError)]
    if weights:
        blocks.append(paragraph("Weights of this table: " + "; ".join(weights) + "."))
    blocks += _fit_notes(fits, phi_inf)
    if res is not None and "relaxed" in res.columns:
        bad = {m: int((~res.loc[res["model"] == m, "relaxed"]).sum())
               for m in MODELS if m in set(res["model"])}
        bad = {m: k for m, k in bad.items() if k}
        if bad:
            blocks.append(paragraph("Runs that hit the time limit are included in the fits and "
                                    "means: " + ", ".join(f"{model_label(m)}: {k}"
                                                          for m, k in bad.items()) + "."))
    return blocks + _previous_section(previous, samples, rms, cells)
