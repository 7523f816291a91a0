"""Report section: the findings first, numbered, each a number with its uncertainty and the
command that prints it (from the seed means and the Eq. 12 fits of the results table)."""
from __future__ import annotations

import math

import numpy as np

from analysis.errors import ParameterError
from analysis.post.fit import SET_NAME, fit_sets, rms_to_experiment
from analysis.post.pouring import curve_fits
from analysis.post.report.document import heading, paragraph

AGREEMENT = 0.03   # |Phi - Phi exp| of a sample that counts as a match (docs/study.md)


def _error(cell):
    """The uncertainty of a cell's Phi: the standard error over its seeds, or, for one
    seed, the standard deviation over the 4 sub-boxes."""
    return cell.phi_sem if cell.n_seeds >= 2 else cell.phi_std_sub


def _signed(cell, phi_exp):
    err = _error(cell)
    tail = f" ± {err:.3f}" if math.isfinite(err) else ""
    return f"{cell.sample} {cell.phi - phi_exp:+.3f}{tail}"


def _set_lines(set_cells, samples, src):
    """Where set III meets the experiment within AGREEMENT and where it does not."""
    exp = samples["phi_exp"]
    near = [c for c in set_cells if abs(c.phi - exp[c.sample]) <= AGREEMENT]
    far = [c for c in set_cells if abs(c.phi - exp[c.sample]) > AGREEMENT]
    lines = []
    if near:
        lines.append(f"Set III (jkr+vdw) meets the experiment within {AGREEMENT} on "
                     f"{len(near)} sample(s), Φ − Φ exp = "
                     + ", ".join(_signed(c, exp[c.sample]) for c in near)
                     + f" (`powderpack table {src}`).")
    if far:
        phis = [c.phi for c in far]
        lines.append(f"On {', '.join(c.sample for c in far)} set III lies at "
                     f"{min(phis):.3f}–{max(phis):.3f} where the experiment spans "
                     f"{min(exp[c.sample] for c in far):.2f}–{max(exp[c.sample] for c in far):.2f}: "
                     + ", ".join(_signed(c, exp[c.sample]) for c in far)
                     + f" (`powderpack table {src}`).")
    return lines


def _size_trend(fit, label, model, src):
    """One line on the size dependence a set's Eq. 12 fit (Phi_inf free) finds."""
    if fit is None or isinstance(fit, ParameterError):
        return None
    if not fit.determined and not fit.step:
        return (f"{label} shows no size trend: its Eq. 12 fit with Φ∞ free runs to α → 0, "
                f"a constant Φ = {fit.phi_const:.3f} ± {fit.phi_const_err:.3f} "
                f"(`powderpack fit {src} --model {model} --free-phi-inf`).")
    return None


def _exponent(fits, src):
    """Set III's Eq. 12 exponent with Phi_inf fixed beside the experiment's."""
    own, exp = fits.get(("jkr+vdw", False)), fits.get(("experiment", False))
    if any(isinstance(f, ParameterError) or f is None or not f.determined for f in (own, exp)):
        return None
    return (f"Eq. 12 with Φ∞ = {own.phi_inf:g}: set III α = {own.alpha:.2f} ± "
            f"{own.alpha_err:.2f}, the experiment α = {exp.alpha:.2f} ± {exp.alpha_err:.2f} "
            f"(`powderpack fit {src} --model jkr+vdw`, `powderpack fit --experiment`).")


def _adhesion(cells):
    """Set I minus set III over the samples run with both."""
    by = {(c.model, c.sample): c.phi for c in cells.itertuples()}
    drops = [by["none", s] - by["jkr+vdw", s] for m, s in by if m == "none" and ("jkr+vdw", s) in by]
    if not drops:
        return None
    return (f"Adhesion (set I − set III) lowers Φ by {min(drops):.2f}–{max(drops):.2f} on the "
            f"{len(drops)} samples run with both sets.")


def _release_line(path, released, samples, phi_inf, least=3):
    """Set III under each release rule of a table of released runs (``released``: its
    cells, analysis.post.pouring.summary) with at least ``least`` published samples: the
    range of Phi, the RMS distance to the experiment and the rule nearest to it."""
    curves = curve_fits(released[released["model"] == "jkr+vdw"], samples, phi_inf)
    curves = curves[curves["n_samples"] >= least]
    if curves.empty:
        return None
    pub = released[(released["model"] == "jkr+vdw")
                   & released["sample"].astype(str).isin(samples.index.astype(str))]
    parts = []
    for c in curves.itertuples():
        phi = pub.loc[pub["rule"] == c.rule, "phi"]
        parts.append(f"{c.rule} Φ = {phi.min():.3f}–{phi.max():.3f} on {c.n_samples} samples "
                     f"(RMS {c.rms:.3f})")
    best = curves.loc[curves["rms"].idxmin()]
    return (f"Set III by release rule (`{path}`, seed means; RMS to the experiment): "
            + "; ".join(parts) + f". Nearest the experiment: {best['rule']} "
            f"(`python -m analysis.post.pouring --results {path}`).")


def findings_section(res, samples, cells, src, phi_inf, released=None):
    """The numbered findings of a results table, then one per table of released runs
    (``released``: {path: cells}, :func:`_release_line`); empty without runs of set III."""
    if cells is None or not (cells["model"] == "jkr+vdw").any():
        return []
    set3 = [c for c in cells.itertuples() if c.model == "jkr+vdw" and c.sample in samples.index]
    fits = fit_sets(res, samples, phi_inf)
    rms = rms_to_experiment(cells, samples)
    lines = _set_lines(set3, samples, src)
    lines.append("RMS distance to the experiment over the published samples: " + ", ".join(
        f"set {SET_NAME.get(m, m)} {rms.loc[m, 'rms']:.3f} ({int(rms.loc[m, 'n_samples'])} samples)"
        for m in rms.index if np.isfinite(rms.loc[m, "rms"])) + ".")
    lines += [line for line in (_size_trend(fits.get(("jkr", True)), "Set II (jkr)", "jkr", src),
                                _exponent(fits, src), _adhesion(cells)) if line]
    lines += [line for path, rel in (released or {}).items()
              if (line := _release_line(path, rel, samples, phi_inf))]
    text = "\n".join(f"{k}. {line}" for k, line in enumerate(lines, 1))
    return [heading(2, "Findings"),
            paragraph(text),
            paragraph("Uncertainties: the standard error over the seeds, or for one seed the "
                      "standard deviation over the 4 sub-boxes of its bed; the tables below "
                      "give every cell.")]
