"""Tables read from files: the published sample table (data/samples.csv) and a user's
tabulated PSD (sizes with a density q3 or a cumulative Q3)."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.errors import ParameterError, plain
from analysis.paths import SAMPLES_CSV
from analysis.sample.psd.families import PSD, UM, PiecewiseLinearQ3


SAMPLE_COLUMNS = ("d1_3_um", "d50_3_um", "d99_3_um", "mean_d_um", "phi_exp")


def load_samples(path: str | Path = SAMPLES_CSV) -> pd.DataFrame:
    """Read the published sample table (``data/samples.csv``).

    Parameters
    ----------
    path : str or Path
        CSV with a ``sample`` column and the columns ``d1_3_um, d50_3_um, d99_3_um,
        mean_d_um, phi_exp`` (diameters in micrometres); lines starting with ``#``
        are comments.

    Returns
    -------
    pandas.DataFrame
        Indexed by the sample letter, one row per sample, the five columns as floats.

    Raises
    ------
    ParameterError
        If the file lacks a column or holds a non-numeric or non-positive diameter.
    """
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ParameterError(f"{path}: cannot read sample table ({exc})") from None
    df.columns = [str(c).strip() for c in df.columns]
    missing = [c for c in ("sample",) + SAMPLE_COLUMNS if c not in df.columns]
    if missing:
        raise ParameterError(f"{path}: missing column(s) {', '.join(missing)}")
    df["sample"] = df["sample"].astype(str).str.strip()
    df = df.set_index("sample")[list(SAMPLE_COLUMNS)]
    for col in SAMPLE_COLUMNS:
        values = pd.to_numeric(df[col], errors="coerce")
        bad = ~np.isfinite(values.to_numpy(float))
        if col != "phi_exp":
            bad |= ~(values.to_numpy(float) > 0)
        if bad.any():
            s = df.index[np.argmax(bad)]
            raise ParameterError(
                f"{path}: sample {plain(s)!r}: {col}={plain(df.loc[s, col])!r} must be a positive number"
            )
        df[col] = values.astype(float)
    return df


def _validate_table(d_um, values, kind, where, source):
    """Check a (d, q3 or Q3) table; return (d_m, Q3 fraction). ``where[k]`` names row k."""
    d_um = np.asarray(d_um, dtype=float)
    values = np.asarray(values, dtype=float)
    pre = f"{source}: " if source else ""
    if d_um.ndim != 1 or values.shape != d_um.shape:
        raise ParameterError(f"{pre}d_um and {kind} must be 1-d arrays of equal length")
    if d_um.size < 2:
        raise ParameterError(f"{pre}a PSD table needs at least 2 rows, got {d_um.size}")
    for k in range(d_um.size):
        if not np.isfinite(d_um[k]) or d_um[k] <= 0:
            raise ParameterError(f"{pre}{where[k]}: d_um={plain(d_um[k])!r} must be a finite "
                                 f"positive size")
        if not np.isfinite(values[k]) or values[k] < 0:
            raise ParameterError(f"{pre}{where[k]}: {kind}={plain(values[k])!r} must be a finite "
                                 f"number >= 0")
    dec = np.flatnonzero(np.diff(d_um) <= 0)
    if dec.size:
        k = dec[0] + 1
        raise ParameterError(f"{pre}{where[k]}: d_um={plain(d_um[k])!r} is not larger than the "
                             f"previous size {plain(d_um[k - 1])!r} (sizes must increase)")
    if kind == "Q3":
        percent = values.max() > 1.0 + 1e-9
        top = 100.0 if percent else 1.0
        unit = "percent" if percent else "fraction"
        over = np.flatnonzero(values > top * (1 + 1e-9))
        if over.size:
            k = over[0]
            raise ParameterError(f"{pre}{where[k]}: Q3={plain(values[k])!r} outside [0, {top:g}] "
                                 f"({unit})")
        dec = np.flatnonzero(np.diff(values) < 0)
        if dec.size:
            k = dec[0] + 1
            raise ParameterError(f"{pre}{where[k]}: Q3={plain(values[k])!r} is smaller than the "
                                 f"previous value {plain(values[k - 1])!r} (Q3 must not decrease)")
        Q = values / top
        if Q[0] > 0.02 or Q[-1] < 0.98:
            k = 0 if Q[0] > 0.02 else d_um.size - 1
            raise ParameterError(f"{pre}{where[k]}: Q3={plain(values[k])!r}: the table must cover "
                                 f"the distribution (first Q3 <= 2 %, last >= 98 % of {top:g})")
        Q = (Q - Q[0]) / (Q[-1] - Q[0])
    else:  # density q3: trapezoid rule, any normalisation
        incr = 0.5 * (values[1:] + values[:-1]) * np.diff(d_um)
        total = incr.sum()
        if not total > 0:
            raise ParameterError(f"{pre}q3 is zero everywhere")
        Q = np.concatenate(([0.0], np.cumsum(incr) / total))
    Q[-1] = 1.0
    return d_um * UM, Q


def psd_from_table(d_um, q3=None, Q3=None, label="table", _where=None) -> PSD:
    """PSD from a user's table of sizes and a density or cumulative mass distribution.

    Parameters
    ----------
    d_um : array_like, shape (n,)
        Strictly increasing positive diameters, micrometres.
    q3 : array_like, shape (n,), optional
        Mass density at ``d_um`` in any normalisation (e.g. %/um); integrated with the
        trapezoid rule to a cumulative Q3.  Give either ``q3`` or ``Q3``.
    Q3 : array_like, shape (n,), optional
        Cumulative mass fraction, non-decreasing, as a fraction in [0, 1] or in percent
        [0, 100] (detected from the maximum); it must start at <= 2 % and end at >= 98 %
        and is stretched linearly onto [0, 1].
    label : str
        Name carried by the PSD.

    Returns
    -------
    PSD
        Untruncated, ``Q3`` linear in ``d`` between the nodes (q3 constant in each
        interval).

    Raises
    ------
    ParameterError
        For empty, non-numeric, non-positive or non-increasing sizes, negative q3, or Q3
        decreasing / out of range; the message names the row and the bad value.
    """
    if (q3 is None) == (Q3 is None):
        raise ParameterError("psd_from_table: give exactly one of q3 (density) or Q3 "
                             "(cumulative)")
    kind, values = ("q3", q3) if q3 is not None else ("Q3", Q3)
    try:
        d_arr = np.asarray(d_um, dtype=float)
        v_arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{label}: non-numeric entry in the PSD table ({exc})") from None
    where = _where or [f"row {k + 1}" for k in range(d_arr.size)]
    d_m, Q = _validate_table(d_arr, v_arr, kind, where, label if _where else "")
    return PSD(PiecewiseLinearQ3(d_m, Q), label=label)


def read_psd_csv(path: str | Path) -> PSD:
    """Read a tabulated PSD (e.g. a laser-diffraction export) from a CSV file.

    The file has a header line with a column ``d_um`` (diameter, micrometres) and either
    a column ``q3`` (mass density, any normalisation) or ``Q3`` (cumulative mass, fraction
    or percent); other columns are ignored.  Lines starting with ``#`` and blank lines
    are skipped; the delimiter may be ``,``, ``;`` or a tab.

    Returns
    -------
    PSD
        As :func:`psd_from_table`, labelled with the file name.

    Raises
    ------
    ParameterError
        Unreadable file, missing columns, no data rows, or a bad value (non-numeric,
        non-positive size, non-increasing size, Q3 decreasing or outside [0, 1] /
        [0, 100]); the message names the file, the line (and data row) and the value.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path}: cannot read PSD file ({exc})") from None
    lines = [(n + 1, ln) for n, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ParameterError(f"{path}: no header line (file is empty or only comments)")
    header_no, header = lines[0]
    delim = max((",", ";", "\t"), key=header.count)
    names = [c.strip() for c in next(csv.reader([header], delimiter=delim))]
    if "d_um" not in names:
        raise ParameterError(f"{path}: line {header_no}: no column 'd_um' in header {names}")
    has_q, has_Q = "q3" in names, "Q3" in names
    if has_q == has_Q:
        why = "both" if has_q else "neither"
        raise ParameterError(f"{path}: line {header_no}: need exactly one of the columns "
                             f"'q3' (density) or 'Q3' (cumulative), found {why}")
    kind = "Q3" if has_Q else "q3"
    i_d, i_v = names.index("d_um"), names.index(kind)
    rows = lines[1:]
    if not rows:
        raise ParameterError(f"{path}: no data rows after the header (line {header_no})")
    d_vals, v_vals, where = [], [], []
    for k, (line_no, ln) in enumerate(rows):
        cells = next(csv.reader([ln], delimiter=delim))
        loc = f"line {line_no} (data row {k + 1})"
        for col, idx, store in (("d_um", i_d, d_vals), (kind, i_v, v_vals)):
            raw = cells[idx].strip() if idx < len(cells) else ""
            try:
                store.append(float(raw))
            except ValueError:
                raise ParameterError(f"{path}: {loc}: {col}={raw!r} is not a number") from None
        where.append(loc)
    kwargs = {kind: v_vals}
    return psd_from_table(d_vals, label=str(path), _where=where, **kwargs)
