"""The tangential history of a contact (fix powder/history) in an adhesive oblique impact
(``python -m powderpack.checks oblique``): the same with re-neighbouring, on two MPI ranks
and through a periodic boundary, and kept exactly by a restart."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.usefixtures("plugin")


def _oblique(tmp_path, name, *extra, nprocs=1):
    out = tmp_path / f"{name}.json"
    cmd = [sys.executable, "-m", "powderpack.checks", "oblique", "--out", str(out), *extra]
    if nprocs > 1:
        cmd = [os.path.join(sys.prefix, "bin", "mpiexec"), "-n", str(nprocs)] + cmd
    subprocess.run(cmd, check=True, cwd=tmp_path, timeout=300)
    return json.loads(out.read_text())


@pytest.mark.lammps
@pytest.mark.mpi
def test_history_independent_of_reneighbouring_and_ranks(tmp_path):
    """An adhesive oblique impact whose contact drifts through the rank boundary: the same
    trajectory (to 1e-12 relative) and the same tangential history with re-neighbouring
    every step, every 10 steps, and on 2 MPI ranks (atoms migrate while in contact). The
    springs' ledger agrees too (1e-9): a pair computed on both ranks counts half on each."""
    ref = _oblique(tmp_path, "every1")
    ten = _oblique(tmp_path, "every10", "--neigh-every", "10")
    mpi = _oblique(tmp_path, "mpi2", nprocs=2)
    assert mpi["nprocs"] == 2
    zeta = np.array(ref["zeta_series_m"])
    assert zeta.max() > 1e-12    # the contact does carry tangential displacement
    x1 = np.array(ref["x1_series_m"])
    crossing = np.argmax(x1 > 0)
    assert zeta[crossing] > 1e-13    # ... while atom 1 crosses x = 0
    assert ref["springs_j"][1] > 0 and ref["springs_j"][0] != 0
    for other in (ten, mpi):
        np.testing.assert_allclose(other["zeta_series_m"], zeta, rtol=1e-9, atol=1e-22)
        for key in ("x", "v", "omega"):
            np.testing.assert_allclose(other[key], ref[key], rtol=1e-12, atol=1e-18)
        np.testing.assert_allclose(other["springs_j"], ref["springs_j"], rtol=1e-9, atol=1e-30)


@pytest.mark.lammps
def test_history_across_a_periodic_boundary_computed_once(tmp_path):
    """The same impact next to the periodic boundary, so that for 4 us the contact is
    between an atom and the periodic image of the other.  ghost_pairs once (the pair
    computed by one side, reaction to the owned atom) gives the trajectory and history of
    ghost_pairs twice (both sides) to 1e-12, on 1 rank and with re-neighbouring every 10
    steps, and the velocities of the impact away from the boundary to 1e-7 (only the
    absolute positions, hence the round-off, differ: observed 4e-9)."""
    twice = _oblique(tmp_path, "twice", "--periodic", "--ghost-pairs", "twice")
    once = _oblique(tmp_path, "once", "--periodic")
    ten = _oblique(tmp_path, "once10", "--periodic", "--neigh-every", "10")
    centre = _oblique(tmp_path, "centre")
    zeta = np.array(twice["zeta_series_m"])
    x2 = np.array(twice["x2_series_m"])
    assert zeta.max() > 1e-12 and (x2 < 0).any() and (x2 > 0).any()    # wrapped, with history
    for other in (once, ten):
        np.testing.assert_allclose(other["zeta_series_m"], zeta, rtol=1e-9, atol=1e-22)
        for key in ("x", "v", "omega"):
            np.testing.assert_allclose(other[key], twice[key], rtol=1e-12, atol=1e-18)
        # computed from both sides (twice, half each) or once: the same ledger
        np.testing.assert_allclose(other["springs_j"], twice["springs_j"], rtol=1e-9, atol=1e-30)
    for key in ("v", "omega"):
        np.testing.assert_allclose(once[key], centre[key], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(once["zeta_series_m"], centre["zeta_series_m"], rtol=1e-7, atol=1e-20)


@pytest.mark.lammps
def test_history_survives_restart(tmp_path):
    """write_restart / read_restart keep the tangential displacement exactly, and the
    restarted run ends where the uninterrupted one does (1e-7: LAMMPS restarts the
    velocity-dependent damping forces from full-step velocities)."""
    ref = _oblique(tmp_path, "ref")
    rst = _oblique(tmp_path, "rst", "--restart-at", "12345")
    assert rst["zeta_sum_written_m"] > 1e-13
    assert rst["zeta_sum_read_m"] == rst["zeta_sum_written_m"]
    for key in ("x", "v", "omega"):
        np.testing.assert_allclose(rst[key], ref[key], rtol=1e-7, atol=1e-15)
