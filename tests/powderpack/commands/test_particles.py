"""`powderpack particles`: the particles (and parameters) that a run starts from, written for
YADE."""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from analysis.paths import REPO_ROOT
from powderpack import deposit
from tests.helpers.yade import POWDERPACK, SMALL, SMALL_CONFIG

import ppyade  # noqa: E402  (yade_scripts/ is on sys.path: tests/conftest.py)


@pytest.mark.lammps
def test_particles_are_those_of_the_lammps_run(small_particles, tmp_path):
    """`powderpack particles` writes, character for character, the particles.data that
    `powderpack run` starts from with the same options (a run to 10 us, one check
    interval of 735 steps, builds it), and params.json carries that run's dt, Y, fall
    time, box, N and e; ppyade reads back the sizes and positions of deposit.prepare."""
    run = tmp_path / "run"
    subprocess.run(POWDERPACK + ["run", *SMALL, "--model", "none", "--time-limit-s", "1e-5",
                                 "--out", str(run), "--no-progress"],
                   check=True, cwd=REPO_ROOT, capture_output=True, timeout=300)
    assert (small_particles / "particles.data").read_text() == (run / "particles.data").read_text()
    params = json.loads((small_particles / "params.json").read_text())
    lammps = json.loads((run / "result.json").read_text())
    for key in ("dt_s", "youngs_pa", "fall_time_s", "box_lx_m", "n_particles", "restitution"):
        assert params[key] == lammps[key], key
    data = ppyade.read_data_file(small_particles / "particles.data")
    s = deposit.prepare(deposit.RunConfig(model="none", **SMALL_CONFIG))
    np.testing.assert_array_equal(data["diameters"], s.diameters_m)
    np.testing.assert_array_equal(data["positions"], s.positions_m)
    assert data["lx"] == s.lx_m
