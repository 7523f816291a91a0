"""The speed settings of a deposition (newton off, size collections for the neighbour
list and the ghosts, periodic-image pairs computed once) change nothing physical: on a
contact-rich bed of two sizes they find the same pairs and give the same forces as the
plain settings (newton on, one bin size, every ghost pair from both sides).  The bed is
built here (``_write_bed``), not read from a study's output."""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.model import collision
from analysis.model.material import GLASS
from powderpack.engine import ensure_plugin, new_lammps
from powderpack.lammps_input import (HEADER, LawSettings, neighbor_commands, neighbor_skin_m,
                                     pair_style_command, size_collections)
from powderpack.two_body import eq13_time_step

# the quick preset's softening of sample e (Y/100) and its damping (e = 0.9 at the
# reference impact)
MAT = GLASS.replace(youngs_pa=0.01 * GLASS.youngs_pa)
DAMPING_S = float(collision.damping_time_from_restitution(
    collision.DEFAULT_RESTITUTION, collision.REFERENCE_DIAMETER_M / 2,
    collision.REFERENCE_VELOCITY_M_S, MAT, "allow"))
CELLS, D_LARGE = 3, 20e-6
CELL = D_LARGE * math.sqrt(2)    # FCC cell in which the large spheres touch
D_SMALL = CELL - D_LARGE         # the octahedral holes: 8.28 um, a size ratio of 2.41


@pytest.fixture(autouse=True)
def plugin(request):
    """The plugin, built if stale, before each test that needs it (marked lammps)."""
    if request.node.get_closest_marker("lammps"):
        return ensure_plugin()


def _write_bed(path) -> np.ndarray:
    """A LAMMPS data file of a rock-salt bed on the floor, 3 x 3 x 3 cells periodic in x
    and y: 108 large spheres (d 20 um) touching 12 large and 6 small neighbours, 108 small
    ones (d 8.28 um) in the holes between them.  Every diameter is scaled by a random
    factor in (1 - 2e-4, 1 + 6e-4) and every centre moved by up to 0.5 nm, so that about 5
    in 6 lattice contacts overlap (978, by up to 11 nm, the adhesive overlaps of such a
    bed) and the others are gaps of up to 4 nm (210), within D_max, where only the
    Hamaker force acts; the spheres move (1 mm/s) and spin (100 rad/s) at random, which
    loads the tangential springs.  Returns the diameters (m)."""
    rng = np.random.default_rng(5)
    large = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.stack(np.meshgrid(*[np.arange(CELLS)] * 3, indexing="ij"), -1).reshape(-1, 1, 3)
    sites = np.concatenate([(cells + large).reshape(-1, 3), (cells + large + [0.5, 0, 0]).reshape(-1, 3)])
    pos = sites % CELLS * CELL + [CELL / 4, CELL / 4, D_LARGE / 2]
    pos += rng.uniform(-5e-10, 5e-10, pos.shape)
    n = len(pos)
    d = np.where(np.arange(n) < n // 2, D_LARGE, D_SMALL) * rng.uniform(1 - 2e-4, 1 + 6e-4, n)
    v, omega = rng.normal(0, 1e-3, (n, 3)), rng.normal(0, 100.0, (n, 3))
    side = CELLS * CELL
    lines = ["rock-salt bed of two sizes", "", f"{n} atoms", "1 atom types", "",
             f"0 {side:.17g} xlo xhi", f"0 {side:.17g} ylo yhi", f"0 {2 * side:.17g} zlo zhi", "",
             "Atoms # sphere", ""]
    num = lambda *xs: " ".join(f"{x:.17g}" for x in xs)    # noqa: E731
    lines += [f"{k + 1} 1 {num(d[k], MAT.density_kg_m3, *pos[k])}" for k in range(n)]
    lines += ["", "Velocities", ""]
    lines += [f"{k + 1} {num(*v[k], *omega[k])}" for k in range(n)]
    path.write_text("\n".join(lines) + "\n")
    return d


def _forces(bed, d, model: str, newton: str, multi: bool, steps: int):
    law = LawSettings(model=model, damping_time_s=DAMPING_S)
    skin = neighbor_skin_m(MAT, law, d.min())
    neigh = neighbor_commands(skin, d if multi else None)
    lmp = new_lammps()
    lmp.commands_string(HEADER.replace("newton off", f"newton {newton}") + f"""
read_data {bed}
{pair_style_command(MAT, law)} ghost_pairs {"twice" if newton == "on" else "once"}
pair_coeff * *
{neigh}
fix floor all powder/floor zplane 0.0
fix gravity all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
timestep {eq13_time_step(d.min(), MAT):.17g}
run {steps}
""")
    out = {k: np.array(lmp.gather_atoms(k, 1, 3), dtype=float).reshape(-1, 3)
           for k in ("x", "f", "torque")}
    nlist = lmp.numpy.get_neighlist(lmp.find_pair_neighlist("powder"))
    out["neighbors"] = sum(len(neighs) for _, neighs in nlist)
    lmp.close()
    return out


def test_collections_follow_the_size_ratio():
    """At most a factor 2 in diameter per collection: sample e (9-33 um) gets 2, a
    monodisperse bed gets 1 (plain binning), and the largest particle is inside."""
    d = np.array([9.18e-6, 20e-6, 33.45e-6])
    edges = size_collections(d)
    assert len(edges) == 2 and edges[-1] >= d.max() and edges[0] / d.min() <= 2.0 + 1e-12
    assert size_collections(np.full(5, 4e-6)) == pytest.approx([4e-6])


@pytest.mark.lammps
@pytest.mark.parametrize("model", ["none", "jkr+vdw"])
def test_newton_off_and_collections_give_the_same_forces(model, tmp_path):
    """Forces and torques on every particle of the bed (``_write_bed``: two size
    collections, 9 contacts per particle, and the Hamaker neighbours across the gaps for
    jkr+vdw) agree with the plain settings (newton on, one bin size) to 1e-9 of the
    largest force: the same pairs, summed in another order (observed: 7e-13).  After 200
    steps, in which spheres move by up to 25 nm (0.3 um with adhesion), the positions
    still agree to 1e-9 of the smallest diameter (observed: 1e-20 m)."""
    bed = tmp_path / "bed.data"
    d = _write_bed(bed)
    assert len(size_collections(d)) == 2
    plain = _forces(bed, d, model, "on", False, 0)
    fast = _forces(bed, d, model, "off", True, 0)
    assert plain["neighbors"] == fast["neighbors"]
    scale = np.abs(plain["f"]).max()
    assert scale > 0
    np.testing.assert_allclose(fast["f"], plain["f"], rtol=0, atol=1e-9 * scale)
    assert np.abs(plain["torque"]).max() > 0
    np.testing.assert_allclose(fast["torque"], plain["torque"], rtol=0,
                               atol=1e-9 * np.abs(plain["torque"]).max() + 1e-30)
    plain = _forces(bed, d, model, "on", False, 200)
    fast = _forces(bed, d, model, "off", True, 200)
    np.testing.assert_allclose(fast["x"], plain["x"], rtol=0, atol=1e-9 * d.min())
