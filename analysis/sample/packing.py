"""Packing fraction of a settled bed (STUDY.md Eq. 11) and LAMMPS dump reading.

Two estimates are provided for a bed of spheres on a floor, periodic in x and y:

* :func:`packing_fraction` -- Eq. 11 of the study: the *whole* volume (4/3) pi R^3 of every
  particle whose centre lies in the open slab ``H_l < z < H_u`` divided by the slab volume
  ``Lx Ly (H_u - H_l)``, with ``(H_l, H_u) = window * z_max``.  Spheres cut by the slab
  faces are counted fully or not at all, so the estimate fluctuates by about
  (particle diameter / slab height) around the true value;
* :func:`packing_fraction_exact` -- the volume of each sphere actually inside the slab
  (spherical-segment formula), which is the exact solid fraction of the slab.

Conventions (documented choices):

* heights are measured from the floor ``z_floor_m``; ``z_max`` is the top of the highest
  sphere, ``max(z_i + R_i)`` ("height of the highest particle"), so
  ``H = z_floor + w (z_max - z_floor)`` for a window fraction ``w``;
* the lateral statistics use ``n_sub x n_sub`` equal sub-boxes (2 x 2 = the 4 boxes
  of the study, obtained by halving Lx and Ly); a particle belongs to the sub-box of its
  centre after wrapping x, y into ``[0, L)``;
* ``phi_std`` is the sample standard deviation over the sub-boxes (``ddof=1``; NaN for
  a single box); ``phi_mean`` is their mean, which equals the whole-box value because the
  sub-boxes have equal areas.

Everything is O(N); units SI (metres).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from analysis.errors import ParameterError, plain


def _prepare(positions_m, radii_m, lx_m, ly_m, window, n_sub, z_floor_m):
    pos = np.asarray(positions_m, dtype=float)
    rad = np.asarray(radii_m, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ParameterError(f"positions_m must have shape (N, 3), got {pos.shape}")
    if rad.shape != (pos.shape[0],):
        raise ParameterError(f"radii_m must have shape ({pos.shape[0]},), got {rad.shape}")
    if pos.shape[0] == 0:
        raise ParameterError("no particles: the packing fraction is undefined")
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rad)) and np.all(rad > 0)):
        raise ParameterError("positions_m must be finite and radii_m finite and > 0")
    for name, val in (("lx_m", lx_m), ("ly_m", ly_m)):
        if not (np.isfinite(val) and val > 0):
            raise ParameterError(f"{name}={plain(val)!r} must be > 0")
    w_lo, w_hi = (float(w) for w in window)
    if not 0.0 <= w_lo < w_hi <= 1.0:
        raise ParameterError(f"window={tuple(window)!r} must satisfy 0 <= lower < upper <= 1")
    if int(n_sub) != n_sub or n_sub < 1:
        raise ParameterError(f"n_sub={n_sub!r} must be a positive integer")
    n_sub = int(n_sub)
    z_top = float(np.max(pos[:, 2] + rad))
    height = z_top - z_floor_m
    if not height > 0:
        raise ParameterError(f"all particles lie below the floor z_floor_m={plain(z_floor_m)!r}")
    h_lo = z_floor_m + w_lo * height
    h_hi = z_floor_m + w_hi * height
    # sub-box of each centre (periodic wrap into [0, L))
    ix = np.floor(np.mod(pos[:, 0], lx_m) / (lx_m / n_sub)).astype(np.int64)
    iy = np.floor(np.mod(pos[:, 1], ly_m) / (ly_m / n_sub)).astype(np.int64)
    box = np.clip(ix, 0, n_sub - 1) * n_sub + np.clip(iy, 0, n_sub - 1)
    return pos, rad, n_sub, z_top, h_lo, h_hi, box


def _result(vol, box, n_sub, lx_m, ly_m, z_top, h_lo, h_hi, n_in):
    slab = lx_m * ly_m * (h_hi - h_lo)
    per_box = np.bincount(box, weights=vol, minlength=n_sub * n_sub)
    phi_boxes = (per_box / (slab / (n_sub * n_sub))).reshape(n_sub, n_sub)
    return {
        "phi_mean": float(phi_boxes.mean()),
        "phi_std": float(phi_boxes.std(ddof=1)) if n_sub > 1 else math.nan,
        "phi_boxes": phi_boxes,
        "phi_total": float(vol.sum() / slab),
        "z_max_m": z_top,
        "h_lower_m": h_lo,
        "h_upper_m": h_hi,
        "n_in_window": int(n_in),
    }


def packing_fraction(positions_m, radii_m, lx_m, ly_m, window=(0.3, 0.7), n_sub=2,
                     z_floor_m=0.0) -> dict:
    """Packing fraction by STUDY.md Eq. 11 (whole spheres with centre in the slab).

    Parameters
    ----------
    positions_m : array_like, shape (N, 3)
        Sphere centres, m (x, y may lie outside ``[0, L)``; they are wrapped).
    radii_m : array_like, shape (N,)
        Sphere radii, m.
    lx_m, ly_m : float
        Periodic box lengths in x and y, m.
    window : (float, float)
        ``(H_l, H_u)`` as fractions of the bed height ``z_max - z_floor``.
    n_sub : int
        Number of sub-boxes along x and along y (``n_sub**2`` boxes).
    z_floor_m : float
        Height of the floor, m.

    Returns
    -------
    dict
        ``phi_mean`` (mean over the sub-boxes), ``phi_std`` (sample std, ddof=1),
        ``phi_boxes`` (ndarray (n_sub, n_sub), index [ix, iy]), ``phi_total`` (whole box),
        ``z_max_m`` (top of the highest sphere), ``h_lower_m``, ``h_upper_m`` (slab,
        absolute z), ``n_in_window`` (particles with centre in the slab).
    """
    pos, rad, n_sub, z_top, h_lo, h_hi, box = _prepare(
        positions_m, radii_m, lx_m, ly_m, window, n_sub, z_floor_m)
    inside = (pos[:, 2] > h_lo) & (pos[:, 2] < h_hi)
    vol = np.where(inside, (4.0 / 3.0) * math.pi * rad**3, 0.0)
    return _result(vol, box, n_sub, lx_m, ly_m, z_top, h_lo, h_hi, inside.sum())


def sphere_slab_volume(z_c, r, z_lo, z_hi):
    """Volume of spheres (centre height ``z_c``, radius ``r``) between ``z_lo < z < z_hi``.

    ``V = pi [R^2 t - t^3/3]`` evaluated between ``t = clip(z_lo - z_c)`` and
    ``clip(z_hi - z_c)`` (clipped to ``[-R, R]``): the spherical-segment formula.

    Parameters
    ----------
    z_c, r : array_like, shape (N,)
        Centre heights and radii, m.
    z_lo, z_hi : float
        Slab faces, m.

    Returns
    -------
    ndarray, shape (N,)
        Volumes, m^3.
    """
    z_c = np.asarray(z_c, dtype=float)
    r = np.asarray(r, dtype=float)
    t_lo = np.clip(z_lo - z_c, -r, r)
    t_hi = np.clip(z_hi - z_c, -r, r)
    return math.pi * (r * r * (t_hi - t_lo) - (t_hi**3 - t_lo**3) / 3.0)


def packing_fraction_exact(positions_m, radii_m, lx_m, ly_m, window=(0.3, 0.7), n_sub=2,
                           z_floor_m=0.0) -> dict:
    """Exact solid fraction of the Eq. 11 slab (sphere parts inside the slab).

    Same parameters and slab as :func:`packing_fraction`; each sphere contributes the
    volume of its part between ``H_l`` and ``H_u``.  The whole-box value ``phi_total``
    (= ``phi_mean``) is exact for a periodic box; per sub-box, a sphere's slab volume is
    assigned to the sub-box of its centre (its lateral overhang is not split).

    Returns
    -------
    dict
        Keys as :func:`packing_fraction`; ``n_in_window`` counts the spheres that
        intersect the slab.
    """
    pos, rad, n_sub, z_top, h_lo, h_hi, box = _prepare(
        positions_m, radii_m, lx_m, ly_m, window, n_sub, z_floor_m)
    vol = sphere_slab_volume(pos[:, 2], rad, h_lo, h_hi)
    return _result(vol, box, n_sub, lx_m, ly_m, z_top, h_lo, h_hi, np.count_nonzero(vol > 0))


# ---------------------------------------------------------------------------
# The bed: particles in flight, floor contacts, a hovering cake
# ---------------------------------------------------------------------------
def airborne_mask(positions_m, radii_m, lx_m, ly_m, z_floor_m=0.0, contact_tol=1e-3):
    """Particles in flight above the bed, which a relaxed packing must not have.

    Particles touching (surface gap ``|r_i - r_j| - R_i - R_j <= contact_tol * min(R_i,
    R_j)``, adhesive overlaps included) form clusters; the bed is the largest cluster (by
    volume, :func:`bed_lift`).  A cluster other than the bed is airborne when it touches
    neither the bed nor the floor (``z_i - R_i - z_floor <= contact_tol * R_i``) and
    nothing of another cluster lies above any of its members: no sphere j with ``z_j >
    z_i`` whose horizontal distance (minimum image in x, y) is below ``R_i + R_j``.  The
    second condition keeps rattlers, loose particles or clusters caged *inside* the bed,
    out of the mask: what has something above it cannot leave.  So a particle bouncing on
    the surface, or thrown out of it, is airborne, and so is a doublet or a small cluster
    that formed in flight (adhesive particles released at a speed collide above the bed
    and stick); the Eq. 11 window, set by the highest particle, would be stretched by it.

    Parameters
    ----------
    positions_m : (N, 3) array, centres (m); x, y are wrapped into the periodic box.
    radii_m : (N,) array (m).
    lx_m, ly_m : periodic box lengths (m).
    z_floor_m : floor height (m).
    contact_tol : touching tolerance, as a fraction of the smaller radius.

    Returns
    -------
    (N,) bool array, True for airborne particles.  O(N) neighbour work (k-d trees).
    """
    pos, r, box_xy = _wrapped(positions_m, radii_m, lx_m, ly_m)
    if r.size == 0:
        return np.zeros(0, dtype=bool)
    return _airborne(pos, r, box_xy, z_floor_m, contact_tol, _touching_pairs(pos, r, box_xy, contact_tol))


# the all-pairs searches without SciPy (YADE's system Python may lack it) take this many
# rows at a time: O(N^2) work, fine for the few thousand particles of a quick bed
_FALLBACK_CHUNK = 512


def _wrapped(positions_m, radii_m, lx_m, ly_m):
    """(N, 3) centres with x, y wrapped into [0, L), (N,) radii, and the box (2,), all in m."""
    pos = np.asarray(positions_m, dtype=float).reshape(-1, 3).copy()
    r = np.asarray(radii_m, dtype=float).reshape(-1)
    box_xy = np.array([lx_m, ly_m], dtype=float)
    pos[:, :2] = np.mod(pos[:, :2], box_xy)
    pos[:, :2][pos[:, :2] >= box_xy] = 0.0    # mod can round up to L
    return pos, r, box_xy


def _min_image(d_xy, box_xy):
    """Minimum-image (…, 2) displacements in x, y of a periodic box (m)."""
    return d_xy - box_xy * np.round(d_xy / box_xy)


def _airborne(pos, r, box_xy, z_floor_m, contact_tol, pairs):
    """:func:`airborne_mask` on wrapped positions, given the touching ``pairs`` (i, j)."""
    label = _clusters(r.size, pairs)
    volume = np.bincount(label, weights=r ** 3, minlength=r.size)
    bed = np.argmax(volume)
    grounded = np.zeros(r.size, dtype=bool)    # per cluster label: touches the floor
    grounded[label[floor_contacts(pos, r, z_floor_m, contact_tol)]] = True
    # a lone sphere is never the bed: with no contact at all, every sphere may fly
    bed_members = np.count_nonzero(label == bed)
    loose = np.flatnonzero(~grounded[label] & ((label != bed) | (bed_members == 1)))
    airborne = np.zeros(r.size, dtype=bool)
    if loose.size:
        covered = np.zeros(r.size, dtype=bool)    # per cluster label: something lies above it
        covered[label[loose[_covered(pos, r, box_xy, loose, label)]]] = True
        airborne[loose] = ~covered[label[loose]]
    return airborne


def _clusters(n, pairs):
    """(n,) cluster labels of spheres connected by the touching ``pairs`` (i, j), both
    orders: label propagation with pointer jumping (no SciPy needed)."""
    i, j = pairs
    label = np.arange(n)
    while True:
        new = label.copy()
        np.minimum.at(new, i, label[j])
        new = new[new]
        if np.array_equal(new, label):
            return label
        label = new


def _covered(pos, r, box_xy, idx, label):
    """For each particle k of ``idx``: is there a sphere j of another cluster (``label``,
    (N,)) above it (z_j > z_k) within horizontal reach, |x_j - x_k|_xy < R_j + R_k (minimum
    image)?  A column search in x, y (k-d tree when SciPy is there, else all pairs,
    _FALLBACK_CHUNK rows at a time)."""
    try:
        from scipy.spatial import cKDTree
    except ImportError:
        out = np.zeros(idx.size, dtype=bool)
        for lo in range(0, idx.size, _FALLBACK_CHUNK):
            k = idx[lo:lo + _FALLBACK_CHUNK]
            h2 = (_min_image(pos[None, :, :2] - pos[k, None, :2], box_xy) ** 2).sum(axis=2)
            # excludes k itself and its own cluster
            above = (pos[None, :, 2] > pos[k, None, 2]) & (label[None, :] != label[k, None])
            out[lo:lo + k.size] = np.any(above & (h2 < (r[k, None] + r[None, :]) ** 2), axis=1)
        return out
    tree_xy = cKDTree(pos[:, :2], boxsize=box_xy)
    out = np.zeros(idx.size, dtype=bool)
    hits = tree_xy.query_ball_point(pos[idx, :2], r[idx] + float(r.max()))
    for m, (k, col) in enumerate(zip(idx, hits)):
        col = np.asarray(col, dtype=np.int64)
        col = col[(pos[col, 2] > pos[k, 2]) & (label[col] != label[k])]
        h2 = (_min_image(pos[col, :2] - pos[k, :2], box_xy) ** 2).sum(axis=1)
        out[m] = bool(np.any(h2 < (r[col] + r[k]) ** 2))
    return out


def _touching_pairs(pos, r, box_xy, contact_tol):
    """Pairs (i, j), i != j, both orders, whose surface gap is at most ``contact_tol *
    min(R_i, R_j)`` (minimum image in x, y; no wrap in z).  k-d tree candidates within
    R_i + R_max when SciPy is there, else every pair, _FALLBACK_CHUNK rows at a time."""
    n = r.size

    def touching(i, j):
        keep = i != j
        i, j = i[keep], j[keep]
        dxy = _min_image(pos[j, :2] - pos[i, :2], box_xy)
        gap = np.sqrt((dxy ** 2).sum(axis=1) + (pos[j, 2] - pos[i, 2]) ** 2) - r[i] - r[j]
        touch = gap <= contact_tol * np.minimum(r[i], r[j])
        return i[touch], j[touch]

    try:
        from scipy.spatial import cKDTree
    except ImportError:    # YADE's system Python may lack SciPy
        pairs = [touching(*(a.ravel() for a in np.meshgrid(np.arange(lo, min(n, lo + _FALLBACK_CHUNK)),
                                                          np.arange(n), indexing="ij")))
                 for lo in range(0, n, _FALLBACK_CHUNK)]
        return np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])
    r_max = float(r.max())
    reach = 2.0 * r_max * (1.0 + contact_tol)
    z = pos[:, 2] - pos[:, 2].min()
    lz = 2.0 * (float(z.max()) + 2.0 * reach) + 1.0e-12    # no wrap in z: twice the span
    tree = cKDTree(np.column_stack([pos[:, :2], z]), boxsize=[box_xy[0], box_xy[1], lz])
    hits = tree.query_ball_point(np.column_stack([pos[:, :2], z]), r + r_max * (1.0 + contact_tol))
    counts = np.fromiter((len(h) for h in hits), dtype=np.int64, count=n)
    return touching(np.repeat(np.arange(n), counts),
                    np.fromiter((k for h in hits for k in h), dtype=np.int64, count=int(counts.sum())))


def bed_lift(positions_m, radii_m, lx_m, ly_m, z_floor_m=0.0, contact_tol=1e-3):
    """Height (m) at which the bed hovers above the floor, 0 when it rests on it.

    The bed is the largest cluster (by volume) of spheres connected by contacts
    (surface gap ``<= contact_tol * min(R_i, R_j)``, adhesive overlaps included).  Its lift
    is the smallest gap ``z_i - R_i - z_floor`` of its members, or 0 if one of them
    touches the floor (:func:`floor_contacts`).  An adhesive bed is a rigid cake: on the
    non-adhesive floor of STUDY.md (item 5), where e(v) -> 1 as v -> 0 (Eq. 2), it can hop
    as a whole long after its packing has frozen (docs/notes/2026-12-17-hopping-cake.md).

    Parameters
    ----------
    positions_m : (N, 3) array, centres (m); x, y periodic.
    radii_m : (N,) array (m).
    lx_m, ly_m : periodic box lengths (m).
    z_floor_m : floor height (m).
    contact_tol : touching tolerance, as a fraction of the smaller radius.

    Returns
    -------
    float, >= 0 (m).
    """
    pos, r, box_xy = _wrapped(positions_m, radii_m, lx_m, ly_m)
    if r.size == 0:
        return 0.0
    return _bed_lift(pos, r, z_floor_m, contact_tol, _touching_pairs(pos, r, box_xy, contact_tol))


def _bed_lift(pos, r, z_floor_m, contact_tol, pairs):
    """:func:`bed_lift` on wrapped positions, given the touching ``pairs`` (i, j)."""
    label = _clusters(r.size, pairs)
    volume = np.bincount(label, weights=r ** 3, minlength=r.size)
    cake = label == np.argmax(volume)
    if np.any(floor_contacts(pos[cake], r[cake], z_floor_m, contact_tol)):
        return 0.0
    return float(np.min(pos[cake, 2] - r[cake] - z_floor_m))


def bed_packing(positions_m, radii_m, lx_m, ly_m, window=(0.3, 0.7), n_sub=2, z_floor_m=0.0,
                exclude_airborne=True, bed_frame=True, with_contacts=False):
    """Eq. 11 and exact-slab packing fractions of the *bed*: particles in flight
    (:func:`airborne_mask`) are not part of the packing and are left out, so that one
    particle bouncing on the surface does not set z_max and stretch the window.

    With ``bed_frame`` (default) heights are measured from the bed's own bottom: a bed
    that hovers ``bed_lift_m`` above the floor (:func:`bed_lift`, a rigid adhesive cake
    caught in mid-hop) is measured as if it rested on it.  A resting bed (lift 0) is
    measured as it is.

    Returns
    -------
    dict
        ``eq11``, ``exact`` (the dicts of :func:`packing_fraction` and
        :func:`packing_fraction_exact` over the bed), ``n_airborne``,
        ``z_top_all_m`` (top of the highest particle, airborne ones included, in the
        floor's frame), ``n_floor_contacts`` (:func:`floor_contacts`), ``bed_lift_m``
        and ``n_contacts`` (touching sphere pairs); with ``with_contacts`` also
        ``contact_pairs``, the (M, 2) array of :func:`contact_pairs`.
    """
    pos, rad = _prepare(positions_m, radii_m, lx_m, ly_m, window, n_sub, z_floor_m)[:2]    # validates
    # one contact search serves both the airborne test and the bed's lift
    wrapped, _, box_xy = _wrapped(pos, rad, lx_m, ly_m)
    tol = 1e-3    # the default contact tolerance of airborne_mask and bed_lift
    pairs = _touching_pairs(wrapped, rad, box_xy, tol)
    bed = (~_airborne(wrapped, rad, box_xy, z_floor_m, tol, pairs) if exclude_airborne
           else np.ones(rad.size, dtype=bool))
    lift = _bed_lift(wrapped, rad, z_floor_m, tol, pairs) if bed_frame else 0.0
    floor_pos = pos
    if lift > 0.0:
        # heights from the bed's own bottom: lower it onto the floor, except what lies below
        # it (fines on the floor under a hopping cake), which is lowered by its own gap
        pos = pos.copy()
        on_floor = floor_contacts(pos, rad, z_floor_m)
        pos[~on_floor, 2] -= np.minimum(lift, pos[~on_floor, 2] - rad[~on_floor] - z_floor_m)
    kw = {"window": window, "n_sub": n_sub, "z_floor_m": z_floor_m}
    return {
        "bed_lift_m": lift,
        "eq11": packing_fraction(pos[bed], rad[bed], lx_m, ly_m, **kw),
        "exact": packing_fraction_exact(pos[bed], rad[bed], lx_m, ly_m, **kw),
        "n_airborne": int(rad.size - bed.sum()),
        "z_top_all_m": float((floor_pos[:, 2] + rad).max()),
        "n_floor_contacts": int(floor_contacts(floor_pos, rad, z_floor_m=z_floor_m).sum()),
        "n_contacts": int(np.count_nonzero(pairs[0] < pairs[1])),
        **({"contact_pairs": _ordered_pairs(pairs)} if with_contacts else {}),
    }


def contact_pairs(positions_m, radii_m, lx_m, ly_m, contact_tol=1e-3):
    """The contact network: every pair of spheres whose surface gap is at most
    ``contact_tol * min(R_i, R_j)`` (the touching test of :func:`airborne_mask`; adhesive
    overlaps included; minimum image in x, y).

    Parameters
    ----------
    positions_m : (N, 3) array, centres (m); x, y periodic.  Row k is particle k: keep one
        order (e.g. by atom ID) to compare networks of one packing at two times.
    radii_m : (N,) array (m).
    lx_m, ly_m : periodic box lengths (m).
    contact_tol : touching tolerance, as a fraction of the smaller radius.

    Returns
    -------
    (M, 2) int64 array of pairs (i, j), i < j, rows in lexicographic order.
    """
    pos, r, box_xy = _wrapped(positions_m, radii_m, lx_m, ly_m)
    if r.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    return _ordered_pairs(_touching_pairs(pos, r, box_xy, contact_tol))


def _ordered_pairs(pairs):
    i, j = (np.asarray(a, dtype=np.int64) for a in pairs)
    keep = i < j
    out = np.column_stack([i[keep], j[keep]])
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def contact_changes(pairs_a, pairs_b) -> int:
    """Contacts made or broken between two contact networks of the same particles: the
    size of the symmetric difference of two (M, 2) pair lists of :func:`contact_pairs`.
    A packing whose network does not change has not rearranged, whatever its rigid
    motion (a hopping cake, docs/notes/2026-12-17-hopping-cake.md) or its elastic vibration."""
    return sum(_made_broken(pairs_a, pairs_b))


def _made_broken(pairs_a, pairs_b) -> tuple[int, int]:
    """(contacts in b and not in a, contacts in a and not in b) of two (M, 2) pair lists."""
    a = {tuple(p) for p in np.asarray(pairs_a, dtype=np.int64).reshape(-1, 2).tolist()}
    b = {tuple(p) for p in np.asarray(pairs_b, dtype=np.int64).reshape(-1, 2).tolist()}
    return len(b - a), len(a - b)


def floor_contacts(positions_m, radii_m, z_floor_m=0.0, contact_tol=1e-3):
    """Particles touching the floor: surface gap ``z_i - R_i - z_floor <= contact_tol * R_i``.

    The tolerance is the one :func:`airborne_mask` uses for contacts.  An adhesive bed on
    the non-adhesive floor (STUDY.md, item 5) can rest on a handful of such contacts,
    where a cohesionless one rests on a full layer; with no rolling resistance in the
    law the whole bed can then roll on them (docs/notes/2026-12-17-hopping-cake.md).

    Parameters
    ----------
    positions_m : (N, 3) array, centres (m).
    radii_m : (N,) array (m).
    z_floor_m : floor height (m).
    contact_tol : touching tolerance, as a fraction of the radius.

    Returns
    -------
    (N,) bool array, True for particles on the floor.
    """
    z = np.asarray(positions_m, dtype=float).reshape(-1, 3)[:, 2]
    r = np.asarray(radii_m, dtype=float).reshape(-1)
    return z - r - z_floor_m <= contact_tol * r


# ---------------------------------------------------------------------------
# LAMMPS text dumps
# ---------------------------------------------------------------------------
def read_lammps_dump(path: str | Path) -> dict:
    """Read the last complete frame of a LAMMPS text dump (``dump ... custom ...``).

    The ``ITEM: ATOMS`` header names the columns (any order); required are ``id``,
    ``radius`` or ``diameter``, and positions as ``x y z``, unwrapped ``xu yu zu`` or
    scaled ``xs ys zs``.  Orthogonal boxes only.  Values are taken in the dump's units,
    i.e. metres for ``units si``.  A trailing frame that is still being written
    (fewer atom lines than announced) is skipped.

    Returns
    -------
    dict
        ``positions`` ndarray (N, 3), ``radii`` (N,), ``ids`` (N,) int, ``types`` (N,) int
        or None, sorted by id; ``box`` dict with ``xlo, xhi, ylo, yhi, zlo, zhi, lx, ly,
        lz, boundary``; ``step`` int.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path}: cannot read dump ({exc})") from None
    starts = [k for k, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise ParameterError(f"{path}: not a LAMMPS text dump (no 'ITEM: TIMESTEP' line)")
    last_error = None
    for start in reversed(starts):
        try:
            return _parse_frame(path, lines, start)
        except _IncompleteFrame as exc:
            last_error = exc
    raise ParameterError(f"{path}: no complete frame ({last_error})")


class _IncompleteFrame(Exception):
    pass


def _parse_frame(path, lines, k):
    def need(j, prefix):
        if j >= len(lines):
            raise _IncompleteFrame(f"line {j + 1}: file ends before '{prefix}'")
        if not lines[j].startswith(prefix):
            raise ParameterError(f"{path}: line {j + 1}: expected '{prefix}', got "
                                 f"{lines[j][:60]!r}")

    try:
        need(k + 1, "")
        step = int(lines[k + 1].split()[0])
        need(k + 2, "ITEM: NUMBER OF ATOMS")
        need(k + 3, "")
        n = int(lines[k + 3].split()[0])
        need(k + 4, "ITEM: BOX BOUNDS")
        header = lines[k + 4].split()[3:]
        if any(t in ("xy", "xz", "yz") for t in header):
            raise ParameterError(f"{path}: line {k + 5}: triclinic boxes are not supported")
        need(k + 7, "")
        bounds = [[float(v) for v in lines[k + 5 + j].split()[:2]] for j in range(3)]
        need(k + 8, "ITEM: ATOMS")
    except (ValueError, IndexError) as exc:
        raise ParameterError(f"{path}: malformed frame header near line {k + 1} ({exc})") \
            from None
    cols = lines[k + 8].split()[2:]
    first = k + 9
    if first + n > len(lines):
        raise _IncompleteFrame(f"frame at step {step} has {len(lines) - first} of {n} atoms")
    try:
        data = np.array(" ".join(lines[first:first + n]).split(), dtype=float)
        data = data.reshape(n, len(cols))
    except ValueError:
        if first + n == len(lines):  # last frame, last line still being written
            raise _IncompleteFrame(f"frame at step {step} ends in a partial line") from None
        raise ParameterError(f"{path}: atom lines {first + 1}-{first + n} of step {step} do "
                             f"not hold {len(cols)} numbers each") from None
    col = {c: j for j, c in enumerate(cols)}
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = bounds
    lengths = np.array([xhi - xlo, yhi - ylo, zhi - zlo])
    origin = np.array([xlo, ylo, zlo])
    for names, scaled in ((("x", "y", "z"), False), (("xu", "yu", "zu"), False),
                          (("xs", "ys", "zs"), True)):
        if all(c in col for c in names):
            pos = data[:, [col[c] for c in names]]
            if scaled:
                pos = origin + pos * lengths
            break
    else:
        raise ParameterError(f"{path}: line {k + 9}: ATOMS columns {cols} lack positions "
                             f"(x y z, xu yu zu or xs ys zs)")
    if "radius" in col:
        radii = data[:, col["radius"]]
    elif "diameter" in col:
        radii = 0.5 * data[:, col["diameter"]]
    else:
        raise ParameterError(f"{path}: line {k + 9}: ATOMS columns {cols} lack 'radius' "
                             f"or 'diameter'")
    if "id" not in col:
        raise ParameterError(f"{path}: line {k + 9}: ATOMS columns {cols} lack 'id'")
    ids = data[:, col["id"]].astype(np.int64)
    types = data[:, col["type"]].astype(np.int64) if "type" in col else None
    order = np.argsort(ids, kind="stable")
    box = {"xlo": xlo, "xhi": xhi, "ylo": ylo, "yhi": yhi, "zlo": zlo, "zhi": zhi,
           "lx": lengths[0], "ly": lengths[1], "lz": lengths[2], "boundary": header}
    return {"positions": pos[order], "radii": radii[order], "ids": ids[order],
            "types": None if types is None else types[order], "box": box, "step": step}


def phi_of_dump(path: str | Path, window=(0.3, 0.7), n_sub=2, z_floor_m=0.0,
                exclude_airborne=True, bed_frame=True) -> dict:
    """Eq. 11 and exact-slab packing fractions of the last frame of a dump.

    x and y are taken relative to the box origin (``xlo``, ``ylo``) and the box lengths
    are the periodic lengths; ``z_floor_m`` is the floor height (the protocol puts it at
    z = 0).  With ``exclude_airborne`` (default) particles in flight are left out, and with
    ``bed_frame`` (default) heights are measured from the bed's bottom (:func:`bed_packing`).

    Returns
    -------
    dict
        ``eq11`` and ``exact`` (the dicts of :func:`packing_fraction` and
        :func:`packing_fraction_exact`), ``n_airborne``, ``z_top_all_m``,
        ``n_floor_contacts``, ``bed_lift_m``, ``step``,
        ``n_particles``, ``box``, ``path``.
    """
    frame = read_lammps_dump(path)
    box = frame["box"]
    pos = frame["positions"] - np.array([box["xlo"], box["ylo"], 0.0])
    bed = bed_packing(pos, frame["radii"], box["lx"], box["ly"], window=window, n_sub=n_sub,
                      z_floor_m=z_floor_m, exclude_airborne=exclude_airborne,
                      bed_frame=bed_frame)
    return {
        **bed,
        "step": frame["step"],
        "n_particles": int(frame["radii"].size),
        "box": box,
        "path": str(path),
    }


def contacts_of_dumps(paths, contact_tol=1e-3) -> list[dict]:
    """The contact network (:func:`contact_pairs`) of the last frame of each LAMMPS dump,
    in the order given, and how it changed from the dump before: the frozen-contacts view
    of a run's ``snapshots/`` (docs/protocol.md).

    Particles are matched by atom ID, so the dumps must hold the same IDs; rigid motion
    and periodic wrapping change no contact.

    Returns
    -------
    list of dict, one per dump: ``path``, ``step``, ``n_particles``, ``n_contacts``, and
    ``made``, ``broken`` (contacts since the dump before; None for the first), and
    ``mean_shift_m`` (3,): mean minimum-image displacement of all particles since the dump
    before (m; None for the first), the motion of a rigid cake (meaningful while it moves
    less than half a box between dumps: displacements are taken as minimum images).
    """
    out, before = [], None
    for path in paths:
        frame = read_lammps_dump(path)
        order = np.argsort(frame["ids"])
        ids = frame["ids"][order]
        box = frame["box"]
        pos = frame["positions"][order] - np.array([box["xlo"], box["ylo"], 0.0])
        net = contact_pairs(pos, frame["radii"][order], box["lx"], box["ly"], contact_tol)
        row = {"path": str(path), "step": frame["step"], "n_particles": int(ids.size),
               "n_contacts": int(len(net)), "made": None, "broken": None, "mean_shift_m": None}
        if before is not None:
            ids0, pos0, net0 = before
            if not np.array_equal(ids0, ids):
                raise ParameterError(f"{path}: its atom IDs differ from those of the dump before")
            # rows are in atom-ID order in both dumps, so index pairs compare by atom ID
            made, broken = _made_broken(net0, net)
            shift = pos - pos0
            box_xy = np.array([box["lx"], box["ly"]])
            shift[:, :2] = _min_image(shift[:, :2], box_xy)
            row.update(made=made, broken=broken, mean_shift_m=shift.mean(axis=0).tolist())
        out.append(row)
        before = (ids, pos, net)
    return out
