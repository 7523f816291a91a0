"""Markdown and HTML report of a study (a results table of ``powderpack batch``).

Command line::

    python -m analysis.report --results RESULTS.csv --out reports/study.md
        [--figures figures/] [--paper-cost results/paper_cost.json] [--make-figures]

writes ``reports/study.md`` and, beside it, ``reports/study.html``, which embeds the figure
PNGs found in ``--figures`` (Figs. 1-3 of :mod:`analysis.figures`) by relative paths.
Sections: packing fraction per sample and model beside the experiment, the Eq. 12 fits
(:mod:`analysis.fit`), the figures, the run settings, the provenance, and, when the file
exists, "Cost of the paper preset" (its JSON keys as a table).

The HTML is written with the standard library and :meth:`pandas.DataFrame.to_html` only.
Units: micrometres for sizes, SI otherwise (times in the tables are converted to ns, ms,
min as labelled).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import html
import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.figures import FIGURE_STEMS
from analysis.fit import MODELS, PHI_INF_DEFAULT, fit_experiment, fit_results, read_results
from analysis.material import ParameterError

__all__ = ["build_report", "write_report", "main"]

SET_NAME = {"none": "I", "jkr": "II", "jkr+vdw": "III"}
DEFAULT_PAPER_COST = Path("results") / "paper_cost.json"
DEFAULT_CONVERGENCE = Path("results") / "convergence" / "results.csv"

FIGURE_CAPTIONS = {
    "psd": "Fig. 1. Reconstructed volume (mass) size distributions of samples a-i with the "
           "published d1, d50, d99 and the truncation size.",
    "deposition": "Fig. 2. Side view of one deposition at the start, during the fall and at "
                  "the end.",
    "phi": "Fig. 3. Packing fraction versus the volume-weighted mean size, experiment and "
           "model sets I-III, with the Eq. 12 fits.",
    "convergence": "Fig. 4. Packing fraction of jkr+vdw depositions versus the stiffness used "
                   "(studies/convergence.csv); error bars: standard error of the 4 sub-boxes.",
}


# ---------------------------------------------------------------------------
# document model: a list of blocks rendered to Markdown and to HTML
# ---------------------------------------------------------------------------
def _h(level, text):
    return ("h", level, text)


def _p(text):
    return ("p", text)


def _table(df):
    return ("table", df)


def _img(src, caption):
    return ("img", src, caption)


def _md_cell(v):
    s = "" if v is None else str(v)
    return s.replace("|", "\\|").replace("\n", " ")


def _md_table(df: pd.DataFrame) -> str:
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(_md_cell(c) for c in cols) + " |",
             "|" + "|".join("---" for _ in cols) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_md_cell(v) for v in row) + " |")
    return "\n".join(lines)


def render_markdown(blocks) -> str:
    """Markdown text of a block list."""
    out = []
    for b in blocks:
        if b[0] == "h":
            out.append("#" * b[1] + " " + b[2])
        elif b[0] == "p":
            out.append(b[1])
        elif b[0] == "table":
            out.append(_md_table(b[1]))
        elif b[0] == "img":
            out.append(f"![{b[2]}]({b[1]})\n\n*{b[2]}*")
    return "\n\n".join(out) + "\n"


_CSS = """
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; max-width: 70em;
       margin: 2em auto; padding: 0 1em; line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 0.8em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #f0f0f0; }
td:first-child, th:first-child { text-align: left; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""


def _inline_html(text: str) -> str:
    """Escape text; render `code` spans and **bold** of the Markdown subset used here."""
    parts = html.escape(text).split("`")
    for k in range(1, len(parts), 2):
        parts[k] = f"<code>{parts[k]}</code>"
    s = "".join(parts)
    bits = s.split("**")
    for k in range(1, len(bits), 2):
        bits[k] = f"<strong>{bits[k]}</strong>"
    return "".join(bits)


def render_html(blocks, title: str) -> str:
    """Self-contained HTML page of a block list (images by relative path)."""
    body = []
    for b in blocks:
        if b[0] == "h":
            body.append(f"<h{b[1]}>{html.escape(b[2])}</h{b[1]}>")
        elif b[0] == "p":
            lines = b[1].split("\n")
            if all(ln.startswith("- ") for ln in lines):
                items = "".join(f"<li>{_inline_html(ln[2:])}</li>" for ln in lines)
                body.append(f"<ul>{items}</ul>")
            else:
                body.append(f"<p>{_inline_html(b[1])}</p>")
        elif b[0] == "table":
            body.append(b[1].to_html(index=False, escape=True, border=0, na_rep=""))
        elif b[0] == "img":
            body.append(f'<figure><img src="{html.escape(b[1])}" alt="{html.escape(b[2])}">'
                        f"<figcaption>{html.escape(b[2])}</figcaption></figure>")
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")


# ---------------------------------------------------------------------------
# formatting helpers
# ---------------------------------------------------------------------------
def _num(v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return math.nan
    return x


def _fmt(v, spec=".3g", scale=1.0, missing="–"):
    x = _num(v)
    if not math.isfinite(x):
        return missing
    return format(x * scale, spec)


def _values(df, col, spec=".4g", scale=1.0):
    """Distinct values of a column as text ('a, b' or 'min – max' for many numbers)."""
    if col not in df.columns:
        return "–"
    s = df[col].dropna()
    if s.empty:
        return "–"
    num = pd.to_numeric(s, errors="coerce")
    if num.notna().all() and s.dtype != bool:
        u = np.unique(num.to_numpy(float))
        # distinct as printed: runs of one sample made on two CPUs differ in the last digits
        text = list(dict.fromkeys(format(x * scale, spec) for x in u))
        if len(text) > 4:
            return f"{text[0]} – {text[-1]}"
        return ", ".join(text)
    return ", ".join(sorted({str(x) for x in s}))


def _model_label(m):
    return f"set {SET_NAME[m]} ({m})" if m in SET_NAME else m


def _models_present(res):
    if res is None:
        return []
    present = list(dict.fromkeys(res["model"]))
    return [m for m in MODELS if m in present] + [m for m in present if m not in MODELS]


# ---------------------------------------------------------------------------
# sections
# ---------------------------------------------------------------------------
def _phi_cell(sel):
    """'Phi +- std' of the runs of one sample and model (flag * if any run not relaxed)."""
    phi = pd.to_numeric(sel["phi_mean"], errors="coerce").to_numpy(float)
    flag = ""
    if "relaxed" in sel.columns and not sel["relaxed"].all():
        flag = "*"
    if phi.size == 1:
        std = _num(sel["phi_std"].iloc[0]) if "phi_std" in sel.columns else math.nan
        txt = f"{phi[0]:.3f} ± {std:.3f}" if math.isfinite(std) else f"{phi[0]:.3f}"
        return txt + flag, float(phi[0])
    m, s = float(np.nanmean(phi)), float(np.nanstd(phi, ddof=1))
    return f"{m:.3f} ± {s:.3f} (n={phi.size}){flag}", m


def _sample_section(res, samples):
    models = _models_present(res)
    rows = []
    for s, row in samples.iterrows():
        r = {"sample": s, "⟨d⟩ exp (µm)": f"{row['mean_d_um']:.2f}"}
        sel_s = (res[res["sample"] == s] if res is not None and "sample" in res.columns
                 else None)
        if sel_s is not None and len(sel_s):
            r["⟨d⟩ sim (µm)"] = _values(sel_s, "mean_d_um", ".2f")
        else:
            r["⟨d⟩ sim (µm)"] = "–"
        r["Φ exp"] = f"{row['phi_exp']:.2f}"
        for m in models:
            sel = sel_s[sel_s["model"] == m] if sel_s is not None else []
            if len(sel):
                txt, val = _phi_cell(sel)
                r[f"Φ {_model_label(m)}"] = txt
                r[f"ΔΦ {SET_NAME.get(m, m)}"] = f"{val - row['phi_exp']:+.3f}"
            else:
                r[f"Φ {_model_label(m)}"] = "–"
                r[f"ΔΦ {SET_NAME.get(m, m)}"] = "–"
        rows.append(r)
    blocks = [_h(2, "Packing fraction per sample"),
              _table(pd.DataFrame(rows)),
              _p("Φ exp: measured poured packing fraction (data/samples.csv); Φ of a model: "
                 "Eq. 11, mean ± standard deviation over the 4 lateral sub-boxes of one run, "
                 "or, for several runs (n), mean ± standard deviation over the runs; "
                 "ΔΦ = Φ model − Φ exp; * = at least one run hit the time limit before "
                 "relaxing; ⟨d⟩ sim: the mean size of the reconstructed (untruncated) "
                 "size distribution used by the runs.")]
    if res is not None and "sample" in res.columns:
        other = res[~res["sample"].isin(samples.index)]
        if len(other):
            blocks.append(_p(f"{len(other)} run(s) are not of a published sample (e.g. a PSD "
                             "file) and appear only in the run tables below."))
    return blocks


def _fit_row(name, f):
    row = {"data": name, "n": f.n, "weighted": "yes (phi_std)" if f.weighted else "no",
           "Φ∞": (f"{f.phi_inf:.3f} ± {f.phi_inf_err:.3f}" if f.free_phi_inf
                  else f"{f.phi_inf:g} (fixed)"),
           "C (µm^α)": f"{f.C:.3f} ± {f.C_err:.3f}",
           "α": f"{f.alpha:.3f} ± {f.alpha_err:.3f}",
           "r": f"{f.r:.4f}", "rms": f"{f.rms:.4f}"}
    if not f.determined:
        # A singular covariance: the printed errors would be 1e5 and more.
        row.update({"Φ∞": "not determined†", "C (µm^α)": "–", "α": f"→ {f.alpha:.2g}"})
    return row


def _fit_section(res, samples, phi_inf):
    rows, notes, undetermined = [], [], []
    for free in (False, True):
        try:
            f = fit_experiment(samples, phi_inf=phi_inf, free_phi_inf=free)
            rows.append(_fit_row("experiment", f))
        except ParameterError as exc:
            notes.append(f"experiment{' (Φ∞ free)' if free else ''}: {exc}")
    n_unrelaxed = {}
    for m in _models_present(res):
        if m not in MODELS:
            continue
        sel = res[res["model"] == m]
        if "relaxed" in sel.columns:
            n_unrelaxed[m] = int((~sel["relaxed"]).sum())
        for free in (False, True):
            if free and len(sel) < 4:
                continue
            try:
                f = fit_results(res, m, phi_inf=phi_inf, free_phi_inf=free)
                rows.append(_fit_row(_model_label(m), f))
                if not f.determined:
                    undetermined.append(f"{_model_label(m)}: Φ = {f.phi_const:.3f} ± "
                                        f"{f.phi_const_err:.3f}")
            except ParameterError as exc:
                if not free:
                    notes.append(f"{_model_label(m)}: {exc}")
    blocks = [_h(2, "Fits of Eq. 12: Φ = Φ∞ − C / ⟨d⟩^α (⟨d⟩ in µm)")]
    if rows:
        blocks.append(_table(pd.DataFrame(rows)))
    blocks.append(_p("Least squares in Φ (scipy.optimize.curve_fit), standard uncertainties "
                     "from the covariance scaled by the reduced χ²; r: Pearson correlation "
                     "between data and fitted values; rms: root mean square residual. "
                     "Experiment: published ⟨d⟩ and Φ, unweighted. Models: one point per run "
                     "at the run's ⟨d⟩, weighted by 1/phi_std when all phi_std > 0; a fit "
                     "with Φ∞ free is listed when there are at least 4 points."))
    if undetermined:
        blocks.append(_p("† With Φ∞ free the fit runs to α → 0, where Eq. 12 is the constant "
                         "Φ∞ − C: these data show no size dependence that separates the three "
                         "parameters (their covariance is singular), and fix only the mean "
                         "Φ (weighted as the fit, ± its standard error): "
                         + "; ".join(undetermined) + "."))
    bad = {m: k for m, k in n_unrelaxed.items() if k}
    if bad:
        blocks.append(_p("Runs that hit the time limit are included in the fits: "
                         + ", ".join(f"{_model_label(m)}: {k}" for m, k in bad.items()) + "."))
    if notes:
        blocks.append(_p("Not fitted:\n" + "\n".join(f"- {n}" for n in notes)))
    return blocks


def _figure_section(figures_dir, report_dir):
    blocks = [_h(2, "Figures")]
    found = False
    for key, stem in FIGURE_STEMS.items():
        png = Path(figures_dir) / f"{stem}.png"
        if png.is_file():
            rel = Path(os.path.relpath(png.resolve(), Path(report_dir).resolve())).as_posix()
            blocks.append(_img(rel, FIGURE_CAPTIONS[key]))
            found = True
        else:
            blocks.append(_p(f"{FIGURE_CAPTIONS[key].split('.')[0]}. {key}: not found "
                             f"({png}); make it with `python -m analysis.figures`."))
    if not found:
        blocks[1:] = [_p(f"No figures found in {figures_dir}: make them with "
                         "`python -m analysis.figures --results RESULTS.csv --out "
                         f"{figures_dir}`.")]
    return blocks


_SETTING_COLS = [
    ("preset", "preset", None, 1.0),
    ("stiffness_scale", "stiffness_scale (Y used / Y)", ".3g", 1.0),
    ("box_factor", "box_factor (Lx / ⟨d⟩)", ".3g", 1.0),
    ("bed_depth_factor", "bed_depth_factor", ".3g", 1.0),
    ("ke_relative", "ke_relative (relaxation criterion)", ".3g", 1.0),
    ("rattler_fraction", "rattler_fraction", ".3g", 1.0),
    ("restitution", "restitution e", ".3g", 1.0),
    ("tension_damping", "tension_damping", None, 1.0),
    ("friction_normal", "friction_normal", None, 1.0),
    ("dt_s", "dt (ns)", ".4g", 1e9),
    ("time_limit_s", "time limit (ms)", ".4g", 1e3),
    ("sim_time_s", "simulated time (ms)", ".4g", 1e3),
    ("d_cut_um", "truncation size d_cut (µm)", ".4g", 1.0),
    ("lost_mass_fraction", "mass fraction lost by truncation", ".3g", 1.0),
]

_RUN_COLS = [
    ("name", "name", None, 1.0), ("sample", "sample", None, 1.0),
    ("model", "model", None, 1.0), ("preset", "preset", None, 1.0),
    ("seed", "seed", "d", 1.0), ("n_particles", "N", "d", 1.0),
    ("stiffness_scale", "stiffness", ".3g", 1.0), ("box_factor", "box", ".3g", 1.0),
    ("bed_depth_factor", "depth", ".3g", 1.0), ("dt_s", "dt (ns)", ".3g", 1e9),
    ("time_limit_s", "limit (ms)", ".3g", 1e3), ("sim_time_s", "t (ms)", ".3g", 1e3),
    ("relaxed", "relaxed", None, 1.0), ("phi_mean", "Φ", ".3f", 1.0),
    ("wall_s", "wall (min)", ".3g", 1.0 / 60.0),
]


def _cell(row, col, spec, scale):
    if col not in row.index:
        return "–"
    v = row[col]
    if spec is None:
        return "–" if (v is None or (isinstance(v, float) and math.isnan(v))) else str(v)
    if spec == "d":
        x = _num(v)
        return "–" if not math.isfinite(x) else str(int(round(x)))
    return _fmt(v, spec, scale)


def _settings_section(res):
    if res is None:
        return [_h(2, "Run settings"), _p("No results table given.")]
    rows = [{"setting": label, "value(s)": _values(res, col, spec or ".4g", scale)
             if spec else _values(res, col)}
            for col, label, spec, scale in _SETTING_COLS if col in res.columns]
    blocks = [_h(2, "Run settings"), _table(pd.DataFrame(rows))]
    if "relaxed" in res.columns:
        bad = res[~res["relaxed"]]
        txt = f"{len(res) - len(bad)} of {len(res)} runs relaxed"
        if "relaxed_by" in res.columns and len(bad) < len(res):
            by = res.loc[res["relaxed"], "relaxed_by"].value_counts()
            txt += " (" + ", ".join(f"{n} by {k}" for k, n in by.items()) + ")"
        txt += "."
        if len(bad):
            names = bad["name"] if "name" in bad.columns else bad.index.astype(str)
            txt += " Not relaxed (time limit reached): " + ", ".join(map(str, names)) + "."
        blocks.append(_p(txt))
    per_run = pd.DataFrame([{label: _cell(r, col, spec, scale)
                             for col, label, spec, scale in _RUN_COLS if col in res.columns}
                            for _, r in res.iterrows()])
    blocks += [_h(3, "Runs"), _table(per_run)]
    return blocks


def _provenance_section(res):
    if res is None:
        return []
    rows = []
    for col, label in (("code_version", "code version (git describe)"),
                       ("engine_version", "engine"), ("python", "Python"),
                       ("host", "host"), ("seed", "seeds")):
        if col in res.columns:
            rows.append({"item": label, "value": _values(res, col, "g")})
    if "wall_s" in res.columns:
        w = pd.to_numeric(res["wall_s"], errors="coerce").dropna().to_numpy(float)
        if w.size:
            rows.append({"item": "wall time, total", "value": f"{w.sum() / 3600:.3g} h "
                                                             f"({w.sum() / 60:.4g} min)"})
            rows.append({"item": "wall time per run (mean, min – max)",
                         "value": f"{w.mean() / 60:.3g} min, {w.min() / 60:.3g} – "
                                  f"{w.max() / 60:.3g} min"})
    rows.append({"item": "runs", "value": str(len(res))})
    blocks = [_h(2, "Provenance"), _table(pd.DataFrame(rows))]
    if "code_version" in res.columns:
        cv = {str(v) for v in res["code_version"].dropna()}
        if len(cv) > 1:
            blocks.append(_p("**Warning:** the runs were made with different code versions."))
        if any(v.endswith("-dirty") for v in cv):
            blocks.append(_p("**Note:** some runs were made from a working tree with "
                             "uncommitted changes (`-dirty`)."))
    return blocks


def _flatten(d, prefix=""):
    out = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out += _flatten(v, key + ".")
        elif isinstance(v, (list, tuple)):
            out.append((key, ", ".join(str(x) for x in v)))
        elif isinstance(v, float):
            out.append((key, f"{v:.6g}"))
        else:
            out.append((key, "null" if v is None else str(v)))
    return out


def _convergence_section(path, res, extra_quick_scales=None):
    if path is None or not Path(path).is_file():
        return []
    from analysis.convergence import (TOLERANCE, convergence_summary, convergence_table,
                                      paired_differences, quick_scales_from, stiffness_trend)

    quick = quick_scales_from(res, extra_quick_scales)
    tab = convergence_table(path)
    runs = pd.DataFrame({
        "sample": tab["sample"], "Y_used/Y": tab["stiffness_scale"].map(lambda v: f"{v:g}"),
        "box (⟨d⟩)": tab["box_factor"].map(lambda v: f"{v:g}"),
        "bed (⟨d⟩)": tab["bed_depth_factor"].map(lambda v: "–" if not np.isfinite(v) else f"{v:g}"),
        "seed": tab["seed"],
        "N": tab["n_particles"], "Φ": tab["phi"].map(lambda v: f"{v:.3f}"),
        "sub-box std": tab["phi_std"].map(lambda v: f"{v:.3f}"),
        "relaxed by": tab["relaxed_by"], "wall (min)": tab["wall_min"].map(lambda v: f"{v:.0f}")})
    summ = convergence_summary(path, quick)
    summary = pd.DataFrame({
        "sample": summ["sample"], "Y_used/Y": summ["stiffness_scale"].map(lambda v: f"{v:g}"),
        "quick": summ["is_quick"].map({True: "yes", False: ""}), "seeds": summ["n_seeds"],
        "Φ (mean over seeds)": summ["phi"].map(lambda v: f"{v:.3f}"),
        "seed std": summ["seed_std"].map(lambda v: "–" if not np.isfinite(v) else f"{v:.3f}"),
        "sub-box s.e.": summ["phi_sem"].map(lambda v: f"{v:.3f}"),
        "Φ − Φ(stiffest)": summ["delta_to_stiffest"].map(lambda v: f"{v:+.3f}")})
    trend = pd.concat([stiffness_trend(path, quick).assign(measure="Eq. 11"),
                       stiffness_trend(path, quick, "phi_exact").assign(measure="sphere-slab")],
                      ignore_index=True)
    blocks = [_h(2, "Stiffness convergence of the quick preset"),
              _p(f"From `{path}` (`make convergence`). The quick preset must lie within {TOLERANCE} "
                 "of the converged Φ; a difference counts only where it exceeds the seed-to-seed "
                 "scatter and the sub-box standard error."),
              _table(summary)]
    if len(trend):
        pm = "±"
        blocks += [_h(3, "Trend with stiffness"),
                   _p("Least-squares line Φ = Φ(Y) + b log10(Y_used/Y) through the runs of the main box "
                      "and bed depth, with one intercept per seed: the slope b is measured within seeds "
                      "(a seed fixes the particles), and seeds run at one scale only are left out. "
                      "Φ(Y), the mean of the seeds' intercepts, extrapolates to the real stiffness, and "
                      "quick − Φ(Y) = b log10(quick scale). Standard errors from the residual scatter."),
                   _table(pd.DataFrame({
                       "sample": trend["sample"], "Φ measure": trend["measure"],
                       "runs": trend["n_runs"], "seeds": trend["n_seeds"], "scales": trend["n_scales"],
                       "Y_used/Y range": [f"{a:g}–{b:g}" for a, b in zip(trend["scale_min"], trend["scale_max"])],
                       "b per decade": [f"{v:+.4f} {pm} {e:.4f}" for v, e in zip(trend["slope_per_decade"], trend["slope_se"])],
                       "Φ(Y)": [f"{v:.3f} {pm} {e:.3f}" for v, e in zip(trend["phi_at_Y"], trend["phi_at_Y_se"])],
                       "residual std": trend["residual_std"].map(lambda v: f"{v:.3f}"),
                       "quick − Φ(Y)": [("–" if not np.isfinite(v) else f"{v:+.3f} {pm} {e:.3f}")
                                        for v, e in zip(trend["quick_minus_phi_at_Y"],
                                                        trend["quick_minus_phi_at_Y_se"])],
                       f"within {TOLERANCE}": trend["within_tolerance"]})),
                   _p(f"“within {TOLERANCE}”: yes if |quick − Φ(Y)| plus one standard error is at most "
                      f"{TOLERANCE}, no if minus one standard error it still exceeds {TOLERANCE}, open "
                      "otherwise (only more runs can decide).")]
    paired = paired_differences(path, quick)
    if len(paired):
        blocks += [_h(3, "Paired with the quick scale"),
                   _p("Φ(scale) − Φ(quick) over the seeds run at both: a seed fixes the particles and "
                      "their placement, so the seed-to-seed scatter of the packing cancels."),
                   _table(pd.DataFrame({
                       "sample": paired["sample"],
                       "Y_used/Y": paired["stiffness_scale"].map(lambda v: f"{v:g}"),
                       "quick": paired["quick_scale"].map(lambda v: f"{v:g}"),
                       "seeds": paired["seeds"], "differences": paired["differences"],
                       "mean ± s.e.": [f"{m:+.4f}" + ("" if not np.isfinite(e) else f" ± {e:.4f}")
                                       for m, e in zip(paired["mean_difference"], paired["difference_se"])]}))]
    return blocks + [_h(3, "Runs"), _table(runs)]


def _cost_section(path):
    if path is None or not Path(path).is_file():
        return []
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        return [_h(2, "Cost of the paper preset"), _p(f"{path}: cannot read ({exc}).")]
    if not isinstance(data, dict):
        data = {"value": data}
    df = pd.DataFrame(_flatten(data), columns=["key", "value"])
    return [_h(2, "Cost of the paper preset"), _p(f"From `{path}`."), _table(df)]


# ---------------------------------------------------------------------------
# public API
# ---------------------------------------------------------------------------
def build_report(results, figures_dir="figures", report_dir="reports", paper_cost=None,
                 samples=None, phi_inf=PHI_INF_DEFAULT, convergence=None, quick_scales=None):
    """The report as a list of blocks (see :func:`render_markdown`, :func:`render_html`).

    Parameters
    ----------
    results : str, Path, DataFrame or None
        Results table of a batch (one row per run), or None for the experiment only.
    figures_dir : str or Path
        Folder holding ``fig1_psd.png`` etc. (:data:`analysis.figures.FIGURE_STEMS`).
    report_dir : str or Path
        Folder the report is written to (image paths are relative to it).
    paper_cost : str, Path or None
        JSON file for the section "Cost of the paper preset"; skipped if None or absent.
    samples : DataFrame, optional
        Sample table; default ``data/samples.csv``.
    phi_inf : float
        Fixed ``Phi_inf`` of the Eq. 12 fits.
    convergence : str, Path or None
        Results table of ``studies/convergence.csv``; section skipped if None or absent.
    quick_scales : dict, optional
        ``{sample: stiffness_scale}`` of the quick preset for samples whose quick run is not
        in ``results`` (see :func:`analysis.convergence.quick_scales_from`).

    Returns
    -------
    list of tuple
    """
    from analysis.psd import load_samples

    table = load_samples() if samples is None else samples
    res = None if results is None else read_results(results)
    src = "results table given as a DataFrame" if isinstance(results, pd.DataFrame) else (
        f"`{results}`" if results is not None else "no results table")
    now = _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    n_runs = 0 if res is None else len(res)
    blocks = [_h(1, "powderpack study: packing fraction of fine glass powders vs size"),
              _p(f"Source: {src}, {n_runs} run(s); generated {now}. Reference: Parteli et al., "
                 "Sci. Rep. 4:6227 (2014); model sets I (none), II (jkr), III (jkr+vdw) as in "
                 "STUDY.md.")]
    blocks += _sample_section(res, table)
    blocks += _fit_section(res, table, phi_inf)
    blocks += _figure_section(figures_dir, report_dir)
    blocks += _settings_section(res)
    blocks += _provenance_section(res)
    blocks += _convergence_section(convergence, res, quick_scales)
    blocks += _cost_section(paper_cost)
    return blocks


def write_report(results, out_md, figures_dir="figures", paper_cost=DEFAULT_PAPER_COST,
                 samples=None, phi_inf=PHI_INF_DEFAULT, convergence=DEFAULT_CONVERGENCE,
                 quick_scales=None):
    """Write the Markdown report ``out_md`` and the HTML page beside it.

    Parameters
    ----------
    results : str, Path, DataFrame or None
        Results table (see :func:`build_report`).
    out_md : str or Path
        Markdown output path; the HTML goes to the same path with suffix ``.html``.
    figures_dir, paper_cost, samples, phi_inf, convergence, quick_scales
        See :func:`build_report`.

    Returns
    -------
    (Path, Path)
        The Markdown and HTML files written.
    """
    out_md = Path(out_md)
    out_md.parent.mkdir(parents=True, exist_ok=True)
    blocks = build_report(results, figures_dir=figures_dir, report_dir=out_md.parent,
                          paper_cost=paper_cost, samples=samples, phi_inf=phi_inf,
                          convergence=convergence, quick_scales=quick_scales)
    out_html = out_md.with_suffix(".html")
    for path, text in ((out_md, render_markdown(blocks)),
                       (out_html, render_html(blocks, blocks[0][2]))):
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    return out_md, out_html


def main(argv=None) -> int:
    """``python -m analysis.report``: write the Markdown and HTML report."""
    p = argparse.ArgumentParser(prog="python -m analysis.report",
                                description="Markdown + HTML report of a study.")
    p.add_argument("--results", default=None, help="results.csv of a batch")
    p.add_argument("--out", default="reports/study.md",
                   help="Markdown output (HTML beside it), default reports/study.md")
    p.add_argument("--figures", default="figures",
                   help="folder with the figure PNGs (default figures/)")
    p.add_argument("--paper-cost", default=str(DEFAULT_PAPER_COST),
                   help="JSON for 'Cost of the paper preset' (default "
                        "results/paper_cost.json; skipped if absent)")
    p.add_argument("--convergence", default=str(DEFAULT_CONVERGENCE),
                   help="results.csv of studies/convergence.csv (default "
                        "results/convergence/results.csv; skipped if absent)")
    p.add_argument("--quick-scales", default="", metavar="SAMPLE=S,...",
                   help="quick preset's Y_used/Y for samples whose quick run is not in "
                        "--results yet, e.g. a=0.05")
    p.add_argument("--make-figures", action="store_true",
                   help="make the figures first (python -m analysis.figures)")
    p.add_argument("--run-dir", default=None, help="run folder for Fig. 2 (--make-figures)")
    args = p.parse_args(argv)
    prog = "analysis.report"
    try:
        from analysis.convergence import parse_quick_scales

        extra_quick = parse_quick_scales(args.quick_scales)
        if args.make_figures:
            from analysis import figures
            argv_f = ["--out", args.figures]
            if args.results:
                argv_f += ["--results", args.results]
            if args.run_dir:
                argv_f += ["--run-dir", args.run_dir]
            if args.convergence and Path(args.convergence).is_file():
                argv_f += ["--convergence", args.convergence]
            if args.quick_scales:
                argv_f += ["--quick-scales", args.quick_scales]
            rc = figures.main(argv_f)
            if rc:
                return rc
        md, page = write_report(args.results, args.out, figures_dir=args.figures,
                                paper_cost=args.paper_cost, convergence=args.convergence,
                                quick_scales=extra_quick)
    except ParameterError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {md}\nwrote {page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
