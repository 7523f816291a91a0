"""`powderpack psd`: the reconstruction of a sample or of a file, and its errors."""
from __future__ import annotations

import json

import numpy as np
import pytest

from tests.helpers.beds import write_psd_csv
from tests.helpers.cli import make_parser, run_cli


def test_psd_command_json(capsys):
    assert run_cli(["psd", "--sample", "i", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("d1_um", "d50_um", "d99_um", "mean_d_um", "published_d1_um",
                "published_mean_d_um", "d_cut_um", "lost_mass_fraction"):
        assert key in out
    assert out["mean_d_um"] == pytest.approx(52.04, rel=1e-6)
    assert out["d_cut_um"] == pytest.approx(25.27)
    assert run_cli(["psd", "--sample", "a"]) == 0
    assert "lost mass fraction" in capsys.readouterr().out


def test_psd_command_errors(capsys, tmp_path):
    assert run_cli(["psd", "--sample", "z"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("powderpack psd: error:") and "unknown sample 'z'" in err
    assert run_cli(["psd", "--file", str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("d_um,Q3\n1,0\n-2,0.5\n3,1\n")
    assert run_cli(["psd", "--file", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.csv" in err and "line 3" in err and "-2" in err
    assert run_cli(["psd", "--sample", "a", "--truncate-um", "-1"]) == 2
    with pytest.raises(SystemExit):  # --sample and --file are mutually exclusive
        make_parser().parse_args(["psd", "--sample", "a", "--file", "x.csv"])


def test_psd_command_file(capsys, tmp_path):
    f = tmp_path / "table.csv"
    write_psd_csv(f, np.linspace(10, 20, 11), np.linspace(0, 100, 11))
    assert run_cli(["psd", "--file", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["published_d50_um"] is None
    assert out["d50_um"] == pytest.approx(15.0) and out["d_cut_um"] == pytest.approx(10.1)
    assert out["lost_mass_fraction"] == pytest.approx(0.01)
