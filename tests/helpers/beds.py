"""Beds, dumps and tables written for a test: a simple cubic lattice of touching spheres,
a layer with visitors, LAMMPS dump frames, a laser-diffraction PSD export."""
from __future__ import annotations

import math

import numpy as np

PI6 = math.pi / 6.0


def sc_lattice(m=4, layers=10, a=2e-5):
    """Simple cubic lattice of touching spheres (diameter a) on the floor z = 0.

    Centres at ((i+1/2) a, (j+1/2) a, (k+1/2) a); box m a x m a; the top of the highest
    sphere is at layers * a.  Each layer holds m^2 spheres: solid fraction pi/6 per
    thickness a, areal solid volume (pi/6) a per unit area.
    """
    i, j, k = np.meshgrid(np.arange(m), np.arange(m), np.arange(layers), indexing="ij")
    pos = (np.stack([i, j, k], axis=-1).reshape(-1, 3) + 0.5) * a
    return pos, np.full(len(pos), a / 2), m * a


def write_dump(path, pos, rad, step, box, cols=("x", "radius", "id", "z", "type", "y"),
               mode="w", n_write=None, ids=None):
    n = len(rad)
    ids = np.arange(1, n + 1) if ids is None else ids
    values = {"id": ids, "type": np.ones(n, int), "radius": rad,
              "x": pos[:, 0], "y": pos[:, 1], "z": pos[:, 2]}
    with open(path, mode) as fh:
        fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n")
        fh.write("ITEM: BOX BOUNDS pp pp fm\n")
        for lo, hi in box:
            fh.write(f"{lo!r} {hi!r}\n")
        fh.write("ITEM: ATOMS " + " ".join(cols) + "\n")
        for k in range(n if n_write is None else n_write):
            fh.write(" ".join(repr(float(values[c][k])) if c not in ("id", "type")
                              else str(int(values[c][k])) for c in cols) + "\n")


def bed_with_visitors(R=1e-5):
    """A 4 x 4 simple-cubic layer of touching spheres (radius R, box 8 R) on the floor, plus:
    A resting in the hollow above (2R, 2R); E resting in the hollow across the periodic
    corner (0, 0); D resting above (4R, 4R) with C, a small loose sphere caged under it
    (touching nothing: |(4R,4R,R) - (3R,3R,R)| = 1.41 R > 1.2 R); B floating at 10 R."""
    pos, rad, L = sc_lattice(m=4, layers=1, a=2 * R)
    hollow = R + math.sqrt(2.0) * R    # sphere on four touching spheres of its size
    extra = np.array([[2 * R, 2 * R, hollow], [6 * R, 6 * R, 10 * R], [4 * R, 4 * R, R],
                      [4 * R, 4 * R, hollow], [0.0, 0.0, hollow]])
    pos = np.vstack([pos, extra])
    rad = np.concatenate([rad, [R, R, 0.2 * R, R, R]])
    return pos, rad, L, hollow


def write_psd_csv(path, d, Q, column="Q3"):
    with open(path, "w") as fh:
        fh.write("# laser diffraction export\n# volume distribution\n")
        fh.write(f"d_um,{column},comment\n")
        for x, y in zip(d, Q):
            fh.write(f"{float(x)!r},{float(y)!r},ok\n")
