"""Table cells of the report: numbers as text, distinct values of a column, set labels."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from analysis.post.fit import MODELS, SET_NAME


def number(v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return math.nan
    return x


def fmt(v, spec=".3g", scale=1.0, missing="–"):
    x = number(v)
    if not math.isfinite(x):
        return missing
    return format(x * scale, spec)


def distinct_values(df, col, spec=".4g", scale=1.0):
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


def model_label(m):
    return f"set {SET_NAME[m]} ({m})" if m in SET_NAME else m


def models_present(res):
    if res is None:
        return []
    present = list(dict.fromkeys(res["model"]))
    return [m for m in MODELS if m in present] + [m for m in present if m not in MODELS]


def plus_minus(value, error, spec=".3f"):
    return f"{fmt(value, spec)} ± {fmt(error, spec)}"


def row_cell(row, col, spec, scale):
    if col not in row.index:
        return "–"
    v = row[col]
    if spec is None:
        return "–" if (v is None or (isinstance(v, float) and math.isnan(v))) else str(v)
    if spec == "d":
        x = number(v)
        return "–" if not math.isfinite(x) else str(int(round(x)))
    return fmt(v, spec, scale)
