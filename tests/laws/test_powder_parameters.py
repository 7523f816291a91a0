"""The law's C++ parameter table (laws/powder_parameters.h, through the C ABI) against the
Python one (analysis/model/parameters.py)."""
from __future__ import annotations

import ctypes
import dataclasses
import json
import math

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.model import parameters as P
from analysis.model.material import GLASS
from powderpack.lammps_input import LawSettings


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
