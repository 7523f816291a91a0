"""`powderpack forces`: the normal-force tables of both engines."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.usefixtures("plugin")


@pytest.mark.lammps
def test_cli_forces_numpy_and_lammps_tables_agree(tmp_path):
    """`powderpack forces` writes h_m,fn_N with >= 400 rows; both engines agree (1e-9)."""
    tables = {}
    for engine in ("numpy", "lammps"):
        out = tmp_path / f"{engine}.csv"
        subprocess.run([sys.executable, "-m", "powderpack.cli", "forces", "--model", "jkr+vdw",
                        "--d1", "2", "--d2", "10", "--engine", engine, "--csv", str(out)],
                       check=True, timeout=120)
        assert out.read_text().splitlines()[0] == "h_m,fn_N"
        tables[engine] = np.loadtxt(out, delimiter=",", skiprows=1)
    assert len(tables["numpy"]) >= 400
    np.testing.assert_array_equal(tables["numpy"][:, 0], tables["lammps"][:, 0])
    np.testing.assert_allclose(tables["lammps"][:, 1], tables["numpy"][:, 1], rtol=1e-9)
    # refuses to overwrite
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "forces", "--d1", "2", "--d2", "10",
                          "--csv", str(tmp_path / "numpy.csv")], capture_output=True, text=True)
    assert res.returncode == 2 and "exists" in res.stderr


@pytest.mark.lammps
@pytest.mark.parametrize("aspects", [("--adhesion", "jkr"), ("--adhesion", "dmt", "--noncontact", "hamaker")])
def test_cli_forces_aspect_switches_both_engines_agree(tmp_path, aspects):
    """The aspect switches reach both engines: classic JKR (loading branch) and DMT with the
    Hamaker force, the two tables equal to 1e-9, and different from the model alias's."""
    tables = {}
    for engine in ("numpy", "lammps", "alias"):
        out = tmp_path / f"{engine}.csv"
        extra = list(aspects) if engine != "alias" else []
        subprocess.run([sys.executable, "-m", "powderpack.cli", "forces", "--model", "none", *extra,
                        "--d1", "2", "--d2", "10", "--engine", "numpy" if engine == "alias" else engine,
                        "--csv", str(out)], check=True, timeout=120)
        tables[engine] = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(tables["lammps"][:, 1], tables["numpy"][:, 1], rtol=1e-9, atol=1e-18)
    assert np.any(tables["numpy"][:, 1] != tables["alias"][:, 1])


def test_cli_forces_refuses_an_unknown_aspect_and_a_senseless_combination(tmp_path):
    """An unknown adhesion and vdw_contact without a Hamaker force: exit 2, naming them."""
    base = [sys.executable, "-m", "powderpack.cli", "forces", "--d1", "2", "--d2", "10",
            "--csv", str(tmp_path / "f.csv")]
    res = subprocess.run(base + ["--adhesion", "jkr-classic"], capture_output=True, text=True)
    assert res.returncode == 2 and "adhesion" in res.stderr
    res = subprocess.run(base + ["--model", "jkr", "--vdw-contact", "off"], capture_output=True, text=True)
    assert res.returncode == 2 and "vdw_contact" in res.stderr, res.stderr
