"""The parameter table of a batch: its rows as {run option: value}, validated, and the
default name of a row's folder."""
from __future__ import annotations

import csv
import functools
import io
import math
import re
from pathlib import Path

from analysis.errors import ParameterError
from analysis.model.drag import AIR_DRAG_LAWS
from analysis.model.material import ADHESION_SCALING
from analysis.model.parameters import SWITCHES
from analysis.model.variants import VARIANTS
from analysis.sample.psd import PSD_SHAPES
from analysis.table_file import table_lines
from powderpack.commands.run import RUN_OPTIONS, preset_names, sample_names


# a row's folder name: letters, digits and _ . + -, not starting with a dot (so no '..',
# no '/', nothing LAMMPS or a shell reads as syntax), and none of the batch's own files
ROW_NAME = re.compile(r"[A-Za-z0-9_+-][A-Za-z0-9_.+-]*")
SIZE_SOURCES = ("sample", "psd-file", "diameter-um")    # a row's sizes: exactly one of these
BATCH_FILES = ("results.csv", "failed.csv", "failed.previous.csv", ".powderpack", ".powderpack.lock")


def check_row_name(name: str, where: str) -> str:
    """``name`` if it is a safe folder name (ROW_NAME, not a batch file); else ParameterError."""
    if not ROW_NAME.fullmatch(name) or name in BATCH_FILES:
        raise ParameterError(f"{where}: run name {name!r} is not a folder name of letters, digits "
                             f"and _ . + - (not starting with '.', not one of {', '.join(BATCH_FILES)}); "
                             f"give the row a name column")
    return name


@functools.lru_cache(maxsize=None)
def column_choices() -> dict[str, tuple[str, ...]]:
    """The allowed values of each column that takes a name."""
    return {**{switch.option: switch.choices for switch in SWITCHES},
            "preset": preset_names(), "adhesion-scaling": ADHESION_SCALING,
            "variant": tuple(VARIANTS),
            "sample": sample_names(), "psd-shape": tuple(PSD_SHAPES), "air-drag": AIR_DRAG_LAWS}


def read_table(path: Path, overrides: list[str] = ()) -> list[dict]:
    """Rows of a parameter table as {option: value}, validated; ParameterError names the
    file, row (1 = first data row) and column of anything unknown or ill-typed.
    ``overrides``: COLUMN=VALUE items that every row takes instead of the table's value."""
    path = Path(path)
    lines = _check_shape(path, table_lines(path, "parameter table"))
    lines = _apply_overrides(lines, overrides)
    reader = csv.DictReader(lines)
    if reader.fieldnames is None:
        raise ParameterError(f"{path}: empty table")
    columns = {}
    for col in reader.fieldnames:
        key = col.strip().replace("_", "-")
        if key != "name" and key not in RUN_OPTIONS:
            raise ParameterError(f"{path}: unknown column {col!r} (known: name, {', '.join(RUN_OPTIONS)})")
        twin = next((c for c, k in columns.items() if k == key), None)
        if twin is not None:
            raise ParameterError(f"{path}: columns {twin!r} and {col!r} are one option ({key})")
        columns[col] = key
    rows, names = [], set()
    for k, raw in enumerate(reader, start=1):
        row = {}
        for col, key in columns.items():
            text = (raw.get(col) or "").strip()
            if text == "":
                continue
            if key == "name":
                row["name"] = text
                continue
            typ = RUN_OPTIONS[key][0]
            value = parse_value(text, typ, f"{path}: row {k}, column {col!r}")
            if typ is float and not (math.isfinite(value) and value > 0):
                raise ParameterError(f"{path}: row {k}, column {col!r}: {text!r} must be a positive number")
            choices = column_choices().get(key)
            if choices and value not in choices:
                raise ParameterError(f"{path}: row {k}, column {col!r}: unknown value {text!r} "
                                     f"(choose from {', '.join(choices)})")
            row[key] = value
        if not any(source in row for source in SIZE_SOURCES):
            raise ParameterError(f"{path}: row {k} names no {', '.join(SIZE_SOURCES)}")
        row.setdefault("name", default_name(row))
        check_row_name(row["name"], f"{path}: row {k}")
        if row["name"].casefold() in names:    # one folder on a case-blind file system
            raise ParameterError(f"{path}: row {k}: duplicate run name {row['name']!r}")
        names.add(row["name"].casefold())
        rows.append(row)
    if not rows:
        raise ParameterError(f"{path}: no rows")
    return rows


def _check_shape(path: Path, lines: list[str]) -> list[str]:
    """``lines`` if every row has as many fields as the header (a field too many or too
    few would shift or drop values); else ParameterError naming the row."""
    rows = list(csv.reader(lines))
    for k, fields in enumerate(rows[1:], start=1):
        if len(fields) != len(rows[0]):
            raise ParameterError(f"{path}: row {k} has {len(fields)} fields, the header {len(rows[0])}")
    return lines


DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")    # no '3_5', no '0x10'
EXACT_INT = 2 ** 53    # the largest integer below which every float is exact


def parse_value(text: str, typ: type, where: str):
    """``text`` as ``typ`` (str, int or float): numbers in decimal notation only, integers
    exactly (digits as they stand; a float notation must be a whole number below 2^53)."""
    if typ is str:
        return text
    if typ is int and re.fullmatch(r"[+-]?\d+", text):
        return int(text)
    if not DECIMAL.fullmatch(text) and text.lower().lstrip("+-") not in ("inf", "infinity", "nan"):
        raise ParameterError(f"{where}: {text!r} is not a {typ.__name__}")
    value = float(text)
    if typ is int and not (value.is_integer() and abs(value) < EXACT_INT):
        raise ParameterError(f"{where}: {text!r} is not a whole number below 2^53")
    return typ(value)


def _apply_overrides(lines: list[str], overrides) -> list[str]:
    """The table's CSV lines with each COLUMN=VALUE of ``overrides`` set in every row."""
    if not overrides or not lines:
        return lines
    rows = list(csv.reader(lines))
    header = rows[0]
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"--set {item!r}: give COLUMN=VALUE")
        key = key.strip()
        col = next((k for k, h in enumerate(header) if h.strip().replace("_", "-") == key.replace("_", "-")),
                   None)
        if col is None:
            header.append(key)
            col = len(header) - 1
        for row in rows[1:]:
            row.extend([""] * (len(header) - len(row)))
            row[col] = value.strip()
    out = []
    for row in rows:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(row)
        out.append(buf.getvalue())
    return out


def default_name(row: dict) -> str:
    from powderpack.deposit import RunConfig

    if "diameter-um" in row:
        src = f"d{row['diameter-um']:g}um"
    else:
        src = row.get("sample") or Path(row.get("psd-file", "psd")).stem
    parts = [src, row.get("model", RunConfig.model).replace("+", ""),
             row.get("preset", RunConfig.preset), f"s{row.get('seed', RunConfig.seed)}"]
    for key in ("stiffness-scale", "box-factor", "bed-depth-factor"):
        if key in row:
            parts.append(f"{key.split('-')[0]}{row[key]:g}")
    if "release-velocity" in row:
        parts.append(f"u{row['release-velocity']}")
    if row.get("air-drag", "off") != "off":
        parts.append(row["air-drag"])
    if row.get("psd-shape", "exact") != "exact":
        parts.append(row["psd-shape"])
    return "_".join(parts)


