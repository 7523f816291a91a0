"""The law's parameter table (analysis/model/parameters.py) and what is derived from it:
the records' attributes and defaults, the symbols and units of the material tables, the
messages of refused values."""
from __future__ import annotations

import csv
import dataclasses

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.model import parameters as P
from analysis.model.material import GLASS, Material
from analysis.paths import DATA_DIR
from powderpack.lammps_input import LawSettings


def test_records_hold_the_table():
    """Material and LawSettings have the table's attributes, in its order, with its defaults."""
    for record, owner in ((Material, P.MATERIAL), (LawSettings, P.LAW)):
        fields = dataclasses.fields(record)
        assert [f.name for f in fields] == [p.attribute for p in P.of(owner)]
        assert [f.default for f in fields] == [p.default for p in P.of(owner)]
    assert {p.owner for p in P.PAIR_STYLE} == {P.MATERIAL, P.LAW}


def test_material_tables_use_the_table_symbols_and_units():
    for path in [DATA_DIR / "glass.csv", *sorted((DATA_DIR / "materials").glob("*.csv"))]:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
        units = {row["symbol"]: row["unit"] for row in rows}
        # the rolling resistance's parameters are optional (their defaults when left out)
        assert units == {p.symbol: p.unit for p in P.of(P.MATERIAL)
                         if not p.optional or p.symbol in units}, path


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


def test_every_pair_style_parameter_sits_beside_an_aspect():
    """The NumPy side is laid out as laws/ is, one module per aspect, each naming the rows
    of the parameter table it reads (PARAMETERS): together they hold every pair-style
    parameter, and each name is a row of the table; every aspect module has a header of
    the same name under laws/ (adhesion_jkr.h, rolling_sds.h, ...), friction_cap's being
    powder_law.h's friction_cap_force."""
    import importlib

    from analysis.model import forces
    from analysis.paths import REPO_ROOT

    claimed = set(forces.PARAMETERS) | set(importlib.import_module("analysis.model.contact_pair").PARAMETERS)
    for name in forces.ASPECTS:
        module = importlib.import_module(f"analysis.model.{name}")
        assert set(module.PARAMETERS) <= set(P.PARAMETERS), name
        claimed |= set(module.PARAMETERS)
        if name != "friction_cap":
            assert (REPO_ROOT / "laws" / f"{name}.h").is_file(), name
    assert {p.name for p in P.PAIR_STYLE} <= claimed
