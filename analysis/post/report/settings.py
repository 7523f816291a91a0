"""Report sections: the run settings, the table of runs and their provenance."""
from __future__ import annotations

import pandas as pd

from analysis.post.report.document import heading, paragraph, table
from analysis.post.report.text import distinct_values, row_cell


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


def settings_section(res):
    if res is None:
        return [heading(2, "Run settings"), paragraph("No results table given.")]
    rows = [{"setting": label, "value(s)": distinct_values(res, col, spec or ".4g", scale)
             if spec else distinct_values(res, col)}
            for col, label, spec, scale in _SETTING_COLS if col in res.columns]
    blocks = [heading(2, "Run settings"), table(pd.DataFrame(rows))]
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
        blocks.append(paragraph(txt))
    per_run = pd.DataFrame([{label: row_cell(r, col, spec, scale)
                             for col, label, spec, scale in _RUN_COLS if col in res.columns}
                            for _, r in res.iterrows()])
    blocks += [heading(3, "Runs"), table(per_run)]
    return blocks


def provenance_section(res):
    if res is None:
        return []
    rows = []
    for col, label in (("code_version", "code version (git describe)"),
                       ("engine_version", "engine"), ("python", "Python"),
                       ("host", "host"), ("seed", "seeds")):
        if col in res.columns:
            rows.append({"item": label, "value": distinct_values(res, col, "g")})
    if "wall_s" in res.columns:
        w = pd.to_numeric(res["wall_s"], errors="coerce").dropna().to_numpy(float)
        if w.size:
            rows.append({"item": "wall time, total", "value": f"{w.sum() / 3600:.3g} h "
                                                             f"({w.sum() / 60:.4g} min)"})
            rows.append({"item": "wall time per run (mean, min – max)",
                         "value": f"{w.mean() / 60:.3g} min, {w.min() / 60:.3g} – "
                                  f"{w.max() / 60:.3g} min"})
    rows.append({"item": "runs", "value": str(len(res))})
    blocks = [heading(2, "Provenance"), table(pd.DataFrame(rows))]
    if "code_version" in res.columns:
        cv = {str(v) for v in res["code_version"].dropna()}
        if len(cv) > 1:
            blocks.append(paragraph("**Warning:** the runs were made with different code versions."))
        if any(v.endswith("-dirty") for v in cv):
            blocks.append(paragraph(_dirty_note(res)))
    return blocks


def _dirty_note(res) -> str:
    """What ``-dirty`` means for the runs of ``res``: uncommitted changes in the working
    tree, of the code itself where a run's ``code_changes`` names files ('none': the code
    was the commit's, the changes were results or documents; blank or 'unknown': not
    known)."""
    note = "**Note:** some runs were made from a working tree with uncommitted changes (`-dirty`)"
    if "code_changes" not in res.columns:
        return note + "."
    changes = res["code_changes"].fillna("unknown").astype(str).str.strip()
    known = res["code_version"].astype(str).str.endswith("-dirty") & ~changes.isin(["unknown", ""])
    code = known & (changes != "none")
    return (f"{note}; of {int(known.sum())} such runs that record `code_changes`, "
            f"{int(code.sum())} ran code that differed from its commit, the others only "
            "results or documents beside it.")
