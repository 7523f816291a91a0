"""The law's parameter table (analysis/model/parameters.py) against the C++ one
(laws/powder_parameters.h, through the C ABI) and against what is derived from it."""
from __future__ import annotations

import argparse
import csv
import ctypes
import dataclasses
import json
import math

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.model import parameters as P
from analysis.model.material import GLASS, Material
from analysis.paths import DATA_DIR
from powderpack.lammps_input import LawSettings, pair_style_command


@pytest.fixture(scope="module")
def capi():
    from powderpack.engine import LAW_CAPI_PATH, ensure_plugin

    ensure_plugin()
    lib = ctypes.CDLL(str(LAW_CAPI_PATH))
    lib.pp_parameter_table.restype = ctypes.c_char_p
    lib.pp_invalid_parameter.argtypes = [np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")]
    lib.pp_invalid_parameter.restype = ctypes.c_char_p
    return lib


def _python_row(p: P.Parameter) -> dict:
    """A Python table entry in the form of the C ABI's pp_parameter_table."""
    row = {"keyword": p.name, "default": p.default}
    if p.is_switch:
        return {**row, "choices": list(p.choices)}
    r = p.range
    return {**row, "low": r.low, "low_inclusive": r.low_inclusive,
            "high": r.high if math.isfinite(r.high) else None, "above": r.above}


@pytest.mark.lammps
def test_cpp_table_equals_python_table(capi):
    """Keywords in the C ABI's order, defaults to the bit, choices in enum order, ranges."""
    cpp = json.loads(capi.pp_parameter_table().decode())
    assert cpp == [_python_row(p) for p in P.PAIR_STYLE]


def _outside(p: P.Parameter, record) -> float:
    """A value just outside the range of number ``p``."""
    if p.range.above:
        return getattr(record, P.PARAMETERS[p.range.above].attribute)
    if math.isfinite(p.range.high):
        return p.range.high
    return np.nextafter(p.range.low, -np.inf) if p.range.low_inclusive else p.range.low


@pytest.mark.lammps
@pytest.mark.parametrize("name", [p.name for p in P.PAIR_STYLE if not p.is_switch])
def test_cpp_and_python_reject_the_same_values(capi, name):
    """A value just outside a range: the C++ law names the keyword, Python the attribute;
    infinity is refused by both."""
    p = P.PARAMETERS[name]
    law = LawSettings()
    records = {P.MATERIAL: GLASS, P.LAW: law}
    assert capi.pp_invalid_parameter(np.array(P.abi_vector(GLASS, law))) is None
    for bad in (_outside(p, records[p.owner]), math.inf):
        vector = np.array(P.abi_vector(GLASS, law))
        vector[P.PAIR_STYLE.index(p)] = bad
        assert capi.pp_invalid_parameter(vector).decode() == name
        with pytest.raises(ParameterError, match=rf"parameter {p.attribute}="):
            dataclasses.replace(records[p.owner], **{p.attribute: float(bad)})


def test_records_hold_the_table():
    """Material and LawSettings have the table's attributes, in its order, with its defaults."""
    for record, owner in ((Material, P.MATERIAL), (LawSettings, P.LAW)):
        fields = dataclasses.fields(record)
        assert [f.name for f in fields] == [p.attribute for p in P.of(owner)]
        assert [f.default for f in fields] == [p.default for p in P.of(owner)]
    assert {p.owner for p in P.PAIR_STYLE} == {P.MATERIAL, P.LAW}


def test_pair_style_command_passes_every_value_unrounded():
    mat = GLASS.replace(youngs_pa=GLASS.youngs_pa / 3, d_min_m=GLASS.d_min_m * 2 ** -0.4)
    law = LawSettings(damping_time_s=1 / 3 * 1e-8, model="jkr", vdw_contact="off")
    words = pair_style_command(mat, law).split()
    assert words[:2] == ["pair_style", "powder"]
    pairs = dict(zip(words[2::2], words[3::2]))
    assert list(pairs) == [p.name for p in P.PAIR_STYLE]
    records = {P.MATERIAL: mat, P.LAW: law}
    for p in P.PAIR_STYLE:
        value = getattr(records[p.owner], p.attribute)
        assert (pairs[p.name] == value) if p.is_switch else (float(pairs[p.name]) == value)


def test_material_tables_use_the_table_symbols_and_units():
    for path in [DATA_DIR / "glass.csv", *sorted((DATA_DIR / "materials").glob("*.csv"))]:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
        units = {row["symbol"]: row["unit"] for row in rows}
        assert units == {p.symbol: p.unit for p in P.of(P.MATERIAL)}, path


def test_messages_name_the_parameter_and_print_numbers_plainly():
    with pytest.raises(ParameterError, match=r"^parameter poisson=0\.5 must lie in \(0, 0\.5\)$"):
        GLASS.replace(poisson=np.float64(0.5))
    with pytest.raises(ParameterError, match=r"^parameter d_max_m=1e-06 must exceed d_min_m=2e-06$"):
        GLASS.replace(d_min_m=2e-6)
    with pytest.raises(ParameterError, match=r"^parameter damping_time_s=-1\.0 must be >= 0$"):
        LawSettings(damping_time_s=np.float64(-1))
    with pytest.raises(ParameterError, match=r"^parameter model='dmt' is unknown \(choose from "
                                             r"none, jkr, jkr\+vdw\)$"):
        LawSettings(model="dmt")


def _options(parser: argparse.ArgumentParser) -> dict:
    return {a.dest: a for a in parser._actions}


def test_cli_and_batch_switches_come_from_the_table():
    from powderpack.commands import law_options
    from powderpack.commands import batch, run

    law, deposition = argparse.ArgumentParser(), argparse.ArgumentParser()
    law_options.add_law_options(law)
    run.add_run_options(deposition)
    for parser in (law, deposition):
        options = _options(parser)
        for p in P.SWITCHES:
            assert options[p.attribute].choices == p.choices
            assert options[p.attribute].default == p.default
            assert options[p.attribute].help == p.doc
    for p in P.SWITCHES:
        assert batch.column_choices()[p.option] == p.choices
        assert run.RUN_OPTIONS[p.option] == (str, p.doc)


def test_run_config_defaults_are_the_table_defaults():
    """powderpack.deposit.RunConfig names the switches again; its defaults are the table's."""
    from powderpack.deposit import RunConfig

    for p in P.SWITCHES:
        assert getattr(RunConfig, p.attribute) == p.default


def test_samples_and_presets_have_one_source():
    from analysis.sample.psd import load_samples
    from powderpack.commands import batch, run
    from powderpack.deposit import PRESETS

    parser = argparse.ArgumentParser()
    run.add_run_options(parser)
    options = _options(parser)
    assert options["sample"].choices == tuple(load_samples().index)
    assert options["preset"].choices == tuple(PRESETS)
    assert batch.column_choices()["sample"] == tuple(load_samples().index)
    assert batch.column_choices()["preset"] == tuple(PRESETS)
