"""Report section: the stiffness convergence of the quick preset (studies/convergence.csv)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from analysis.post.fit import adhesion_rule
from analysis.post.report.document import heading, paragraph, table


def _adhesion_rule(path):
    """The adhesion scaling of a results table's runs, as text."""
    rules = adhesion_rule(path)
    kept = " (γ and A_H kept at the softened Y)" if rules == "none" else ""
    return f"adhesion scaling {rules}{kept}"


def convergence_section(path, res, extra_quick_scales=None, quick_table=None):
    if path is None or not Path(path).is_file():
        return []
    from analysis.post.convergence import (TOLERANCE, convergence_summary, convergence_table,
                                           paired_differences, quick_scales_from, stiffness_trend)

    quick = quick_scales_from(res if quick_table is None else quick_table, extra_quick_scales)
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
    blocks = [heading(2, "Stiffness convergence of the quick preset"),
              paragraph(f"From `{path}` (`make convergence`), {_adhesion_rule(path)}. "
                        f"The quick preset must lie within {TOLERANCE} "
                        "of the converged Φ; a difference counts only where it exceeds the seed-to-seed "
                        "scatter and the sub-box standard error."
                        + ("" if quick_table is None else
                           f" “quick” marks the stiffness scale of the runs of `{quick_table}`.")),
              table(summary)]
    if len(trend):
        pm = "±"
        blocks += [heading(3, "Trend with stiffness"),
                   paragraph("Least-squares line Φ = Φ(Y) + b log10(Y_used/Y) through the runs of the main box "
                             "and bed depth, with one intercept per seed: the slope b is measured within seeds "
                             "(a seed fixes the particles), and seeds run at one scale only are left out. "
                             "Φ(Y), the mean of the seeds' intercepts, extrapolates to the real stiffness, and "
                             "quick − Φ(Y) = b log10(quick scale). Standard errors from the residual scatter."),
                   table(pd.DataFrame({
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
                   paragraph(f"“within {TOLERANCE}”: yes if |quick − Φ(Y)| plus one standard error is at most "
                             f"{TOLERANCE}, no if minus one standard error it still exceeds {TOLERANCE}, open "
                             "otherwise (only more runs can decide).")]
    paired = paired_differences(path, quick)
    if len(paired):
        blocks += [heading(3, "Paired with the quick scale"),
                   paragraph("Φ(scale) − Φ(quick) over the seeds run at both: a seed fixes the particles and "
                             "their placement, so the seed-to-seed scatter of the packing cancels."),
                   table(pd.DataFrame({
                      "sample": paired["sample"],
                      "Y_used/Y": paired["stiffness_scale"].map(lambda v: f"{v:g}"),
                      "quick": paired["quick_scale"].map(lambda v: f"{v:g}"),
                      "seeds": paired["seeds"], "differences": paired["differences"],
                      "mean ± s.e.": [f"{m:+.4f}" + ("" if not np.isfinite(e) else f" ± {e:.4f}")
                                      for m, e in zip(paired["mean_difference"], paired["difference_se"])]}))]
    return blocks + [heading(3, "Runs"), table(runs)]
