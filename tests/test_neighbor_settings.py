"""The speed settings of a deposition (newton off, size collections for the neighbour
list and the ghosts, periodic-image pairs computed once) change nothing physical: on a
settled, contact-rich bed they find the same pairs and give the same forces as the plain
settings (newton on, one bin size, every ghost pair from both sides)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from analysis.material import GLASS, REPO_ROOT
from powderpack.engine import ensure_plugin, new_lammps
from powderpack.lammps_input import (HEADER, LawSettings, neighbor_commands, neighbor_skin_m,
                                     pair_style_command, size_collections)

# a finished quick run: 1495 particles of sample e (d 9-33 um), jkr+vdw, relaxed
BED = REPO_ROOT / "results" / "quick" / "e_jkr_quick_s1"


@pytest.fixture(scope="module", autouse=True)
def plugin():
    return ensure_plugin()


def _forces(model: str, newton: str, multi: bool, steps: int):
    res = json.loads((BED / "result.json").read_text())
    mat = GLASS.replace(youngs_pa=res["youngs_pa"])
    law = LawSettings(model=model, damping_time_s=res["damping_time_s"])
    d = 2 * np.loadtxt(BED / "final.dump", skiprows=9, usecols=2)
    skin = neighbor_skin_m(mat, law, d.min())
    neigh = neighbor_commands(skin, d if multi else None)
    lmp = new_lammps()
    lmp.commands_string(HEADER.replace("newton off", f"newton {newton}") + f"""
read_data {BED / 'particles.data'}
read_dump {BED / 'final.dump'} {res['steps']} x y z vx vy vz box no replace yes
{pair_style_command(mat, law)} ghost_pairs {"twice" if newton == "on" else "once"}
pair_coeff * *
{neigh}
fix floor all powder/floor zplane 0.0
fix gravity all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
timestep {res['dt_s']:.17g}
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


@pytest.mark.parametrize("model", ["none", "jkr+vdw"])
def test_newton_off_and_collections_give_the_same_forces(model):
    """Forces and torques on every particle of a settled bed (about 6 contacts each, the
    Hamaker neighbours for jkr+vdw) agree with the plain settings (newton on, one bin
    size) to 1e-9 of the largest force: the same pairs, summed in another order.
    After 200 steps the positions still agree to 1e-9 of the smallest diameter."""
    plain = _forces(model, "on", False, 0)
    fast = _forces(model, "off", True, 0)
    assert plain["neighbors"] == fast["neighbors"]
    scale = np.abs(plain["f"]).max()
    assert scale > 0
    np.testing.assert_allclose(fast["f"], plain["f"], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(fast["torque"], plain["torque"], rtol=0,
                               atol=1e-9 * np.abs(plain["torque"]).max() + 1e-30)
    plain = _forces(model, "on", False, 200)
    fast = _forces(model, "off", True, 200)
    np.testing.assert_allclose(fast["x"], plain["x"], rtol=0, atol=1e-9 * 9e-6)
