"""fix powder/drag in the deposition's own LAMMPS input (powderpack.deposit.instance): a
falling sphere reaches the terminal speed of Stokes's law, buoyancy included, and of
Schiller-Naumann (an independent root-find); a sphere at rest on the floor feels no drag;
an unknown law or a bad air table is refused before anything runs."""
from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from scipy.optimize import brentq

from powderpack import deposit
from powderpack.deposit import instance, setup
from tests.helpers.deposition import small_config

MU, RHO_A, RHO, G = 1.81e-5, 1.20, 2500.0, 9.81


def _one_sphere(tmp_path, law, d_m, z_m=None, **over):
    """The deposition's LAMMPS instance holding one sphere of diameter d_m at the column
    top (or at height z_m), time step dt = tau / 1000 (tau = rho d^2 / (18 mu))."""
    s = deposit.prepare(small_config(capture_check=False, air_drag=law, phi0=0.02, **over))
    tau = RHO * d_m ** 2 / (18 * MU)
    z = s.fill_height_m - d_m if z_m is None else z_m
    one = dataclasses.replace(s, diameters_m=np.array([d_m]), dt_s=tau / 1000,
                              positions_m=np.array([[s.lx_m / 2, s.lx_m / 2, z]]))
    setup.write_data_file(tmp_path / "particles.data", one)
    return instance.open_instance(one, tmp_path, resume=False, steps=0), one


def _stokes_terminal(d_m):
    return (RHO - RHO_A) * G * d_m ** 2 / (18 * MU)


@pytest.mark.lammps
@pytest.mark.parametrize("law", ["stokes", "schiller-naumann"])
def test_falling_sphere_reaches_its_terminal_speed(tmp_path, plugin, law):
    """A 20 um sphere falls from rest for 40 tau: v_z = -v_t to 1e-6, v_t from the force
    balance 3 pi mu d f(Re) v = (rho_p - rho_a) g pi d^3 / 6 (buoyancy is in the gravity):
    Stokes 0.0301 m/s; Schiller-Naumann 1.6 % slower, by brentq."""
    d = 20e-6
    lmp, one = _one_sphere(tmp_path, law, d)
    lmp.command("run 40000")
    v = instance.gather(lmp, "v", 3)[0].copy()
    z = float(instance.gather(lmp, "x", 3)[0, 2])
    lmp.close()
    assert z > d / 2    # still falling
    stokes = _stokes_terminal(d)
    if law == "stokes":
        expected = stokes
    else:
        weight = (RHO - RHO_A) * G * math.pi / 6 * d ** 3
        expected = brentq(lambda u: 3 * math.pi * MU * d * (1 + 0.15 * (RHO_A * u * d / MU) ** 0.687) * u
                          - weight, 1e-6, stokes, xtol=1e-16, rtol=1e-14)
        assert 0.01 < 1 - expected / stokes < 0.03
    assert -v[2] == pytest.approx(expected, rel=1e-6)
    assert v[0] == v[1] == 0.0


@pytest.mark.lammps
def test_sphere_at_rest_on_the_floor_feels_no_drag(tmp_path, plugin):
    """The drag fix's total |F| is 0 for a sphere at rest touching the floor, and
    3 pi mu d |v| for it sliding at 0.1 m/s (Stokes)."""
    d = 20e-6
    lmp, _ = _one_sphere(tmp_path, "stokes", d, z_m=d / 2)
    lmp.command("run 0")
    assert lmp.extract_fix("drag", 0, 0) == 0.0
    lmp.command("velocity all set 0.1 0 0 units box")
    lmp.command("run 0")
    assert lmp.extract_fix("drag", 0, 0) == pytest.approx(3 * math.pi * MU * d * 0.1, rel=1e-14)
    lmp.close()


@pytest.mark.parametrize("argv,pattern", [
    (["--air-drag", "newton"], r"--air-drag: invalid choice: 'newton'"),
    (["--air-drag", "stokes", "--air-file", "missing_air.csv"], r"air table missing_air\.csv: cannot read"),
    (["--air-file", "data/air.csv"], r"air_file='data/air.csv' is read only with an air drag"),
])
def test_bad_drag_refused(tmp_path, monkeypatch, capsys, argv, pattern):
    """Exit 2, a line naming the value, nothing written."""
    from powderpack.cli import main

    monkeypatch.chdir(tmp_path)
    try:
        status = main(["run", "--sample", "i", "--out", "run", *argv])
    except SystemExit as exc:    # argparse's own errors
        status = exc.code
    assert status == 2
    assert re.search(pattern, capsys.readouterr().err.strip().splitlines()[-1])
    assert not (tmp_path / "run").exists()
