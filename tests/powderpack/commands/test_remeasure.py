"""`powderpack remeasure`: a run's final dump measured again, the run's first measurement
kept."""
from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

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
