"""Tests of the structure of packings (analysis.sample.structure) on structures whose answer
is known: lattices, an uncorrelated gas, a hand-made contact graph, and a committed bed.
The committed-bed tests read results/quick on purpose: they check the repository's results,
not the code on an input of its own.

Every physical assertion states its reference value and why the tolerance is what it is.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis.sample.structure import (bed_structure, contact_motifs, coordination, local_packing_fraction,
                                       pair_distribution, pair_gaps, radical_voronoi_volumes, structure_of_run)
from tests.helpers.data import QUICK

OVERLAP = 1e-7    # relative overlap given to touching lattice spheres, so that xi > 0


def lattice(basis, n_xy, n_z, a=1.0):
    """Centres of an n_xy x n_xy x n_z block of cubic cells of side a with the given basis
    (fractions of a), shifted by a/4 in z so that no centre lies on the planes z = 0 and
    z = n_z a; returns (positions (N, 3), box length n_xy a, slab height n_z a)."""
    g = np.stack(np.meshgrid(np.arange(n_xy), np.arange(n_xy), np.arange(n_z), indexing="ij"),
                 axis=-1).reshape(-1, 1, 3)
    pos = ((g + np.asarray(basis, float)[None]) * a).reshape(-1, 3) + np.array([0.0, 0.0, a / 4])
    return pos, n_xy * a, n_z * a


FCC = [[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]


def interior(pos, height, margin):
    return (pos[:, 2] > margin) & (pos[:, 2] < height - margin)


# ---------------------------------------------------------------------------
# lattices: coordination and radical Voronoi local packing fraction
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("basis, radius, z_expected, phi_expected", [
    (FCC, math.sqrt(2) / 4, 12, math.pi / (3 * math.sqrt(2))),
    ([[0, 0, 0]], 0.5, 6, math.pi / 6),
])
def test_lattice_coordination_and_voronoi_phi(basis, radius, z_expected, phi_expected):
    """FCC (touching spheres of radius a sqrt(2)/4) has Z = 12 and a Voronoi cell, the rhombic
    dodecahedron of volume a^3/4, holding Phi = pi / (3 sqrt 2) = 0.74048; simple cubic
    (radius a/2) has Z = 6 and the cube cell a^3, Phi = pi/6 = 0.52360.  The spheres overlap
    by 1e-7 of their radius so that xi > 0: Z is exact, and Phi may differ from the lattice
    value by 3e-7 (the volume of the inflated sphere), hence the tolerance 1e-6.  Interior
    spheres only (more than a from the bounding planes); the cells tile the box, so their
    volumes sum to Lx Ly H to rounding (1e-12)."""
    pos, box, height = lattice(basis, 3, 4)
    rad = np.full(len(pos), radius * (1 + OVERLAP))
    i, j, _ = pair_gaps(pos, rad, box, box, 0.0)
    z = coordination(len(pos), i, j)
    mid = interior(pos, height, 1.0)
    assert np.all(z[mid] == z_expected)
    vol = radical_voronoi_volumes(pos, rad, box, box, 0.0, height)
    assert vol.sum() == pytest.approx(box * box * height, rel=1e-12)
    phi = local_packing_fraction(rad, vol)
    assert np.allclose(phi[mid], phi_expected, rtol=1e-6, atol=0)


def cscl_cell_volume(a, r1, r2):
    """Radical Voronoi cell of the corner sphere (radius r1) of a CsCl lattice of side a,
    with the body-centre sphere r2 at d = a sqrt(3)/2.  Its radical plane lies at
    p = (d^2 + r1^2 - r2^2) / (2 d) from the corner along the body diagonal; the cell is the
    cube of side a (planes to the like neighbours at a/2) with its 8 corners cut by planes
    normal to the diagonals at h = d - p from them: trirectangular tetrahedra of legs
    L = sqrt(3) h, volume L^3/6 each, overlapping pairwise along the 12 edges in pieces
    of (L - a/2)^3 / 3 when L > a/2 (valid for L <= a)."""
    d = a * math.sqrt(3) / 2
    p = (d * d + r1 * r1 - r2 * r2) / (2 * d)
    leg = math.sqrt(3) * (d - p)
    assert a / 2 <= leg <= a
    return a**3 - 8 * leg**3 / 6 + 12 * max(leg - a / 2, 0.0) ** 3 / 3


@pytest.mark.parametrize("r1, r2", [(0.5, math.sqrt(3) / 2 - 0.5), (0.40, 0.30)])
def test_radical_tessellation_bidisperse_cscl(r1, r2):
    """CsCl lattice of two radii (a = 1): the cell volume of each kind from the closed form
    of :func:`cscl_cell_volume` (the corner cell 0.66987 for touching spheres 0.5/0.366,
    whose radical plane passes through the contact point; 0.60409 for 0.40/0.30), and the
    two cells of a lattice site fill a^3.  An ordinary (unweighted) Voronoi tessellation
    would give a^3/2 to both, 0.10 and more away.  Tolerance 1e-6 relative: OVITO keeps
    radii in single precision (relative rounding 6e-8; the cells come out 4e-8 off)."""
    pos, box, height = lattice([[0, 0, 0], [0.5, 0.5, 0.5]], 3, 4)
    rad = np.where(np.arange(len(pos)) % 2 == 0, r1, r2)
    vol = radical_voronoi_volumes(pos, rad, box, box, 0.0, height)
    mid = interior(pos, height, 1.0)
    v1 = cscl_cell_volume(1.0, r1, r2)
    corner, centre = mid & (rad == r1), mid & (rad == r2)
    assert np.allclose(vol[corner], v1, rtol=1e-6)
    assert np.allclose(vol[centre], 1.0 - v1, rtol=1e-6)
    assert abs(v1 - 0.5) > 0.1


def test_tessellation_periodic_in_x_y_bounded_in_z():
    """Simple cubic lattice (a = 1) shifted so that spheres straddle x = 0 and y = 0 (centres
    at x = 0.05, 0.95, ...), bottom layer 0.3 above the floor, top plane 0.5 above the top
    layer: periodic in x, y, every cell has the cross-section a^2; bounded in z, the
    bottom cells reach down to the floor (height 0.3 + 0.5) and the top ones up to the top
    plane (1.0); the rest are unit cubes.  Tolerance 1e-6: single-precision radii (see above)."""
    g = np.stack(np.meshgrid(np.arange(4), np.arange(4), np.arange(5), indexing="ij"), -1).reshape(-1, 3)
    pos = g + np.array([0.05, 0.95, 0.3])
    top = pos[:, 2].max() + 0.5
    vol = radical_voronoi_volumes(pos, np.full(len(pos), 0.3), 4.0, 4.0, 0.0, top)
    expected = np.where(g[:, 2] == 0, 0.8, 1.0)
    assert np.allclose(vol, expected, rtol=1e-6, atol=0)


# ---------------------------------------------------------------------------
# g(x) and the contact graph
# ---------------------------------------------------------------------------
def test_pair_distribution_of_uncorrelated_points_is_one():
    """3000 points placed uniformly and independently in a unit box (periodic in x, y,
    bounded in z), radius 0.05: g(x) = 1 for every x, the walls included by the shell
    fraction.  Between x = 0.5 and 2.5 the bins hold 2000-50000 pairs each, so the mean
    over them scatters by ~0.3 %, and single bins by < 2.5 %: tolerances 0.02 and 0.1.
    Leaving out the wall correction would give ~0.9 at x = 2.5."""
    rng = np.random.default_rng(7)
    pos = rng.uniform(0.0, 1.0, size=(3000, 3))
    rad = np.full(3000, 0.05)
    centres = np.ones(3000, dtype=bool)
    x, g = pair_distribution(pos, rad, 1.0, 1.0, centres, z_floor_m=0.0, z_top_m=1.0)
    sel = x > 0.5
    assert np.mean(g[sel]) == pytest.approx(1.0, abs=0.02)
    assert np.all(np.abs(g[sel] - 1.0) < 0.1)


def test_pair_distribution_fcc_contact_peak():
    """FCC: the pairs lie at x = 1 (12 neighbours), x = sqrt(2) = 1.414 (6), none between:
    a contact peak (g > 10 in the bin holding x = 1, where 12 neighbours fall into a shell
    of ideal content 4 pi sigma^3 x^2 dx rho = 0.36, so g = 34) and g = 0 exactly on 1.02 < x < 1.40."""
    pos, box, height = lattice(FCC, 3, 4)
    rad = np.full(len(pos), math.sqrt(2) / 4)
    x, g = pair_distribution(pos, rad, box, box, interior(pos, height, 1.0), 0.0, height, x_max=1.6)
    assert g[(x > 0.98) & (x < 1.04)].max() > 10
    assert np.all(g[(x > 1.02) & (x < 1.40)] == 0)


def test_contact_motifs_of_a_hand_graph():
    """A ring 0-1-2-3 with a dangling chain 3-4-5-6 and no floor: the 2-core is the ring
    (4 spheres), the pruned tree holds 3 spheres (4, 5, 6); the Z = 2 runs are {0, 1, 2}
    and {4, 5}; loops per particle (M - N' + C) / N = (7 - 8 + 2) / 7 (the floor is an
    isolated node, one of C = 2 components).  Exact integers."""
    i = np.array([0, 1, 2, 3, 3, 4, 5])
    j = np.array([1, 2, 3, 0, 4, 5, 6])
    m = contact_motifs(7, i, j, np.zeros(7, dtype=bool))
    assert m["in_core"].tolist() == [True] * 4 + [False] * 3
    assert m["tree_sizes"].tolist() == [3]
    assert m["chain_sizes"].tolist() == [3, 2]
    assert m["loops_per_particle"] == pytest.approx(1 / 7)
    # a floor contact of sphere 6 closes the chain into a loop through the floor
    m = contact_motifs(7, i, j, np.arange(7) == 6)
    assert m["in_core"].all() and m["tree_sizes"].size == 0


# ---------------------------------------------------------------------------
# committed beds
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def committed():
    return {name: structure_of_run(QUICK / name) for name in ("i_none_quick_s1", "i_jkrvdw_quick_s1")}


def test_committed_bed_within_bounds(committed):
    """Sample i, quick preset, the committed runs (a check of the repository's results).
    Set I (friction mu = 0.5, no adhesion): the mean Z of the
    window lies between the frictional jamming limit 4 (Song, Wang, Makse, Nature 453, 629,
    2008) and the isostatic frictionless 6 plus 0.5 for the polydisperse bed's large spheres
    (4.97 measured); under 5 % rattlers (0.2 %).  The radical-cell packing fraction of the
    window (sum of sphere volumes over sum of cells, 0.666) agrees with the exact slab
    fraction of result.json (0.665) to 0.03, the size of the edge effect of a ~4 <d> thick
    window (spheres in, their cells partly out).  Set III (JKR + vdW) packs looser with
    fewer contacts (4.47, 0.505)."""
    none, sticky = committed["i_none_quick_s1"], committed["i_jkrvdw_quick_s1"]
    info = json.loads((QUICK / "i_none_quick_s1" / "result.json").read_text())
    w = none["window"]
    assert 4.0 <= w["mean_coordination"] <= 6.5
    assert w["rattler_fraction"] < 0.05
    assert w["voronoi_phi_ratio"] == pytest.approx(info["phi_exact_mean"], abs=0.03)
    assert sum(w["coordination_histogram"]) == pytest.approx(1.0)
    assert sticky["window"]["mean_coordination"] < w["mean_coordination"]
    assert sticky["window"]["voronoi_phi_ratio"] < w["voronoi_phi_ratio"] - 0.1
    # coarse spheres have more contacts and denser cells than fines
    for res in (none, sticky):
        c = res["window"]["size_classes"]
        assert c["coarse"]["mean_coordination"] > c["fines"]["mean_coordination"]
        assert c["coarse"]["voronoi_phi_mean"] > c["fines"]["voronoi_phi_mean"]


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------
def test_bed_structure_rejects_bad_input():
    """A non-positive D_max and a reversed window are refused by name."""
    pos, box, _ = lattice([[0, 0, 0]], 2, 2)
    rad = np.full(len(pos), 0.5)
    with pytest.raises(ValueError, match="d_max_m"):
        bed_structure(pos, rad, box, box, 0.0)
    with pytest.raises(ValueError, match="window"):
        bed_structure(pos, rad, box, box, 1e-3, window=(0.7, 0.3))
