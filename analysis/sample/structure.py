"""Structure of a settled bed: contacts, radical Voronoi local packing fraction, g(r), motifs.

For a bed of spheres on a floor at ``z_floor``, periodic in x and y and open at the top:

* **contacts** -- a pair touches geometrically when its overlap ``xi = R_i + R_j - |r_ij|``
  is positive (STUDY.md, force model); it is a van der Waals partner when its surface gap
  ``h = -xi`` is at most ``D_max`` (Hamaker cut-off, contacts included).  ``Z_i`` counts
  the sphere-sphere contacts of sphere i and, in :func:`bed_structure`, the floor as one
  more contact of a sphere touching it (``z_i - R_i - z_floor < 0``).  A *rattler* has
  ``Z <= 1``: it carries no load and is not held in place by its contacts;
* **local packing fraction** -- ``Phi_i = (4/3) pi R_i^3 / V_i`` with ``V_i`` the cell of
  sphere i in the radical (Laguerre) Voronoi tessellation: the cell of i holds the points
  x with ``|x - r_i|^2 - R_i^2 <= |x - r_j|^2 - R_j^2`` for all j, so the plane between
  i and j lies at ``p = (d^2 + R_i^2 - R_j^2) / (2 d)`` from r_i (d = |r_ij|; through the
  contact point for touching spheres).  The tessellation is periodic in x and y and
  bounded by the floor and by the plane ``z_top`` at the top of the highest sphere, so
  the cells tile the box ``Lx Ly (z_top - z_floor)`` exactly.  It is computed by OVITO's
  Voronoi analysis (voro++, ``use_radii``, cell ``pbc = (True, True, False)``);
* **g(x)**, the pair distribution over the centre distance normalised by the contact
  distance, ``x = |r_ij| / (R_i + R_j)`` (contacts at x = 1), normalised by an
  uncorrelated bed of the same sizes and mean number density (:func:`pair_distribution`);
* **motifs** -- the contact graph (spheres plus the floor as one node) is pruned of its
  spheres of degree <= 1 until none is left: what remains (its 2-core) holds every
  closed loop of contacts, and what is pruned are loop-free dangling trees.  Their share
  and the largest of them measure how *tree-like* the packing is; runs of Z = 2 spheres
  are chains, and ``(M - N + C) / N`` (M contacts, N nodes, C connected components)
  counts the independent loops per particle (0 for a forest, ``Z/2 - 1`` in the bulk of
  a large network).

The statistics of :func:`bed_structure` are given for the Eq. 11 window
``H_l < z < H_u`` (``(0.3, 0.7) z_max``, :mod:`analysis.sample.packing`) and for the whole bed,
whose surface cells reach up to the plane ``z_top`` and whose floor layer is bounded by
the floor.  Sizes are split into fines and coarse at the mass median ``d50,3`` of the
bed's spheres, so each class holds half the solid volume.

Units SI (metres).  This module imports neither LAMMPS nor powderpack.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from analysis.atomic_write import write_text_atomic
from analysis.errors import ParameterError
from analysis.model.material import Material
from analysis.sample.packing import airborne_mask, bed_lift, floor_contacts, read_lammps_dump

__all__ = ["pair_gaps", "coordination", "coordination_histogram", "radical_voronoi_volumes",
           "local_packing_fraction", "pair_distribution", "contact_motifs", "bed_structure",
           "structure_of_run", "write_structure", "STRUCTURE_FILE"]

STRUCTURE_FILE = "structure.json"
"""Name of the file :func:`write_structure` writes into a run folder."""

PHI_BINS = np.linspace(0.0, 1.0, 51)
"""Bin edges of the local packing fraction histograms."""

RDF_X_MAX = 2.5
"""Largest normalised distance ``|r_ij| / (R_i + R_j)`` of g(x)."""

RDF_BIN = 0.02
"""Bin width of g(x) in the normalised distance."""


# ---------------------------------------------------------------------------
# geometry helpers
# ---------------------------------------------------------------------------
def _check_bed(positions_m, radii_m, lx_m, ly_m):
    pos = np.asarray(positions_m, dtype=float)
    rad = np.asarray(radii_m, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or pos.shape[0] == 0:
        raise ParameterError(f"positions_m must have shape (N, 3) with N > 0, got {pos.shape}")
    if rad.shape != (pos.shape[0],):
        raise ParameterError(f"radii_m must have shape ({pos.shape[0]},), got {rad.shape}")
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rad)) and np.all(rad > 0)):
        raise ParameterError("positions_m must be finite and radii_m finite and > 0")
    for name, val in (("lx_m", lx_m), ("ly_m", ly_m)):
        if not (np.isfinite(val) and val > 0):
            raise ParameterError(f"{name}={val!r} must be a box length > 0")
    box_xy = np.array([lx_m, ly_m], dtype=float)
    pos = pos.copy()
    pos[:, :2] = np.mod(pos[:, :2], box_xy)
    pos[:, :2][pos[:, :2] >= box_xy] = 0.0    # mod can round up to L
    return pos, rad, box_xy


def _xy_periodic_tree(pos, reach_m, box_xy):
    """k-d tree periodic in x and y only: z is shifted to start at 0 and given a period of
    twice its span plus ``reach_m``, so no distance up to ``reach_m`` wraps in z."""
    z = pos[:, 2] - pos[:, 2].min()
    lz = 2.0 * (float(z.max()) + reach_m) + 1e-12
    return cKDTree(np.column_stack([pos[:, :2], z]), boxsize=[box_xy[0], box_xy[1], lz])


def _separations(pos, i, j, box_xy):
    """Minimum-image (in x, y) centre distances |r_j - r_i| (m) of the pairs (i, j)."""
    d = pos[j] - pos[i]
    d[:, :2] -= box_xy * np.round(d[:, :2] / box_xy)
    return np.sqrt((d * d).sum(axis=1))


def pair_gaps(positions_m, radii_m, lx_m, ly_m, max_gap_m=0.0):
    """Pairs of spheres whose surface gap ``h = |r_ij| - R_i - R_j`` is at most ``max_gap_m``.

    Parameters
    ----------
    positions_m : array_like, shape (N, 3)
        Centres, m (x, y periodic with periods ``lx_m``, ``ly_m``; z not periodic).
    radii_m : array_like, shape (N,)
        Radii, m.
    lx_m, ly_m : float
        Box lengths, m.
    max_gap_m : float
        Largest gap kept, m (0: touching and overlapping pairs; ``D_max``: van der Waals
        partners).

    Returns
    -------
    (i, j, gap_m) : ndarrays, shape (M,)
        Each pair once, ``i < j``, and its gap (m; negative for an overlap ``xi = -gap``).
    """
    pos, rad, box_xy = _check_bed(positions_m, radii_m, lx_m, ly_m)
    reach = 2.0 * float(rad.max()) + max(0.0, float(max_gap_m))
    tree = _xy_periodic_tree(pos, reach, box_xy)
    pairs = tree.query_pairs(reach, output_type="ndarray")
    i, j = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    gap = _separations(pos, i, j, box_xy) - rad[i] - rad[j]
    keep = gap <= max_gap_m
    return i[keep], j[keep], gap[keep]


def coordination(n_particles, i, j):
    """Contacts per sphere ``Z_k``: how many of the pairs (i, j) hold k.

    Returns
    -------
    ndarray, shape (n_particles,), int64.
    """
    return (np.bincount(i, minlength=n_particles)
            + np.bincount(j, minlength=n_particles)).astype(np.int64)


def coordination_histogram(z_counts, z_max=None):
    """``P(Z)``, the fraction of spheres with Z contacts, for Z = 0 ... z_max.

    Returns
    -------
    ndarray, shape (z_max + 1,), summing to 1 (zeros for no spheres).
    """
    z = np.asarray(z_counts, dtype=np.int64)
    top = int(z.max()) if z_max is None and z.size else int(z_max or 0)
    hist = np.bincount(np.clip(z, 0, top), minlength=top + 1).astype(float)
    return hist / hist.sum() if hist.sum() else hist


# ---------------------------------------------------------------------------
# radical Voronoi tessellation
# ---------------------------------------------------------------------------
def radical_voronoi_volumes(positions_m, radii_m, lx_m, ly_m, z_floor_m, z_top_m):
    """Cell volumes of the radical (Laguerre) Voronoi tessellation of spheres in a box
    periodic in x and y and bounded by the planes ``z_floor_m`` and ``z_top_m``.

    The cell of sphere i holds the points x of the box with
    ``|x - r_i|^2 - R_i^2 <= |x - r_j|^2 - R_j^2`` for every j (and its periodic images
    in x, y).  The volumes sum to ``lx_m ly_m (z_top_m - z_floor_m)``.  Computed with
    OVITO (``VoronoiAnalysisModifier(use_radii=True)``, voro++).

    Parameters
    ----------
    positions_m : array_like, shape (N, 3)
        Centres, m; ``z_floor_m < z < z_top_m``.
    radii_m : array_like, shape (N,)
        Radii, m.
    lx_m, ly_m : float
        Periodic box lengths, m.
    z_floor_m, z_top_m : float
        Bounding planes, m.

    Returns
    -------
    ndarray, shape (N,)
        Cell volumes, m^3.
    """
    pos, rad, box_xy = _check_bed(positions_m, radii_m, lx_m, ly_m)
    if not (np.isfinite(z_floor_m) and np.isfinite(z_top_m) and z_top_m > z_floor_m):
        raise ParameterError(f"z_top_m={z_top_m!r} must lie above z_floor_m={z_floor_m!r}")
    outside = (pos[:, 2] <= z_floor_m) | (pos[:, 2] >= z_top_m)
    if np.any(outside):
        k = int(np.flatnonzero(outside)[0])
        raise ParameterError(f"sphere {k}: centre z = {pos[k, 2]!r} m lies outside the "
                             f"tessellated slab ({z_floor_m!r}, {z_top_m!r}) m")
    from ovito.data import DataCollection, Particles, SimulationCell
    from ovito.modifiers import VoronoiAnalysisModifier
    from ovito.pipeline import Pipeline, StaticSource

    # OVITO works in the units it is given; micrometres keep voro++'s tolerances relative
    scale = 1.0 / float(np.median(rad))
    data = DataCollection()
    cell = SimulationCell(pbc=(True, True, False))
    cell[...] = [[box_xy[0] * scale, 0, 0, 0], [0, box_xy[1] * scale, 0, 0],
                 [0, 0, (z_top_m - z_floor_m) * scale, z_floor_m * scale]]
    data.objects.append(cell)
    particles = Particles()
    particles.create_property("Position", data=pos * scale)
    particles.create_property("Radius", data=rad * scale)
    data.objects.append(particles)
    pipeline = Pipeline(source=StaticSource(data=data))
    pipeline.modifiers.append(VoronoiAnalysisModifier(use_radii=True))
    out = pipeline.compute()
    return np.asarray(out.particles["Atomic Volume"][...], dtype=float) / scale**3


def local_packing_fraction(radii_m, cell_volumes_m3):
    """``Phi_i = (4/3) pi R_i^3 / V_i``, shape (N,), from radii (m) and cell volumes (m^3)."""
    return (4.0 / 3.0) * math.pi * np.asarray(radii_m, float) ** 3 / np.asarray(cell_volumes_m3, float)


# ---------------------------------------------------------------------------
# pair distribution
# ---------------------------------------------------------------------------
def _shell_fraction(z_m, s_m, height_m, half_box_m):
    """Fraction of a sphere surface of radius ``s_m`` about a centre at height ``z_m`` that
    lies in the slab ``0 < z < height_m``: ``(min(s, H - z) - max(-s, -z)) / (2 s)``
    (Archimedes: the area between two planes is proportional to their distance); 0 for
    ``s >= half_box_m``, where minimum images end."""
    upper = np.minimum(s_m, height_m - z_m)
    lower = np.maximum(-s_m, -z_m)
    frac = np.clip((upper - lower) / (2.0 * s_m), 0.0, 1.0)
    return np.where(s_m < half_box_m, frac, 0.0)


def pair_distribution(positions_m, radii_m, lx_m, ly_m, centres, z_floor_m=0.0, z_top_m=None,
                      x_max=RDF_X_MAX, bin_width=RDF_BIN, n_size_classes=24):
    """Pair distribution over the normalised distance ``x = |r_ij| / (R_i + R_j)``.

    ``g(x) = N_obs(x) / N_ideal(x)``: the partners j (any sphere) of the centres i (the
    mask ``centres``) in a bin ``[x, x + dx)``, over the number expected if the N spheres
    were spread uniformly and independently over the bed volume ``V = Lx Ly (z_top -
    z_floor)``:
    ``N_ideal = sum_i sum_j 4 pi (R_i + R_j)^3 x^2 dx f_i(s) / V``, with ``s = (R_i + R_j) x``
    and ``f_i(s)`` the part of the shell about i inside the bed (:func:`_shell_fraction`).
    The sum over j runs over ``n_size_classes`` classes of equal counts with their mean
    radius.  g = 1 for an uncorrelated bed; contacts make a peak at x = 1.

    Parameters
    ----------
    positions_m, radii_m, lx_m, ly_m
        As :func:`pair_gaps`.
    centres : array_like of bool, shape (N,)
        Spheres about which pairs are counted.
    z_floor_m, z_top_m : float
        Bed slab, m (z_top default: top of the highest sphere).
    x_max, bin_width : float
        Range and bin of x.

    Returns
    -------
    (x, g) : ndarrays, shape (n_bins,)
        Bin centres and g.
    """
    pos, rad, box_xy = _check_bed(positions_m, radii_m, lx_m, ly_m)
    centres = np.asarray(centres, dtype=bool)
    z_top = float(np.max(pos[:, 2] + rad)) if z_top_m is None else float(z_top_m)
    height = z_top - z_floor_m
    edges = np.arange(0.0, x_max + 0.5 * bin_width, bin_width)
    x = 0.5 * (edges[1:] + edges[:-1])
    idx = np.flatnonzero(centres)
    if idx.size == 0:
        return x, np.full(x.size, np.nan)
    half_box = 0.5 * float(box_xy.min())
    reach = min(x_max * 2.0 * float(rad.max()), half_box)
    tree = _xy_periodic_tree(pos, reach, box_xy)
    sub = cKDTree(tree.data[idx], boxsize=tree.boxsize)
    dist = sub.sparse_distance_matrix(tree, reach, output_type="ndarray")
    i, j, d = idx[dist["i"]], dist["j"].astype(np.int64), dist["v"]
    keep = i != j
    xij = d[keep] / (rad[i[keep]] + rad[j[keep]])
    observed = np.histogram(xij, bins=edges)[0].astype(float)
    # ideal count: classes of partner radii of equal counts, their mean radius
    order = np.sort(rad)
    classes = np.array_split(order, min(n_size_classes, order.size))
    r_class = np.array([c.mean() for c in classes])
    n_class = np.array([c.size for c in classes], dtype=float)
    sigma = rad[idx, None] + r_class[None, :]                       # (n_i, K)
    s = sigma[:, :, None] * x[None, None, :]                         # (n_i, K, bins)
    f = _shell_fraction((pos[idx, 2] - z_floor_m)[:, None, None], s, height, half_box)
    volume = box_xy[0] * box_xy[1] * height
    ideal = (4.0 * math.pi * bin_width * x**2 / volume
             * np.einsum("k,ik,ikb->b", n_class, sigma**3, f))
    with np.errstate(invalid="ignore", divide="ignore"):
        g = np.where(ideal > 0, observed / ideal, np.nan)
    return x, g


# ---------------------------------------------------------------------------
# motifs of the contact graph
# ---------------------------------------------------------------------------
def _two_core(n_nodes, i, j, keep_nodes=()):
    """Nodes of the 2-core of an undirected graph: nodes of degree <= 1 are removed until
    none is left (``keep_nodes`` are never removed).  Returns a bool mask (n_nodes,)."""
    alive = np.ones(n_nodes, dtype=bool)
    protect = np.zeros(n_nodes, dtype=bool)
    protect[list(keep_nodes)] = True
    while True:
        live_edge = alive[i] & alive[j]
        deg = coordination(n_nodes, i[live_edge], j[live_edge])
        drop = alive & (deg <= 1) & ~protect
        if not drop.any():
            return alive
        alive &= ~drop


def _component_sizes(n_nodes, i, j, members):
    """Sizes of the connected components of the subgraph induced by ``members`` (bool)."""
    if not members.any():
        return np.zeros(0, dtype=np.int64)
    keep = members[i] & members[j]
    graph = coo_matrix((np.ones(int(keep.sum())), (i[keep], j[keep])), shape=(n_nodes, n_nodes))
    _, label = connected_components(graph, directed=False)
    sizes = np.bincount(label[members])
    return sizes[sizes > 0]


def contact_motifs(n_particles, i, j, on_floor):
    """Chain- and tree-like motifs of a contact network.

    The graph has the spheres 0 ... N-1 and the floor (node N, joined to every sphere of
    ``on_floor``); ``(i, j)`` are the sphere-sphere contacts.

    Returns
    -------
    dict
        ``in_core`` (bool (N,): sphere in the 2-core, i.e. on a closed loop of contacts or
        between loops), ``tree_sizes`` (sizes of the pruned loop-free trees, descending),
        ``chain_sizes`` (sizes of the runs of Z = 2 spheres, descending), ``z`` (Z with the
        floor, (N,)), ``loops_per_particle`` (``(M - N' + C) / N`` over the graph with the
        floor node, N' = N + 1).
    """
    floor = np.flatnonzero(np.asarray(on_floor, dtype=bool))
    gi = np.concatenate([np.asarray(i, np.int64), floor])
    gj = np.concatenate([np.asarray(j, np.int64), np.full(floor.size, n_particles)])
    n_nodes = n_particles + 1
    z = coordination(n_nodes, gi, gj)[:n_particles]
    core = _two_core(n_nodes, gi, gj, keep_nodes=(n_particles,))
    pruned = ~core
    pruned[n_particles] = False
    trees = np.sort(_component_sizes(n_nodes, gi, gj, pruned))[::-1]
    chain = np.zeros(n_nodes, dtype=bool)
    chain[:n_particles] = z == 2
    chains = np.sort(_component_sizes(n_nodes, gi, gj, chain))[::-1]
    graph = coo_matrix((np.ones(gi.size), (gi, gj)), shape=(n_nodes, n_nodes))
    n_comp = connected_components(graph, directed=False)[0]
    return {"in_core": core[:n_particles], "tree_sizes": trees, "chain_sizes": chains, "z": z,
            "loops_per_particle": (gi.size - n_nodes + n_comp) / n_particles}


# ---------------------------------------------------------------------------
# the bed
# ---------------------------------------------------------------------------
def _phi_stats(phi, rad, volume):
    """Mean, std (width), quartiles, histogram of local Phi; ratio sum v / sum V."""
    if phi.size == 0:
        return {"n": 0, "voronoi_phi_mean": None, "voronoi_phi_std": None}
    hist = np.histogram(np.clip(phi, 0.0, 1.0 - 1e-12), bins=PHI_BINS)[0]
    return {
        "n": int(phi.size),
        "voronoi_phi_mean": float(phi.mean()),
        "voronoi_phi_std": float(phi.std(ddof=1)) if phi.size > 1 else 0.0,
        "voronoi_phi_quartiles": [float(q) for q in np.quantile(phi, [0.25, 0.5, 0.75])],
        "voronoi_phi_ratio": float((4.0 / 3.0) * math.pi * (rad**3).sum() / volume.sum()),
        "voronoi_phi_density": (hist / hist.sum() / np.diff(PHI_BINS)).tolist(),
    }


def _z_stats(z, z_vdw):
    rattler = z <= 1
    return {
        "mean_coordination": float(z.mean()) if z.size else None,
        "mean_coordination_no_rattlers": float(z[~rattler].mean()) if (~rattler).any() else None,
        "mean_coordination_vdw": float(z_vdw.mean()) if z.size else None,
        "rattler_fraction": float(rattler.mean()) if z.size else None,
        "fraction_z2": float(np.mean(z == 2)) if z.size else None,
        "fraction_z3": float(np.mean(z == 3)) if z.size else None,
        "coordination_histogram": coordination_histogram(z, 16).tolist(),
        "coordination_histogram_vdw": coordination_histogram(z_vdw, 30).tolist(),
    }


def _region_stats(mask, z, z_vdw, phi, rad, volume, in_core, fines):
    out = {"n": int(mask.sum())}
    out.update(_z_stats(z[mask], z_vdw[mask]))
    out.update(_phi_stats(phi[mask], rad[mask], volume[mask]))
    out["tree_like_fraction"] = float(np.mean(~in_core[mask])) if mask.any() else None
    out["size_classes"] = {}
    for name, cls in (("fines", fines), ("coarse", ~fines)):
        sel = mask & cls
        row = {"n": int(sel.sum()),
               "mean_coordination": float(z[sel].mean()) if sel.any() else None}
        row.update({k: v for k, v in _phi_stats(phi[sel], rad[sel], volume[sel]).items()
                    if k in ("voronoi_phi_mean", "voronoi_phi_std", "voronoi_phi_ratio")})
        out["size_classes"][name] = row
    return out


def _mass_median_diameter(rad):
    """``d50,3`` (m): the diameter below which half of the solid volume lies."""
    order = np.argsort(rad)
    cum = np.cumsum(rad[order] ** 3)
    return 2.0 * float(rad[order][np.searchsorted(cum, 0.5 * cum[-1])])


def _settle(pos, rad, lx_m, ly_m, z_floor_m):
    """The bed (airborne spheres left out) lowered onto the floor if it hovers, as in
    :func:`analysis.sample.packing.bed_packing`: (bed mask, centres (N, 3), lift (m))."""
    bed = ~airborne_mask(pos, rad, lx_m, ly_m, z_floor_m)
    lift = bed_lift(pos[bed], rad[bed], lx_m, ly_m, z_floor_m)
    pos = pos.copy()
    if lift > 0.0:
        on_floor = floor_contacts(pos, rad, z_floor_m)
        pos[~on_floor, 2] -= np.minimum(lift, pos[~on_floor, 2] - rad[~on_floor] - z_floor_m)
    return bed, pos, lift


def bed_structure(positions_m, radii_m, lx_m, ly_m, d_max_m, window=(0.3, 0.7), z_floor_m=0.0):
    """Contacts, radical Voronoi local Phi, g(x) and motifs of a settled bed.

    Airborne spheres (:func:`analysis.sample.packing.airborne_mask`) are left out; a bed that
    hovers is lowered onto the floor first (:func:`analysis.sample.packing.bed_lift`).  The
    window is ``H = z_floor + w (z_max - z_floor)`` for ``w`` in ``window``, ``z_max`` the
    top of the highest sphere of the bed (Eq. 11).

    Parameters
    ----------
    positions_m : array_like, shape (N, 3)
        Centres, m (x, y relative to the box origin).
    radii_m : array_like, shape (N,)
        Radii, m.
    lx_m, ly_m : float
        Periodic box lengths, m.
    d_max_m : float
        Van der Waals cut-off ``D_max``, m.
    window : (float, float)
        Eq. 11 window as fractions of the bed height.
    z_floor_m : float
        Floor height, m.

    Returns
    -------
    dict
        ``window`` and ``whole_bed`` (per-region statistics: ``n``, ``mean_coordination``,
        ``mean_coordination_no_rattlers``, ``mean_coordination_vdw``, ``rattler_fraction``,
        ``fraction_z2``, ``fraction_z3``, ``coordination_histogram`` (P(Z), Z = 0 ... 16),
        ``coordination_histogram_vdw``, ``voronoi_phi_mean``, ``voronoi_phi_std``,
        ``voronoi_phi_quartiles``, ``voronoi_phi_ratio`` (sum of sphere volumes over sum
        of cell volumes), ``voronoi_phi_density`` (histogram on :data:`PHI_BINS`),
        ``tree_like_fraction``, ``size_classes``), ``rdf`` (``x``, ``g`` about the window
        centres), ``motifs`` (``largest_tree``, ``n_trees``, ``largest_chain``,
        ``loops_per_particle``), and the bed: ``n_bed``, ``n_airborne``, ``bed_lift_m``,
        ``z_top_m``, ``h_lower_m``, ``h_upper_m``, ``d50_3_m``, ``d_max_m``,
        ``n_floor_contacts``, ``n_contacts``, ``n_vdw_partners``.
    """
    pos, rad, _ = _check_bed(positions_m, radii_m, lx_m, ly_m)
    if not (np.isfinite(d_max_m) and d_max_m > 0):
        raise ParameterError(f"d_max_m={d_max_m!r} must be a van der Waals cut-off > 0 m")
    w_lo, w_hi = (float(w) for w in window)
    if not 0.0 <= w_lo < w_hi <= 1.0:
        raise ParameterError(f"window={tuple(window)!r} must satisfy 0 <= lower < upper <= 1")
    bed, pos, lift = _settle(pos, rad, lx_m, ly_m, z_floor_m)
    pos, rad = pos[bed], rad[bed]
    n = rad.size
    i, j, gap = pair_gaps(pos, rad, lx_m, ly_m, d_max_m)
    touch = gap < 0.0
    on_floor = pos[:, 2] - rad - z_floor_m < 0.0
    motifs = contact_motifs(n, i[touch], j[touch], on_floor)
    z = motifs["z"]
    z_vdw = coordination(n, i, j) + on_floor
    z_top = float(np.max(pos[:, 2] + rad))
    h_lo = z_floor_m + w_lo * (z_top - z_floor_m)
    h_hi = z_floor_m + w_hi * (z_top - z_floor_m)
    volume = radical_voronoi_volumes(pos, rad, lx_m, ly_m, z_floor_m, z_top)
    phi = local_packing_fraction(rad, volume)
    in_window = (pos[:, 2] > h_lo) & (pos[:, 2] < h_hi)
    d50 = _mass_median_diameter(rad)
    fines = 2.0 * rad < d50
    x, g = pair_distribution(pos, rad, lx_m, ly_m, in_window, z_floor_m, z_top)
    trees, chains = motifs["tree_sizes"], motifs["chain_sizes"]
    return {
        "window": _region_stats(in_window, z, z_vdw, phi, rad, volume, motifs["in_core"], fines),
        "whole_bed": _region_stats(np.ones(n, bool), z, z_vdw, phi, rad, volume,
                                   motifs["in_core"], fines),
        "rdf": {"x": x.tolist(), "g": [None if not np.isfinite(v) else float(v) for v in g],
                "normalised_by": "R_i + R_j"},
        "motifs": {"largest_tree": int(trees[0]) if trees.size else 0, "n_trees": int(trees.size),
                   "largest_chain": int(chains[0]) if chains.size else 0,
                   "loops_per_particle": float(motifs["loops_per_particle"])},
        "n_bed": int(n), "n_airborne": int(bed.size - n), "bed_lift_m": float(lift),
        "z_top_m": z_top, "h_lower_m": h_lo, "h_upper_m": h_hi, "d50_3_m": d50,
        "d_max_m": float(d_max_m), "n_floor_contacts": int(on_floor.sum()),
        "n_contacts": int(touch.sum()), "n_vdw_partners": int(i.size),
    }


# ---------------------------------------------------------------------------
# run folders
# ---------------------------------------------------------------------------
def _run_info(run_dir: Path) -> dict:
    path = run_dir / "result.json"
    if not path.is_file():
        return {}
    try:
        info = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ParameterError(f"{path}: cannot read ({exc})") from None
    if not isinstance(info, dict):
        raise ParameterError(f"{path}: not a JSON object")
    return info


def structure_of_run(run_dir, window=(0.3, 0.7)) -> dict:
    """:func:`bed_structure` of the final state of a run folder (``final.dump``), with
    ``D_max`` and the run's labels from its ``result.json`` (``D_max`` of
    :class:`analysis.model.material.Material` when the file has none).

    Returns
    -------
    dict
        ``run``, ``dump``, ``step``, ``n_particles``, the labels ``sample``, ``model``,
        ``preset``, ``seed``, ``mean_d_um``, ``phi_eq11`` (``phi_mean`` of result.json),
        ``mean_coordination`` and ``voronoi_phi_mean`` of the window, and everything of
        :func:`bed_structure`.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ParameterError(f"{run_dir}: not a run folder")
    dump = run_dir / "final.dump"
    if not dump.is_file():
        raise ParameterError(f"{run_dir}: no final.dump (the run has not finished)")
    info = _run_info(run_dir)
    frame = read_lammps_dump(dump)
    box = frame["box"]
    pos = frame["positions"] - np.array([box["xlo"], box["ylo"], 0.0])
    d_max = info.get("d_max_m", Material().d_max_m)
    try:
        res = bed_structure(pos, frame["radii"], box["lx"], box["ly"], float(d_max), window=window)
    except ParameterError as exc:
        raise ParameterError(f"{dump}: {exc}") from None
    labels = {k: info.get(k) for k in ("sample", "model", "preset", "seed", "mean_d_um")}
    return {"run": str(run_dir), "dump": str(dump), "step": frame["step"],
            "n_particles": int(frame["radii"].size), **labels,
            "phi_eq11": info.get("phi_mean"), "window_fractions": [float(w) for w in window],
            "mean_coordination": res["window"]["mean_coordination"],
            "voronoi_phi_mean": res["window"]["voronoi_phi_mean"], **res}


def write_structure(result: dict, run_dir) -> Path:
    """Write a :func:`structure_of_run` result to ``run_dir/structure.json`` (atomically)."""
    path = Path(run_dir) / STRUCTURE_FILE
    return write_text_atomic(path, json.dumps(result, indent=1) + "\n")


def read_structure(run_dir) -> dict | None:
    """The ``structure.json`` of a run folder, or None if it has none."""
    path = Path(run_dir) / STRUCTURE_FILE
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ParameterError(f"{path}: cannot read ({exc})") from None
