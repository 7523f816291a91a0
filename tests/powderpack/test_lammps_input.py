"""The LAMMPS input (powderpack.lammps_input): the pair_style line carries every parameter
unrounded, the neighbour list's size collections follow the size ratio, and the lid keeps a
particle in the column."""
from __future__ import annotations

import numpy as np
import pytest

from analysis.model import parameters as P
from analysis.model.material import GLASS
from powderpack.lammps_input import LawSettings, pair_style_command, size_collections


def test_pair_style_command_passes_every_value_unrounded():
    mat = GLASS.replace(youngs_pa=GLASS.youngs_pa / 3, d_min_m=GLASS.d_min_m * 2 ** -0.4)
    law = LawSettings(damping_time_s=1 / 3 * 1e-8, model="jkr", noncontact="hamaker",
                      adhesion="dmt", friction_normal="pulloff", vdw_contact="off")
    words = pair_style_command(mat, law).split()
    assert words[:2] == ["pair_style", "powder"]
    pairs = dict(zip(words[2::2], words[3::2]))
    assert list(pairs) == [p.name for p in P.PAIR_STYLE]
    records = {P.MATERIAL: mat, P.LAW: law}
    for p in P.PAIR_STYLE:
        value = getattr(records[p.owner], p.attribute)
        assert (pairs[p.name] == value) if p.is_switch else (float(pairs[p.name]) == value)


def test_collections_follow_the_size_ratio():
    """At most a factor 2 in diameter per collection: sample e (9-33 um) gets 2, a
    monodisperse bed gets 1 (plain binning), and the largest particle is inside."""
    d = np.array([9.18e-6, 20e-6, 33.45e-6])
    edges = size_collections(d)
    assert len(edges) == 2 and edges[-1] >= d.max() and edges[0] / d.min() <= 2.0 + 1e-12
    assert size_collections(np.full(5, 4e-6)) == pytest.approx([4e-6])


def _thrown_up(lid: bool):
    """One 10 um glass sphere thrown up at 0.2 m/s from z = 0.9 mm in a 1 mm tall box
    (it would rise 2.04 mm), with the deposition's floor, gravity and integrator, and the
    lid or not; returns [(z, vz)] every 100 steps of 1 us, until it is back below its
    start (before it reaches the floor, where this step would be far too long), and the
    atom counts."""
    from analysis.model.material import GLASS
    from powderpack.engine import new_lammps
    from powderpack.lammps_input import HEADER, LID, LawSettings, pair_style_command

    lmp = new_lammps()
    lmp.commands_string(HEADER + f"""
region box block 0 1e-4 0 1e-4 0 1e-3
create_box 1 box
create_atoms 1 single 5e-5 5e-5 9e-4
set atom 1 diameter 1e-5 density 2500
velocity all set 0 0 0.2
{pair_style_command(GLASS, LawSettings(model="none"))}
pair_coeff * *
comm_modify vel yes
fix floor all powder/floor zplane 0.0
{LID if lid else ""}
fix gravity all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
thermo_modify lost error
timestep 1e-6
""")
    track, counts = [], []
    for _ in range(12):    # 1.2 ms: up to the lid (0.51 ms), and back down past 0.9 mm
        lmp.command("run 100")
        counts.append(lmp.get_natoms())
        x, v = lmp.numpy.extract_atom("x"), lmp.numpy.extract_atom("v")
        track.append((float(x[0, 2]), float(v[0, 2])))
    lmp.close()
    return np.array(track), counts


@pytest.mark.lammps
def test_the_lid_keeps_a_particle_thrown_out_of_the_column():
    """Without the lid a particle thrown above the box top is lost and the run dies
    ("Lost atoms").  With it the particle stays in the box,
    below the lid, and comes back down with its energy v^2/2 + g z (per unit mass): exact
    to 1e-9 in free flight (velocity Verlet is exact under constant gravity), and changed
    by at most g dt |v| (2e-6 J/kg here, 7e-5 relative; 1e-8 at a deposition's ns step)
    by the reflection, which flips the half-step velocity."""
    with pytest.raises(Exception, match="Lost atoms"):
        _thrown_up(lid=False)
    track, counts = _thrown_up(lid=True)
    assert set(counts) == {1}
    z, vz = track[:, 0], track[:, 1]
    assert z.max() <= 1e-3 and np.any(vz < 0) and z[-1] < 9e-4
    energy = 0.5 * vz ** 2 + 9.81 * z    # the sphere moves along z only
    e0, up = 0.5 * 0.2 ** 2 + 9.81 * 9e-4, vz > 0
    assert energy[up] == pytest.approx(e0, rel=1e-9)
    assert np.all(np.abs(energy[~up] - e0) <= 9.81 * 1e-6 * 0.2)
