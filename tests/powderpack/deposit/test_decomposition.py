"""The MPI domain decomposition of a deposition (powderpack.lammps_input.HEADER)."""
from __future__ import annotations

import re
import subprocess
import sys

import pytest

from powderpack.batch.plan import mpi_launcher

pytestmark = pytest.mark.usefixtures("plugin")


@pytest.mark.lammps
@pytest.mark.mpi
def test_two_ranks_cut_the_column_across_x_not_z(tmp_path):
    """A deposition column is several times taller than wide and its bed ends at the
    bottom: two ranks must cut it across x (grid 2 by 1 by 1), so each holds half the bed,
    not z, where the lower rank would hold all of it.  The check: LAMMPS's own grid line
    in the log of a short run on two ranks (0.05 fall times of a 3.5 <d> box), and that
    the column is indeed taller than wide (the case where LAMMPS alone would cut z)."""
    out = tmp_path / "r"
    cmd = [*mpi_launcher(2), sys.executable, "-m", "powderpack.cli", "run", "--no-progress",
           "--sample", "i", "--model", "jkr+vdw", "--preset", "quick", "--box-factor", "3.5", "--bed-depth-factor", "5",
           "--stiffness-scale", "1e-4", "--time-limit-falls", "0.05", "--out", str(out)]
    subprocess.run(cmd, check=True, cwd=tmp_path, timeout=300, capture_output=True)
    log = (out / "log.lammps").read_text()
    assert "2 by 1 by 1 MPI processor grid" in log
    box = re.search(r"orthogonal box = \(0 0 0\) to \((\S+) (\S+) (\S+)\)", log)
    width_m, height_m = float(box.group(1)), float(box.group(3))
    assert height_m > 2 * width_m
