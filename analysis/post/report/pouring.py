"""Report section: packing under a release speed (a results table of released runs,
``--pouring``): the cells with their seeds and Ad, each curve's Eq. 12 fit and RMS
distance to the experiment, and the two figures of :mod:`analysis.post.pouring`."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from analysis.errors import ParameterError
from analysis.post.arrival import OUTLET_HEIGHT_M, needed_arrival
from analysis.post.fit import PHI_INF_DEFAULT
from analysis.post.pouring import LIU_BOUNDARIES, curve_fits, default_stem, summary
from analysis.post.report.document import heading, image, paragraph, table
from analysis.post.report.gallery import png_link
from analysis.post.report.text import fmt, model_label, plus_minus



def _cell_rows(cells) -> pd.DataFrame:
    return pd.DataFrame({
        "bed": cells["sample"], "set": cells["model"].map(model_label), "release": cells["rule"],
        "seeds": cells["n_seeds"].astype(int),
        "Φ (± s.e.)": [plus_minus(p, e) if n >= 2 else f"{p:.3f}"
                       for p, e, n in zip(cells["phi"], cells["phi_sem"], cells["n_seeds"])],
        "impact U (m/s)": [fmt(v, ".3g") for v in cells.get("impact_speed_m_s", pd.Series(
            [float("nan")] * len(cells)))],
        "Ad": [fmt(v, ".3g") for v in cells["ad"]],
        "thrown up": [fmt(v, ".2f") for v in cells.get("rebound_share", pd.Series(
            [float("nan")] * len(cells)))],
        "core-min per run": [fmt(v, ".0f") for v in cells.get("core_min", pd.Series(
            [float("nan")] * len(cells)))]})


def _fit_rows(fits) -> pd.DataFrame:
    rows = []
    for _, r in fits.iterrows():
        f = r["fit"]
        ok = not isinstance(f, ParameterError) and f.determined
        rows.append({"set": model_label(r["model"]), "release": r["rule"],
                     "samples": int(r["n_samples"]),
                     "C (µm^α)": plus_minus(f.C, f.C_err) if ok else "–",
                     "α": plus_minus(f.alpha, f.alpha_err) if ok else "–",
                     "r": f"{f.r:.4f}" if ok else "–",
                     "RMS Φ − Φ exp": fmt(r["rms"], ".3f"),
                     "note": "" if ok else (str(f) if isinstance(f, ParameterError)
                                            else "not determined")})
    return pd.DataFrame(rows)


def _arrival_blocks(cells, samples) -> list:
    """The arrival the experiment needs (analysis.post.arrival), for a table whose set III
    cells hold published samples and at least three values of Ad."""
    own = cells[(cells["model"] == "jkr+vdw") & pd.notna(cells["ad"])]
    if own["ad"].nunique() < 3 or not own["sample"].astype(str).isin(samples.index.astype(str)).any():
        return []
    need = needed_arrival(cells, samples)
    rows = pd.DataFrame({
        "sample": need["sample"], "⟨d⟩ (µm)": [f"{v:.1f}" for v in need["mean_d_um"]],
        "Φ exp": [f"{v:.2f}" for v in need["phi_exp"]],
        "Ad needed": [fmt(v, ".3g") for v in need["ad_needed"]],
        "U needed (m/s)": [fmt(v, ".3g") for v in need["u_needed_m_s"]],
        "from rest": [fmt(v, ".3g") for v in need["u_rest_m_s"]],
        "terminal": [fmt(v, ".3g") for v in need["u_terminal_m_s"]],
        "free fall": [fmt(v, ".3g") for v in need["u_free_fall_m_s"]]})
    return [paragraph("The arrival the experiment needs (`analysis.post.arrival`): set III's Φ "
                      "against Ad over the cells above released without air drag (Ad does not "
                      "count the air's dissipation in the bed), made non-increasing by an isotonic "
                      "least-squares fit (weighted by the seeds) and read at each sample's "
                      "measured Φ, gives the Ad, and with the sample's ⟨d⟩ the impact speed "
                      "U = √(w / (2 ρ_p R Ad)), at which the model packs the sample as the "
                      "experiment did (–: the measured Φ lies outside the curve). Beside it, "
                      "the speeds of the rules (m/s): the table's release from rest, a sphere "
                      "of ⟨d⟩ at its terminal speed in still air (Schiller–Naumann) and free "
                      f"fall from the funnel's outlet, {OUTLET_HEIGHT_M * 100:g} cm. A "
                      "diagnostic of the rules, not a rule."), table(rows)]


def _figures(stem, figures_dir, report_dir):
    blocks = []
    for suffix, caption in (
            ("ad", "Φ against the adhesion number Ad (material γ, impact speed U), marker per "
                   "set, colour per bed, bars: standard error over the seeds; dotted: Ad ≈ "
                   f"{LIU_BOUNDARIES[0]:g} and ≈ {LIU_BOUNDARIES[1]:g} (Liu et al. 2015)."),
            ("size", "Φ against ⟨d⟩ per release rule (as Fig. 3), the experiment as open "
                     "circles, each curve's Eq. 12 fit (Φ∞ fixed)")):
        rel = png_link(figures_dir, f"{stem}_{suffix}", report_dir)[1]
        if rel is not None:
            blocks.append(image(rel, caption))
    return blocks


def pouring_section(pouring, samples, figures_dir="figures", report_dir="reports",
                    phi_inf=PHI_INF_DEFAULT, cells=None):
    """The section's blocks for one results table of released runs (``cells``: its
    summary, read from ``pouring`` if not given), with the figures
    ``fig_<folder of the table>_ad.png`` and ``_size.png`` found in ``figures_dir``; none
    when ``pouring`` is None or the file does not exist."""
    if pouring is None or not Path(pouring).is_file():
        return []
    cells = summary(pouring) if cells is None else cells
    fits = curve_fits(cells, samples, phi_inf)
    blocks = [heading(2, f"Packing under a release speed ({Path(pouring).parent.name}): "
                         "Φ against Ad and ⟨d⟩"),
              paragraph(f"Runs of `{pouring}`, released at U0 (or at each particle's terminal "
                        "speed with air drag). One row per bed (a sample, or a bed of one size), "
                        "set and release rule: Φ is the mean of Eq. 11's `phi_mean` over the "
                        "seeds ± its standard error; impact U: the speed at the bed that enters "
                        "Ad = w / (2 ρ_p U² R), w the work of adhesion of the material's γ "
                        "(2γ for set II; set III adds the Hamaker work of two flat surfaces at "
                        "D_min, docs/protocol.md; `adhesion_number_material`, the number that "
                        "the `similar` softening reproduces), mean over the seeds; thrown up: "
                        "the largest share of the particles whose centre lies more than one ⟨d⟩ "
                        "above the final bed at a snapshot after the column has landed (they "
                        "return at their own fall speed, not at U0; `analysis.sample.rebound`), "
                        "mean over the seeds; the cost: the CPU time of one run (wall time "
                        "× MPI ranks where it has none, which on the shared 2-core machine "
                        "counts its waits), mean over the seeds. Liu et al. (Soft Matter 11 (2015) "
                        f"6492) find Φ independent of adhesion below Ad ≈ {LIU_BOUNDARIES[0]:g} "
                        f"and saturated above Ad ≈ {LIU_BOUNDARIES[1]:g}."),
              table(_cell_rows(cells))]
    if len(fits):
        blocks += [paragraph("Eq. 12 per curve over the published samples, Φ∞ = "
                             f"{phi_inf:g} fixed, each sample weighted by the pooled seed "
                             "scatter of its curve as in the fits above; RMS: over the "
                             "published samples of the curve, its seed means minus the "
                             "measured Φ."), table(_fit_rows(fits))]
    blocks += _arrival_blocks(cells, samples)
    return blocks + _figures(default_stem(pouring), figures_dir, report_dir)
