"""Report section: the packing fraction per sample and model beside the experiment."""
from __future__ import annotations

import math

import pandas as pd

from analysis.post.fit import SET_NAME
from analysis.post.report.document import heading, paragraph, table
from analysis.post.report.text import distinct_values, model_label, models_present, number


def _phi_cell(cell):
    """'Phi +- spread' of one cell of :func:`analysis.post.fit.seed_means`: one run: +- its
    sub-box standard deviation; several: +- the standard error over the runs (n);
    flag * if a run did not relax."""
    flag = "" if cell.relaxed else "*"
    if cell.n_seeds >= 2:
        return f"{cell.phi:.3f} ± {cell.phi_sem:.3f} (n={cell.n_seeds}){flag}"
    std = number(cell.phi_std_sub)
    return (f"{cell.phi:.3f} ± {std:.3f}" if math.isfinite(std) else f"{cell.phi:.3f}") + flag


def sample_section(res, samples, cells):
    models = models_present(res)
    by_cell = {} if cells is None else {(c.model, c.sample): c for c in cells.itertuples()}
    rows = []
    for s, row in samples.iterrows():
        r = {"sample": s, "⟨d⟩ exp (µm)": f"{row['mean_d_um']:.2f}"}
        sel_s = (res[res["sample"] == s] if res is not None and "sample" in res.columns
                 else None)
        if sel_s is not None and len(sel_s):
            r["⟨d⟩ sim (µm)"] = distinct_values(sel_s, "mean_d_um", ".2f")
        else:
            r["⟨d⟩ sim (µm)"] = "–"
        r["Φ exp"] = f"{row['phi_exp']:.2f}"
        for m in models:
            cell = by_cell.get((m, s))
            r[f"Φ {model_label(m)}"] = "–" if cell is None else _phi_cell(cell)
            r[f"ΔΦ {SET_NAME.get(m, m)}"] = ("–" if cell is None
                                             else f"{cell.phi - row['phi_exp']:+.3f}")
        rows.append(r)
    blocks = [heading(2, "Packing fraction per sample"),
              table(pd.DataFrame(rows)),
              paragraph("Φ exp: measured poured packing fraction (data/samples.csv); Φ of a model: "
                        "Eq. 11, mean ± standard deviation over the 4 lateral sub-boxes of one run, "
                        "or, for several runs (n seeds), mean over the runs ± its standard error "
                        "(standard deviation over the runs / √n, the error bar of Fig. 3); "
                        "ΔΦ = Φ model − Φ exp; * = at least one run hit the time limit before "
                        "relaxing; ⟨d⟩ sim: the mean size of the reconstructed (untruncated) "
                        "size distribution used by the runs.")]
    if res is not None and "sample" in res.columns:
        other = res[~res["sample"].isin(samples.index)]
        if len(other):
            blocks.append(paragraph(f"{len(other)} run(s) are not of a published sample (e.g. a PSD "
                                    "file) and appear only in the run tables below."))
    return blocks
