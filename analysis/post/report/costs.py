"""Report sections: the measured cost of the runs (core-hours) and the extrapolated cost
of the paper preset (results/paper_cost.json)."""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from analysis.post.fit import core_hours
from analysis.post.report.document import heading, paragraph, table
from analysis.post.report.text import distinct_values, model_label, models_present


def _hours_cell(h):
    """Core-hours of one cell: one run as is, several as 'mean (min – max)'."""
    h = h.dropna()
    if h.empty:
        return "–"
    if len(h) == 1:
        return f"{h.iloc[0]:.2f}"
    return f"{h.mean():.2f} ({h.min():.2f} – {h.max():.2f})"


def measured_cost_section(res):
    """Per sample, what its runs cost (core-hours per model), and what the whole set of
    runs takes on 2 cores and on a node with a core per run."""
    if res is None or "wall_s" not in res.columns or "sample" not in res.columns:
        return []
    res = res.assign(core_h=core_hours(res))
    if not res["core_h"].notna().any():
        return []
    models = models_present(res)
    rows = []
    for s, sel in res.groupby("sample", sort=True):
        r = {"sample": s, "N": distinct_values(sel, "n_particles", ".0f"),
             "Y used / Y": distinct_values(sel, "stiffness_scale", ".3g"),
             "dt (ns)": distinct_values(sel, "dt_s", ".3g", 1e9), "runs": str(len(sel))}
        for m in models:
            r[f"core-h, {model_label(m)}"] = _hours_cell(sel.loc[sel["model"] == m, "core_h"])
        r["core-h, all runs"] = f"{sel['core_h'].sum():.2f}"
        rows.append(r)
    h = res["core_h"].dropna()
    longest = res.loc[h.idxmax()]
    name = longest["name"] if "name" in res.columns else f"{longest['sample']} {longest['model']}"
    total = h.sum()
    text = (f"{len(h)} runs, {total:.3g} core-hours in all (CPU time of each result.json, "
            "or wall time × MPI ranks where it has none, resumed checkpoints included); "
            f"the longest is `{name}`, "
            f"{h.max():.2f} core-hours. On 2 cores, two runs at a time (`make study`, JOBS=2), "
            f"they take about {max(total / 2, h.max()):.2f} h of wall time, the larger of half "
            "the total and the longest run; with a core per run (JOBS at least the number of "
            "runs, as on a 64-core node) they take the longest run's time. A cell of several "
            "seeds gives their mean (min – max).")
    return [heading(2, "Measured cost of the runs"), table(pd.DataFrame(rows)), paragraph(text)]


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


def paper_cost_section(path):
    if path is None or not Path(path).is_file():
        return []
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        return [heading(2, "Cost of the paper preset"), paragraph(f"{path}: cannot read ({exc}).")]
    if not isinstance(data, dict):
        data = {"value": data}
    # a list of records (one per sample) is a table of its own, not one cell
    records = {k: v for k, v in data.items()
               if isinstance(v, list) and v and all(isinstance(x, dict) for x in v)}
    scalars = {k: v for k, v in data.items() if k not in records}
    blocks = [heading(2, "Cost of the paper preset"), paragraph(f"From `{path}`."),
              table(pd.DataFrame(_flatten(scalars), columns=["key", "value"]))]
    for key, rows in records.items():
        df = pd.DataFrame(rows).map(lambda v: f"{v:.4g}" if isinstance(v, float) else v)
        blocks += [paragraph(f"`{key}`, one row each:"), table(df)]
    return blocks


