"""`powderpack fit`: the Eq. 12 fit of the experiment or of a results table, as text or
JSON; bad arguments exit 2."""
from __future__ import annotations

import argparse
import json

import pytest

from analysis.post.fit import fit_experiment
from powderpack.commands import fit as fit_cmd
from tests.helpers.data import DATA, RESULTS_SMALL


def _fit_cli(argv):
    p = argparse.ArgumentParser(prog="powderpack")
    fit_cmd.add_parser(p.add_subparsers(dest="command"))
    args = p.parse_args(["fit"] + argv)
    return args.func(args)


def test_fit_command(capsys):
    assert _fit_cli(["--experiment", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    fe = fit_experiment()
    for key in ("phi_inf", "C", "alpha", "r", "phi_inf_err", "C_err", "alpha_err"):
        assert out[key] == pytest.approx(getattr(fe, key))
    assert _fit_cli([str(RESULTS_SMALL), "--model", "jkr+vdw", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n"] == 4 and out["weighted"] and out["phi_inf_err"] == 0.0
    assert _fit_cli([str(RESULTS_SMALL), "--model", "jkr", "--free-phi-inf"]) == 0
    assert "Phi_inf = " in capsys.readouterr().out
    for argv, msg in (([str(RESULTS_SMALL)], "--model"),
                      ([], "--experiment"),
                      (["--experiment", str(RESULTS_SMALL)], "not both"),
                      ([str(DATA / "no_such.csv"), "--model", "jkr"], "does not exist")):
        assert _fit_cli(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("powderpack fit: error:") and msg in err


def test_fit_command_names_a_step(tmp_path, capsys):
    """Set I at 0.66-0.68 above the finest sample (0.60): with Phi_inf = 0.64 fixed the fit
    runs to a step, and the text says the data lie above Phi_inf (mean 0.670 +- 0.003:
    seven points of std 0.0082 give a standard error of 0.0031), not that Eq. 12 is a
    constant."""
    from tests.helpers.data import results_table

    phi = {"a": 0.60, "c": 0.66, "d": 0.67, "e": 0.68, "f": 0.66, "g": 0.67, "h": 0.68,
           "i": 0.67}
    csv = tmp_path / "results.csv"
    results_table({"none": {s: [p] for s, p in phi.items()}}).to_csv(csv, index=False)
    assert _fit_cli([str(csv), "--model", "none"]) == 0
    out = capsys.readouterr().out
    assert "at or above the fixed Phi_inf = 0.64 (mean 0.6700 +- 0.003" in out
    assert "constant" not in out
