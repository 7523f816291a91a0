"""`powderpack remeasure`: a run's final dump measured again, the run's first measurement
kept."""
from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.sample.packing import phi_of_dump
from tests.helpers.beds import bed_with_visitors, write_dump


def test_remeasure_keeps_the_first_measurement(tmp_path, capsys):
    from powderpack.commands import remeasure

    pos, rad, L, hollow = bed_with_visitors()
    results = tmp_path / "results"
    rows = []
    for name in ("b_row", "a_row"):     # table order, not alphabetical
        d = results / name
        d.mkdir(parents=True)
        write_dump(d / "final.dump", pos, rad, 5, [(0.0, L), (0.0, L), (0.0, 1e-3)])
        every = phi_of_dump(d / "final.dump", exclude_airborne=False)
        res = {"sample": "x", "phi_mean": every["eq11"]["phi_mean"], "phi_std": 0.0,
               "phi_exact_mean": every["exact"]["phi_mean"], "phi_exact_std": 0.0,
               "z_max_m": every["eq11"]["z_max_m"], "code_version": "old"}
        (d / "result.json").write_text(json.dumps(res))
        rows.append(dict(res, name=name))
    from analysis.atomic_write import write_csv_atomic
    write_csv_atomic(results / "results.csv", rows)
    ap = argparse.ArgumentParser(prog="powderpack")
    remeasure.add_parser(ap.add_subparsers(dest="command"))
    for _ in range(2):    # a second remeasure must not overwrite the run's own value
        args = ap.parse_args(["remeasure", str(results)])
        assert args.func(args) == 0
    out = json.loads((results / "a_row" / "result.json").read_text())
    assert out["measured_before"]["z_max_m"] == pytest.approx(11e-5)
    assert out["measured_before"]["code_version"] == "old"
    assert out["z_max_m"] == pytest.approx(hollow + 1e-5) and out["n_airborne"] == 1
    import pandas as pd
    table = pd.read_csv(results / "results.csv")
    assert table["name"].tolist() == ["b_row", "a_row"]
    assert np.allclose(table["z_max_m"], hollow + 1e-5)
    args = ap.parse_args(["remeasure", str(tmp_path / "missing")])
    assert args.func(args) == 2 and "no such folder" in capsys.readouterr().err


def _table(tmp_path, name):
    """A batch table of one row: a bed of 50 um spheres, set III, released from rest."""
    table = tmp_path / "table.csv"
    table.write_text("name,diameter-um,model,preset,seed,box-factor,bed-depth-factor\n"
                     f"{name},50,jkr+vdw,quick,1,3,3\n")
    return table


def test_table_fills_in_the_adhesion_number_of_an_older_record(tmp_path, capsys):
    """A record without the adhesion number gets it from its row's set-up. Against the
    closed form Ad = w / (2 rho_p U^2 R): from rest U = sqrt(2 g H) (H the record's column
    height), w for jkr+vdw 2 gamma of JKR plus the Hamaker work A_H / (12 pi D_min^2) of
    the glass table (gamma 0.05 J/m^2, A_H 1e-19 J, D_min 1.65e-10 m: 0.0974 J/m^2, the
    2 gamma of Eq. 10 to its rounding), rho_p = 2500 kg/m^3, R = 25 um.
    A record the row does not set up (one particle more) is refused by name, exit 2."""
    from powderpack.batch.plan import row_config
    from powderpack.commands import remeasure
    from powderpack.deposit import prepare

    results = tmp_path / "results"
    table = _table(tmp_path, "d50_u0")
    run = results / "d50_u0"
    run.mkdir(parents=True)
    s = prepare(row_config({"name": "d50_u0", "diameter-um": "50", "model": "jkr+vdw",
                            "preset": "quick", "seed": "1", "box-factor": "3",
                            "bed-depth-factor": "3"}), log=lambda *a: None)
    record = {"name": "d50_u0", "n_particles": len(s.diameters_m), "fill_height_m": s.fill_height_m}
    (run / "result.json").write_text(json.dumps(record))
    keys = remeasure.fill_adhesion_numbers(run, remeasure.read_rows(table)["d50_u0"], "test")
    u = np.sqrt(2 * 9.81 * s.fill_height_m)
    assert keys["impact_speed_m_s"] == pytest.approx(u, rel=1e-9)
    w = 2 * 0.05 + 1e-19 / (12 * np.pi * 1.65e-10 ** 2)
    assert keys["adhesion_number_material"] == pytest.approx(w / (2 * 2500 * u ** 2 * 25e-6), rel=1e-9)
    saved = json.loads((run / "result.json").read_text())
    assert saved["adhesion_number_material"] == keys["adhesion_number_material"]
    assert saved["remeasured_by"].startswith("test ")
    assert remeasure.fill_adhesion_numbers(run, remeasure.read_rows(table)["d50_u0"], "test") is None

    (run / "result.json").write_text(json.dumps(dict(record, n_particles=record["n_particles"] + 1)))
    with pytest.raises(ParameterError, match="row d50_u0 of the table sets up"):
        remeasure.fill_adhesion_numbers(run, remeasure.read_rows(table)["d50_u0"], "test")
