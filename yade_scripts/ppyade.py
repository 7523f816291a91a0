"""Shared pieces of the YADE scripts (deposit.py, collision.py, bench.py).

Runs under YADE's Python (Debian's /usr/bin/python3 with NumPy), never the project
venv: nothing here imports lammps or powderpack.  The pure functions (data-file
reader, dump writer, restitution <-> damping ratio) import neither yade, so the
test suite can check them without YADE.

How our set-I law maps onto YADE's Hertz-Mindlin (Ip2_FrictMat_FrictMat_MindlinPhys +
Law2_ScGeom_MindlinPhys_Mindlin), checked in tests/yade_scripts/:

* normal stiffness: YADE's kno = 4/3 E* sqrt(R) with E* = Y/(2(1 - nu^2)) for one
  material is our rho_el (Eq. 4); shear kso = 8 G* sqrt(R) = our 4G/(2 - nu) sqrt(R)
  (Eq. 5) -- identical for sphere-sphere contacts;
* floor: Ig2_Box_Sphere_ScGeom gives refR1 = refR2 = R, i.e. R_eff = R/2, where our
  floor has R_eff = R (R2 -> infinity).  The floor material's Young's modulus is raised
  to Y/(sqrt(2) - 1), which makes YADE's E* sqrt(R_eff) (and G* sqrt(R_eff)) equal to ours;
* damping: YADE's is c = 2 beta sqrt(m* k) with the tangent stiffness k (Thornton 2015),
  so e does not depend on speed or size; ours (Brilliantov) gives e(v) -> 1 as v -> 0.
  beta_n is chosen so that YADE's head-on e equals our default e = 0.9 (here by solving
  YADE's own dimensionless collision ODE, with its clipping of attractive normal force);
  beta_s = beta_n sqrt(k_n/k_s) makes the tangential damping coefficient equal to the
  normal one, as ours is (A_t sqrt(R xi) = (3/2) A_n rho_el sqrt(xi));
* friction mu = 0.5 (tan of the friction angle) for particles and floor; no rolling or
  twisting resistance (includeMoment off); NewtonIntegrator damping 0.
"""
from __future__ import annotations

import math

import numpy as np

from analysis.atomic_write import atomic_open

SQRT2 = math.sqrt(2.0)


# ------------------------------------------------------------ files ----

def read_data_file(path) -> dict:
    """powderpack's particles.data (LAMMPS `Atoms # sphere`: id type diameter density x y z)."""
    with open(path) as fh:
        lines = fh.read().splitlines()
    box = {}
    start = None
    for k, ln in enumerate(lines):
        parts = ln.split()
        if len(parts) == 4 and parts[2] in ("xlo", "ylo", "zlo"):
            box[parts[2][0]] = (float(parts[0]), float(parts[1]))
        if ln.startswith("Atoms"):
            if "sphere" not in ln:
                raise ValueError(f"{path}: 'Atoms # sphere' expected, got {ln!r}")
            start = k + 1
    if start is None or set(box) != {"x", "y", "z"}:
        raise ValueError(f"{path}: no box or no Atoms section")
    rows = [ln.split() for ln in lines[start:] if ln.strip()]
    a = np.array(rows, dtype=float)
    order = np.argsort(a[:, 0], kind="stable")
    a = a[order]
    return {"ids": a[:, 0].astype(int), "diameters": a[:, 2], "densities": a[:, 3],
            "positions": a[:, 4:7], "lx": box["x"][1] - box["x"][0],
            "ly": box["y"][1] - box["y"][0], "zhi": box["z"][1], "origin": (box["x"][0], box["y"][0])}


def write_dump(path, step, lx, ly, zhi, ids, radii, pos, vel):
    """LAMMPS text dump (`id type radius x y z vx vy vz`), as `powderpack run` writes it,
    so analysis.sample.packing.read_lammps_dump / `powderpack phi` measure it unchanged."""
    with atomic_open(path) as fh:
        fh.write(f"ITEM: TIMESTEP\n{int(step)}\nITEM: NUMBER OF ATOMS\n{len(ids)}\n")
        fh.write(f"ITEM: BOX BOUNDS pp pp fm\n0 {lx:.17g}\n0 {ly:.17g}\n0 {zhi:.17g}\n")
        fh.write("ITEM: ATOMS id type radius x y z vx vy vz\n")
        for i, r, x, v in zip(ids, radii, pos, vel):
            fh.write(f"{int(i)} 1 {r:.17g} {x[0]:.17g} {x[1]:.17g} {x[2]:.17g} "
                     f"{v[0]:.17g} {v[1]:.17g} {v[2]:.17g}\n")


# ------------------------------------------------- damping <-> e ----

def restitution_of_beta(beta, h=1e-3):
    """Head-on e of YADE's damped Hertz contact for damping ratios beta (array).

    Dimensionless (x = overlap / L, tau = t / T, chosen so that the impact speed is 1):
    x'' = -max(0, x^1.5 + 2 beta sqrt(1.5) x^0.25 x'), x(0) = 0, x'(0) = 1; the force
    is clipped at zero as in Law2_ScGeom_MindlinPhys_Mindlin without adhesion.  e is
    -x' when x returns to 0.  RK4 at step h (e to 1e-6 at h = 1e-3); e does not depend on
    m, R, E or v."""
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    c = 2.0 * beta * math.sqrt(1.5)

    def acc(x, v):
        xp = np.maximum(x, 0.0)
        return -np.maximum(0.0, xp ** 1.5 + c * xp ** 0.25 * v)

    x = np.zeros_like(beta)
    v = np.ones_like(beta)
    e = np.full_like(beta, np.nan)
    for k in range(int(50.0 / h)):
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v)
        k3x, k3v = v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v)
        k4x, k4v = v + h * k3v, acc(x + h * k3x, v + h * k3v)
        xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        out = np.isnan(e) & (xn <= 0) & (k > 0)
        # x crosses 0 in the last step: linear interpolation of v at x = 0
        f = np.where(out, x / np.where(x - xn == 0, 1, x - xn), 0)
        e = np.where(out, -(v + f * (vn - v)), e)
        x, v = xn, vn
        if k % 200 == 0 and not np.isnan(e).any():
            break
    return e


def beta_for_restitution(e_target: float) -> float:
    """The damping ratio beta_n at which YADE's head-on e is e_target (0 < e <= 1)."""
    if not 0 < e_target <= 1:
        raise ValueError(f"restitution e={e_target!r} must lie in (0, 1]")
    if e_target == 1:
        return 0.0
    # bracket around the linear-spring value -ln e / sqrt(ln^2 e + pi^2)
    lin = -math.log(e_target) / math.hypot(math.log(e_target), math.pi)
    lo, hi = 0.25 * lin, 4.0 * lin
    e_lo, e_hi = restitution_of_beta([lo, hi])
    if not e_lo >= e_target >= e_hi:
        lo, hi = 0.0, 1.0
    for _ in range(3):    # three rounds of a 33-point grid: bracket to ~1e-5 of beta
        grid = np.linspace(lo, hi, 33)
        e = restitution_of_beta(grid)
        k = int(np.searchsorted(-e, -e_target))    # e falls with beta
        lo, hi = grid[max(k - 1, 0)], grid[min(k, len(grid) - 1)]
    e_lo, e_hi = restitution_of_beta([lo, hi])
    return float(lo + (e_lo - e_target) / (e_lo - e_hi) * (hi - lo)) if e_lo != e_hi else float(lo)


def shear_beta_factor(poisson: float) -> float:
    """beta_s / beta_n that makes YADE's tangential damping coefficient 2 beta_s sqrt(m k_s)
    equal the normal one, as in our law: sqrt(k_n/k_s) = sqrt((2 - nu)/(2 (1 - nu)))."""
    return math.sqrt((2.0 - poisson) / (2.0 * (1.0 - poisson)))


def floor_youngs(youngs_pa: float) -> float:
    """Young's modulus of the floor box: with refR1 = refR2 = R (Ig2_Box_Sphere_ScGeom),
    YADE's E* sqrt(R/2) equals our E* sqrt(R) when E_floor = Y/(sqrt(2) - 1)."""
    return youngs_pa / (SQRT2 - 1.0)


# ------------------------------------------------------------ YADE ----

LAWS = ("hm", "hm+dmt")


def law_settings(params: dict, law: str) -> dict:
    """The YADE parameters of a law ('hm': set I, 'hm+dmt': with DMT adhesion)."""
    if law not in LAWS:
        raise ValueError(f"law={law!r}: choose from {LAWS}")
    betan = beta_for_restitution(params["restitution"])
    return {"law": law, "betan": betan, "betas": betan * shear_beta_factor(params["poisson"]),
            "gamma_j_m2": params["surface_energy_j_m2"] if law == "hm+dmt" else 0.0,
            "youngs_floor_pa": floor_youngs(params["youngs_pa"])}


def floor_offset(data: dict) -> float:
    """YADE z of our z = 0: the floor box must lie inside the cell's first period in z,
    so everything is lifted by this (two largest diameters); dumps and Phi subtract it."""
    return 2.0 * float(data["diameters"].max())


FLOOR_TILES = 3    # the floor: 3 x 3 boxes (YADE's periodic collider wants bodies < half the cell)


def build_scene(O, data: dict, params: dict, law: dict, dt: float):
    """Periodic x, y cell of side box_lx_m; a fixed frictional floor whose top is our
    z = 0; spheres in data-file order, so body id k is atom id k+1; the floor's bodies
    follow.  Returns the list of the floor's body ids.

    The floor in YADE 2023.02's periodic cell (each choice tried;
    tests/yade_scripts/test_collision.py checks the one kept): a Wall hangs the
    collider; a body whose bound (size + 2 verletDist) is half the period or more is
    refused (or trips an assertion), or with
    allowBiggerThanPeriod=True is caught only in part of the cell; a box ten periods
    wide caught every sphere, but in a cell whose largest spheres exceeded half the
    period (the flag lets that through too) the collider then missed sphere-sphere
    contacts across the periodic boundary (a resumed run met pairs that had passed into
    each other; which of the two caused it was not separated).  So the floor is
    FLOOR_TILES x FLOOR_TILES boxes, edge to edge,
    each smaller than half the period.  Within a contact radius (~0.03 R) of their seams
    a sphere touches two boxes,
    which then carry its weight together (a stiffer floor there; e is unchanged, since
    YADE's e depends neither on stiffness nor on mass)."""
    from yade import utils
    from yade.wrapper import (Bo1_Box_Aabb, Bo1_Sphere_Aabb, ForceResetter, FrictMat,
                              Ig2_Box_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider,
                              InteractionLoop, Ip2_FrictMat_FrictMat_MindlinPhys,
                              Law2_ScGeom_MindlinPhys_Mindlin, NewtonIntegrator)

    O.reset()
    lx, ly = data["lx"], data["ly"]
    dmax = float(data["diameters"].max())
    z0 = floor_offset(data)
    O.periodic = True
    O.cell.setBox(lx, ly, z0 + 2.0 * data["zhi"] + 4 * dmax)
    fa = math.atan(params["friction"])
    rho = params["density_kg_m3"]
    grain = O.materials.append(FrictMat(young=params["youngs_pa"], poisson=params["poisson"],
                                        frictionAngle=fa, density=rho, label="glass"))
    floor_mat = O.materials.append(FrictMat(young=law["youngs_floor_pa"], poisson=params["poisson"],
                                            frictionAngle=fa, density=rho, label="floor"))
    x0, y0 = data["origin"]
    for d, p in zip(data["diameters"], data["positions"]):
        O.bodies.append(utils.sphere((p[0] - x0, p[1] - y0, p[2] + z0), 0.5 * d, material=grain))
    k = FLOOR_TILES
    half = (0.5 * lx / k, 0.5 * ly / k, 0.25 * z0)
    floor = [O.bodies.append(utils.box(center=((i + 0.5) * lx / k, (j + 0.5) * ly / k, z0 - half[2]),
                                       extents=half, fixed=True, material=floor_mat))
             for i in range(k) for j in range(k)]
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()],
                              verletDist=0.25 * float(data["diameters"].min())),    # YADE's default
        InteractionLoop(
            [Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
            [Ip2_FrictMat_FrictMat_MindlinPhys(betan=law["betan"], betas=law["betas"],
                                               gamma=law["gamma_j_m2"])],
            [Law2_ScGeom_MindlinPhys_Mindlin(includeAdhesion=law["law"] == "hm+dmt",
                                             includeMoment=False)]),
        NewtonIntegrator(gravity=(0, 0, -params["gravity_m_s2"]), damping=0.0),
    ]
    O.dt = dt
    return floor


def missed_contacts(O, pos, rad, lx, ly, tolerance=1e-3) -> list:
    """Pairs of spheres overlapping by more than tolerance x the smaller radius (from the
    positions, periodic in x and y) that YADE has no real interaction for: contacts the
    collider missed.  O(N^2) in NumPy; pos as from sphere_state."""
    n = len(rad)
    real = {(min(i.id1, i.id2), max(i.id1, i.id2)) for i in O.interactions if i.isReal}
    missed = []
    for k in range(n - 1):
        d = pos[k + 1:] - pos[k]
        d[:, 0] -= lx * np.round(d[:, 0] / lx)
        d[:, 1] -= ly * np.round(d[:, 1] / ly)
        gap = np.sqrt((d * d).sum(axis=1)) - rad[k] - rad[k + 1:]
        for j in np.nonzero(gap < -tolerance * np.minimum(rad[k], rad[k + 1:]))[0]:
            if (k, k + 1 + int(j)) not in real:
                missed.append((k, k + 1 + int(j), float(-gap[j])))
    return missed


def floor_contacts_ok(O, floor, cos_min: float = 0.99) -> bool:
    """Every real floor contact pushes (nearly) along z: on a box's top face, or on the
    edge of the neighbouring box within a contact radius of a seam."""
    return all(abs(i.geom.normal[2]) > cos_min for f in floor for i in O.bodies[f].intrs() if i.isReal)


def sphere_state(O, n: int, z0: float = 0.0):
    """positions (wrapped into the cell in x, y; z - z0, i.e. from our floor), velocities,
    angular velocities, radii, masses of bodies 0..n-1 as arrays."""
    pos = np.empty((n, 3))
    vel = np.empty((n, 3))
    ang = np.empty((n, 3))
    rad = np.empty(n)
    mass = np.empty(n)
    for k in range(n):
        b = O.bodies[k]
        p = b.state.pos
        pos[k] = (p[0], p[1], p[2])
        v = b.state.vel
        vel[k] = (v[0], v[1], v[2])
        w = b.state.angVel
        ang[k] = (w[0], w[1], w[2])
        rad[k] = b.shape.radius
        mass[k] = b.state.mass
    size = O.cell.size
    pos[:, 0] = np.mod(pos[:, 0], size[0])
    pos[:, 1] = np.mod(pos[:, 1], size[1])
    pos[:, 2] -= z0
    return pos, vel, ang, rad, mass


def yade_version() -> str:
    try:
        import yade.config
        return f"YADE {yade.config.version}"
    except Exception:    # noqa: BLE001 -- only for the record
        return "YADE ?"
