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
