"""Initial random, non-overlapping placement of polydisperse spheres (deposition start).

docs/study.md ("Deposition protocol"): particles start at rest at random non-overlapping
positions, initial filling Phi(0) ~ 0.2, in a box periodic in x and y above a floor.
:func:`random_placement` fills a slab ``z_floor < z < z_floor + H`` whose height ``H`` is
chosen so that the solid fraction of the slab is exactly ``phi0``::

    H = sum (pi/6) d_i^3 / (Lx Ly phi0),

every sphere lying wholly inside the slab (so above the floor).

Algorithm: random sequential insertion, largest first.  Particles are grouped into size
classes of a factor 2 in radius, processed from the largest class down.  Inside a class,
all still unplaced particles propose uniform random positions at once; a proposal is
accepted if it overlaps neither a placed particle nor an earlier (larger or equal)
proposal of the same round; the others try again in the next round.  Overlap searches use
``scipy.spatial.cKDTree`` (periodic ``boxsize`` in x, y) per size class, so a search
radius never exceeds twice the radius of the class searched and the cost is
O(N log N) however wide the distribution.  A particle that fails ``max_attempts``
proposals raises :class:`ParameterError` (phi0 too high for random insertion).

No LAMMPS import here; units SI (metres).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from analysis.errors import ParameterError

PHI0_MAX = 0.45
"""Largest accepted initial filling.  Random sequential insertion of equal spheres jams
at Phi ~ 0.38 (0.3-0.35 in a thin slab with walls); polydisperse beds reach somewhat
more, but beyond 0.45 the insertion is hopeless and a different start is needed."""

_TOL = 1e-9  # relative safety margin: accepted pairs satisfy |r_ij| >= (1 + 1e-9)(R_i + R_j)


def _wrap(v, length):
    w = np.mod(v, length)
    return np.where(w >= length, w - length, w)


def _size_classes(radii):
    """Class index floor(log2(R_max / R)) (0 = largest), for radii sorted descending."""
    return np.floor(np.log2(radii.max() / radii) + 1e-12).astype(np.int64)


class _TreeStack:
    """Growing set of spheres kept as a few cKDTrees of geometrically decreasing size.

    A new batch becomes its own tree; the last two trees are merged whenever the older is
    not more than twice as large, so there are O(log N) trees and every sphere is
    re-indexed O(log N) times (amortised O(N log^2 N) in all).
    """

    def __init__(self, boxsize):
        self.boxsize = boxsize
        self.parts = []  # [positions, radii, tree, r_max], sizes decreasing geometrically

    def _part(self, pos, rad):
        return [pos, rad, cKDTree(pos, boxsize=self.boxsize), float(rad.max())]

    def add(self, pos, rad):
        if len(rad) == 0:
            return
        self.parts.append(self._part(pos, rad))
        while len(self.parts) >= 2 and len(self.parts[-2][1]) <= 2 * len(self.parts[-1][1]):
            (p1, r1, _, _), (p2, r2, _, _) = self.parts[-2:]
            self.parts[-2:] = [self._part(np.vstack((p1, p2)), np.concatenate((r1, r2)))]

    def trees(self):
        """List of (tree, radii, r_max)."""
        return [(t, r, m) for _, r, t, m in self.parts]

    def merged(self):
        """All spheres as one (tree, radii, r_max)."""
        if len(self.parts) == 1:
            return self.trees()[0]
        p, r, t, m = self._part(np.vstack([q[0] for q in self.parts]),
                                np.concatenate([q[1] for q in self.parts]))
        return t, r, m


def _overlaps_any(tree_c, rad_c, rmax_c, groups):
    """Boolean mask: candidate i overlaps a sphere of any (tree, radii, r_max) group."""
    bad = np.zeros(rad_c.size, dtype=bool)
    for tree, rad, rmax in groups:
        sdm = tree_c.sparse_distance_matrix(tree, (rmax_c + rmax) * (1 + _TOL),
                                            output_type="ndarray")
        if sdm.size:
            i, j, dist = sdm["i"], sdm["j"], sdm["v"]
            hit = dist < (rad_c[i] + rad[j]) * (1 + _TOL)
            bad[i[hit]] = True
    return bad


def random_placement(diameters_m, lx_m, ly_m, phi0=0.2, rng=None, z_floor_m=0.0,
                     max_attempts=1000):
    """Random non-overlapping sphere centres filling a periodic slab at solid fraction phi0.

    Parameters
    ----------
    diameters_m : array_like, shape (N,)
        Particle diameters, m.
    lx_m, ly_m : float
        Periodic box lengths in x and y, m; each must exceed the largest diameter.
    phi0 : float
        Solid fraction of the filled slab, in (0, 0.45] (the protocol uses 0.2).
    rng : numpy.random.Generator, int or None
        Random source (an int seeds ``numpy.random.default_rng``); the same seed gives
        the same placement.
    z_floor_m : float
        Height of the floor, m.
    max_attempts : int
        Proposals allowed per particle before giving up.

    Returns
    -------
    positions : ndarray, shape (N, 3)
        Centres, m, in the order of ``diameters_m``; x in [0, Lx), y in [0, Ly),
        ``z_floor + R <= z <= z_floor + H - R``.
    lz_fill_m : float
        Height ``H`` of the filled slab above the floor, m
        (``sum (pi/6) d^3 / (Lx Ly H) = phi0``).

    Raises
    ------
    ParameterError
        For invalid input, ``phi0`` outside (0, 0.45], a slab lower than the largest
        diameter, or when some particle finds no free place in ``max_attempts``.
    """
    d = _checked_diameters(diameters_m, lx_m, ly_m, phi0, max_attempts)
    rng = np.random.default_rng(rng)
    lx, ly = float(lx_m), float(ly_m)
    H = _fill_height(d, lx, ly, phi0)
    order = np.argsort(-d, kind="stable")
    r_sorted = 0.5 * d[order]
    classes = _size_classes(r_sorted)
    bounds = np.flatnonzero(np.diff(classes)) + 1
    starts = np.concatenate(([0], bounds))
    stops = np.concatenate((bounds, [d.size]))
    boxsize = (lx, ly, 0.0)  # 0: z not periodic
    pos_sorted = np.empty((d.size, 3))
    frozen = []
    for a, b in zip(starts, stops):
        placed = _TreeStack(boxsize)
        todo = np.arange(a, b)
        tries = np.zeros(todo.size, dtype=np.int64)
        while todo.size:
            cand, reject = _propose(rng, r_sorted[todo], boxsize, H, frozen + placed.trees())
            ok = ~reject
            placed.add(cand[ok], r_sorted[todo][ok])
            pos_sorted[todo[ok]] = cand[ok]
            todo, tries = todo[reject], tries[reject] + 1
            if tries.size and tries.max() >= max_attempts:
                k = todo[np.argmax(tries)]
                raise ParameterError(
                    f"random_placement: a particle of diameter {2 * r_sorted[k]:.4g} m found "
                    f"no free place in {max_attempts} attempts ({todo.size} of {d.size} "
                    f"particles unplaced): phi0={phi0!r} is too high for random insertion "
                    f"in this box; lower phi0")
        # the finished class becomes one tree, searched by all smaller classes
        frozen.append(placed.merged())

    positions = np.empty_like(pos_sorted)
    positions[order] = pos_sorted
    positions[:, 2] += z_floor_m
    return positions, H


def _checked_diameters(diameters_m, lx_m, ly_m, phi0, max_attempts):
    """The diameters as a 1-d array; ParameterError naming a bad argument."""
    d = np.asarray(diameters_m, dtype=float)
    if d.ndim != 1 or d.size == 0:
        raise ParameterError(f"diameters_m must be a non-empty 1-d array, got shape {d.shape}")
    if not (np.all(np.isfinite(d)) and np.all(d > 0)):
        raise ParameterError("diameters_m must be finite and > 0")
    if not (np.isfinite(phi0) and 0.0 < phi0 <= PHI0_MAX):
        raise ParameterError(
            f"phi0={phi0!r} is impossible for random sequential insertion: it must lie in "
            f"(0, {PHI0_MAX}] (equal spheres jam at about 0.38; the protocol uses 0.2)")
    d_max = float(d.max())
    for name, val in (("lx_m", lx_m), ("ly_m", ly_m)):
        if not (np.isfinite(val) and val > d_max):
            raise ParameterError(f"{name}={val!r} must exceed the largest diameter "
                                 f"{d_max!r} m (a sphere would overlap its periodic image)")
    if int(max_attempts) != max_attempts or max_attempts < 1:
        raise ParameterError(f"max_attempts={max_attempts!r} must be a positive integer")
    return d


def _fill_height(d, lx, ly, phi0):
    """Height H of the slab the spheres fill at solid fraction phi0, m."""
    volume = math.pi / 6.0 * float(np.sum(d**3))
    H = volume / (lx * ly * phi0)
    if H < float(d.max()):
        raise ParameterError(
            f"phi0={phi0!r} gives a fill height H={H:.4g} m below the largest diameter "
            f"{float(d.max()):.4g} m; lower phi0 or use a smaller box / more particles")
    return H


def _propose(rng, r, boxsize, H, trees):
    """One round of proposals for the spheres of radii ``r``: uniform centres in the slab,
    and which of them are rejected (overlapping a placed sphere or, the later of two, each
    other)."""
    lx, ly, _ = boxsize
    cand = np.column_stack((rng.uniform(0.0, lx, r.size), rng.uniform(0.0, ly, r.size),
                            rng.uniform(r, H - r)))
    cand[:, 0] = _wrap(cand[:, 0], lx)
    cand[:, 1] = _wrap(cand[:, 1], ly)
    rmax_c = float(r.max())
    tree_c = cKDTree(cand, boxsize=boxsize)
    bad = _overlaps_any(tree_c, r, rmax_c, trees)
    # conflicts among this round's proposals: the later (smaller) one yields
    sdm = tree_c.sparse_distance_matrix(tree_c, 2 * rmax_c * (1 + _TOL), output_type="ndarray")
    i, j, dist = sdm["i"], sdm["j"], sdm["v"]
    clash = (i < j) & (dist < (r[i] + r[j]) * (1 + _TOL)) & ~bad[i]
    reject = bad.copy()
    reject[j[clash]] = True
    return cand, reject


def check_no_overlaps(positions, radii, lx, ly):
    """Minimum surface gap ``|r_i - r_j| - R_i - R_j`` over all pairs (periodic x, y).

    Negative means overlap.  Pairs are searched per size class (factor 2 in radius) with
    ``cKDTree`` (periodic ``boxsize`` in x and y, z open), widening the search until the
    minimum is certain; O(N log N).

    Parameters
    ----------
    positions : array_like, shape (N, 3)
        Centres, m (x, y are wrapped into the box).
    radii : array_like, shape (N,)
        Radii, m.
    lx, ly : float
        Periodic box lengths, m.

    Returns
    -------
    float
        The minimum gap, m (``inf`` for fewer than two particles).
    """
    pos = np.array(positions, dtype=float)
    rad = np.asarray(radii, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or rad.shape != (pos.shape[0],):
        raise ParameterError(f"positions must be (N, 3) and radii (N,), got {pos.shape}, "
                             f"{rad.shape}")
    if rad.size < 2:
        return math.inf
    pos[:, 0] = _wrap(pos[:, 0], lx)
    pos[:, 1] = _wrap(pos[:, 1], ly)
    boxsize = (float(lx), float(ly), 0.0)
    cls = _size_classes(rad)
    groups = []
    for c in np.unique(cls):
        sel = cls == c
        groups.append((cKDTree(pos[sel], boxsize=boxsize), rad[sel], float(rad[sel].max())))
    extent = max(lx, ly, float(np.ptp(pos[:, 2]))) + 2 * float(rad.max())
    g = float(rad.min())
    while True:
        best = math.inf
        for a in range(len(groups)):
            ta, ra, ma = groups[a]
            for b in range(a, len(groups)):
                tb, rb, mb = groups[b]
                sdm = ta.sparse_distance_matrix(tb, ma + mb + g, output_type="ndarray")
                i, j, dist = sdm["i"], sdm["j"], sdm["v"]
                if a == b:
                    keep = i < j
                    i, j, dist = i[keep], j[keep], dist[keep]
                if dist.size:
                    best = min(best, float(np.min(dist - ra[i] - rb[j])))
        if best <= g or g > extent:
            return best
        g *= 4.0
