"""The LAMMPS instance (powderpack.engine): the run after a checkpoint rebuilds the neighbour
list (ChunkRunner)."""
from __future__ import annotations

import numpy as np
import pytest

from analysis.model import forces as F
from analysis.model.material import GLASS
from powderpack.engine import new_lammps
from powderpack.lammps_input import LawSettings, pair_style_command

pytestmark = pytest.mark.usefixtures("plugin")

_BOX_SIDE_M, _RADIUS_M = 20e-6, 1e-6


def _gap_across_the_boundary_m(x):
    """Surface gap (m, < 0: overlap) of spheres 1 and 2 through the periodic x boundary."""
    return (x[0, 0] + _BOX_SIDE_M - x[1, 0]) - 2 * _RADIUS_M


def _pair_across_the_boundary():
    """Two spheres (r = 1 um, model none) pressed together through the periodic x boundary,
    at rest, and a third sphere flying at -x towards the low-x ghost slab.  The skin
    (4 um) is wide enough that no rebuild happens while the flyer moves 1.5 um: it enters
    the slab since the last neighbour build, so write_restart's borders() makes it a ghost
    ahead of the pressed partner's image and shifts that image's ghost index."""
    side = _BOX_SIDE_M
    law = LawSettings(model="none")
    lmp = new_lammps()
    lmp.commands_string(f"""
units si
atom_style sphere
atom_modify map array sort 0 0
newton off
boundary p p f
region box block 0 {side!r} 0 {side!r} 0 {side!r}
create_box 1 box
create_atoms 1 single 0.5e-6 10e-6 10e-6 units box
create_atoms 1 single {side - 1.45e-6!r} 10e-6 10e-6 units box
create_atoms 1 single 7.2e-6 4e-6 15e-6 units box
set type 1 diameter {2 * _RADIUS_M!r}
set type 1 density 2500
{pair_style_command(GLASS, law)}
pair_coeff * *
neighbor 4e-6 bin
neigh_modify every 1 delay 0 check yes
comm_modify vel yes
fix integrate all nve/sphere
timestep 1e-12
velocity all set 0 0 0
set atom 3 vx -1.5e3
""")
    return lmp


@pytest.mark.lammps
def test_the_run_after_a_checkpoint_rebuilds_the_neighbour_list(tmp_path):
    """Newton's third law across a checkpoint: the pressed pair's forces are equal and
    opposite (to 1e-9 of their Hertz force, Eq. 2, about 0.1 mN) in the chunk right after
    write_restart, when the chunk runs through ChunkRunner (its setup rebuilds the list).
    The trap it avoids is real: the same sequence with ``run pre no`` reads the pair from
    atom 1's stale entry, which now names the flyer's image, and the overlapping pair
    feels no force at all (a_S0.02's log showed it: two bursts of sliding, each within
    one check after a checkpoint)."""
    from powderpack.engine import ChunkRunner

    def forces_after_checkpoint(fresh_setup: bool):
        lmp = _pair_across_the_boundary()
        try:
            runner = ChunkRunner(lmp)
            runner.run(1000)                    # the flyer moves 1.5 um: no rebuild
            if fresh_setup:
                runner.write_restart(tmp_path / "ck.restart")
                runner.run(1)
            else:
                lmp.command(f"write_restart {tmp_path / 'ck.restart'}")
                lmp.command("run 1 pre no post no")
            f = np.ctypeslib.as_array(lmp.gather_atoms("f", 1, 3)).reshape(-1, 3).copy()
            x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3).copy()
            return f, x
        finally:
            lmp.close()

    f, x = forces_after_checkpoint(fresh_setup=True)
    assert 5.5e-6 < x[2, 0] < 6.0e-6                      # the flyer is in the slab
    # atom 2 is pushed to -x by atom 1's image, with the Hertz force of Eq. 2 at their
    # overlap now (no damping: A_n = 0)
    gap_m = _gap_across_the_boundary_m(x)
    assert -5e-8 < gap_m < 0
    hertz_n = abs(float(F.normal_force(np.array([gap_m]), _RADIUS_M, _RADIUS_M, "none", GLASS)[0]))
    assert f[1, 0] < 0 and abs(f[1, 0]) == pytest.approx(hertz_n, rel=1e-9)
    np.testing.assert_allclose(f[0], -f[1], rtol=0, atol=1e-9 * hertz_n)
    # the trap: the pair still overlaps, but its entry in atom 1's list now names the
    # flyer's image, and the pair (an image pair, computed once, from the smaller tag's
    # side) is lost: no force on either sphere
    stale, x_stale = forces_after_checkpoint(fresh_setup=False)
    assert _gap_across_the_boundary_m(x_stale) < 0
    assert np.abs(stale[:2]).max() < 1e-6 * hertz_n
