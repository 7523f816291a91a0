# Few-body checks of the YADE scene deposit.py builds (same build_scene, same law), for
# tests/yade_scripts/test_collision.py.  Prints one line "RESULT {json}".
#
#   yade -j1 -n -x yade_scripts/collision.py pair  D_UM V_M_S   # head-on, two spheres: e, kno, kso
#   yade -j1 -n -x yade_scripts/collision.py floor D_UM V_M_S   # sphere onto the floor: e
#   yade -j1 -n -x yade_scripts/collision.py rest  D_UM         # sphere at rest on the floor: overlap
#   yade -j1 -n -x yade_scripts/collision.py slide D_UM V_M_S   # spheres sliding across the period
#
# Material: glass (data/glass.csv, read by analysis.model.material) at Y x YOUNGS_SCALE (env,
# default 1/200).
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
sys.path.insert(0, HERE)
sys.path.insert(1, os.path.dirname(HERE))    # the repository, for analysis.model.material (stdlib only)

import numpy as np  # noqa: E402

import ppyade  # noqa: E402
from analysis.model.material import GLASS  # noqa: E402

SCALE = float(os.environ.get("YOUNGS_SCALE", 1 / 200))
PARAMS = {"friction": GLASS.friction, "density_kg_m3": GLASS.density_kg_m3,
          "youngs_pa": GLASS.youngs_pa * SCALE, "poisson": GLASS.poisson, "gravity_m_s2": 0.0,
          "restitution": 0.9, "surface_energy_j_m2": GLASS.surface_energy_j_m2}


def scene(diameters, positions, lx, zhi, params=PARAMS, law="hm", dt=None):
    data = {"lx": lx, "ly": lx, "zhi": zhi, "origin": (0.0, 0.0),
            "diameters": np.asarray(diameters, float), "positions": np.asarray(positions, float)}
    settings = ppyade.law_settings(params, law)
    ppyade.build_scene(O, data, params, settings, dt or 1e-9)
    return data, settings


def collision_time(d, v, params, wall=False):
    """Hertz collision time 3.21 (m*/K)^(2/5) v^(-1/5) (our Eq. 13 form), K = kno"""
    r = 0.5 * d
    m = params["density_kg_m3"] * 4 / 3 * math.pi * r ** 3
    estar = params["youngs_pa"] / (2 * (1 - params["poisson"] ** 2))
    reff, meff = (r, m) if wall else (0.5 * r, 0.5 * m)
    k = 4 / 3 * estar * math.sqrt(reff)
    return 3.21 * (meff / k) ** 0.4 * v ** -0.2


def pair(d, v):
    lx = 10 * d
    gap = 0.05 * d
    z = 5 * d
    scene([d, d], [(0.5 * lx - 0.5 * d - gap, 0.5 * lx, z), (0.5 * lx + 0.5 * d + gap, 0.5 * lx, z)], lx, 10 * d)
    t_col = collision_time(d, v, PARAMS)
    O.dt = t_col / 50
    O.bodies[0].state.vel = (0.5 * v, 0, 0)
    O.bodies[1].state.vel = (-0.5 * v, 0, 0)
    kno = kso = None
    for _ in range(100000):
        O.run(10, True)
        for i in O.interactions:
            if i.isReal and i.id1 != 2 and i.id2 != 2:
                kno, kso = i.phys.kno, i.phys.kso
        if O.bodies[1].state.pos[0] - O.bodies[0].state.pos[0] > d + 2 * gap:
            break
    rel = O.bodies[1].state.vel[0] - O.bodies[0].state.vel[0]
    return {"e": rel / v, "kno": kno, "kso": kso, "dt_s": O.dt, "t_col_s": t_col}


def floor(d, v):
    lx = 4 * d
    gap = 0.05 * d
    scene([d], [(0.5 * lx, 0.5 * lx, 0.5 * d + gap)], lx, 10 * d)
    O.dt = collision_time(d, v, PARAMS, wall=True) / 50
    O.bodies[0].state.vel = (0, 0, -v)
    z0 = ppyade.floor_offset({"diameters": np.array([d])})
    kno = None
    for _ in range(100000):
        O.run(10, True)
        for i in O.interactions:
            if i.isReal:
                kno = i.phys.kno    # one floor box: the sphere lands inside a quarter
        if O.bodies[0].state.pos[2] - z0 > 0.5 * d + gap:
            break
    return {"e": O.bodies[0].state.vel[2] / v, "kno": kno, "dt_s": O.dt}


def rest(d):
    """a sphere settles on the floor under gravity (heavily damped: e = 0.3, so it takes
    few bounces); returns the final overlap and the Hertz overlap of our floor law"""
    params = dict(PARAMS, gravity_m_s2=9.81, restitution=0.3)
    lx = 4 * d
    scene([d], [(0.5 * lx, 0.5 * lx, 0.5 * d)], lx, 10 * d, params=params)
    O.dt = collision_time(d, 0.01, params, wall=True) / 50
    O.run(int(20 * collision_time(d, 0.01, params, wall=True) / O.dt), True)
    z0 = ppyade.floor_offset({"diameters": np.array([d])})
    xi = 0.5 * d - (O.bodies[0].state.pos[2] - z0)
    r = 0.5 * d
    m = params["density_kg_m3"] * 4 / 3 * math.pi * r ** 3
    estar = params["youngs_pa"] / (2 * (1 - params["poisson"] ** 2))
    rho_el = 4 / 3 * estar * math.sqrt(r)    # our floor: R_eff = R
    return {"overlap_m": xi, "overlap_ours_m": (m * 9.81 / rho_el) ** (2 / 3),
            "v_z": O.bodies[0].state.vel[2]}


def slide(d, v):
    """spheres resting on the floor get a horizontal velocity (friction 0) and cross the
    periodic boundary many times: they must stay on the floor (z = R - weight overlap)"""
    params = dict(PARAMS, gravity_m_s2=9.81, friction=0.0)
    lx = 6 * d
    pos = [(0.5 * lx, 0.5 * lx, 0.5 * d), (0.1 * lx, 0.9 * lx, 0.5 * d), (0.99 * lx, 0.2 * lx, 0.5 * d)]
    scene([d] * 3, pos, lx, 10 * d, params=params)
    O.dt = collision_time(d, v, params, wall=True) / 50
    O.run(2000, True)
    for b, vel in zip(O.bodies, [(v, 0.3 * v, 0), (-0.7 * v, -v, 0), (0.2 * v, 0.9 * v, 0)]):
        b.state.vel = vel
    z0 = ppyade.floor_offset({"diameters": np.array([d])})
    t_cross = 5 * lx / v    # five periods
    zs, travelled = [], 0.0
    for _ in range(200):
        O.run(max(1, int(t_cross / 200 / O.dt)), True)
        zs += [O.bodies[k].state.pos[2] - z0 for k in range(3)]
    travelled = max(abs(O.bodies[k].state.pos[0] - pos[k][0]) for k in range(3)) / lx
    return {"z_min_m": min(zs), "z_max_m": max(zs), "radius_m": 0.5 * d, "periods_travelled": travelled,
            "floor_contacts_along_z": ppyade.floor_contacts_ok(O, range(3, 3 + ppyade.FLOOR_TILES ** 2))}


mode = sys.argv[1]
d_m = float(sys.argv[2]) * 1e-6
args = [d_m] + [float(a) for a in sys.argv[3:]]
out = {"pair": pair, "floor": floor, "rest": rest, "slide": slide}[mode](*args)
out.update(mode=mode, youngs_pa=PARAMS["youngs_pa"], engine=ppyade.yade_version())
print("RESULT " + json.dumps(out), flush=True)
