# YADE deposition of the particles `powderpack particles` (or `powderpack run`) wrote.
#
#   yade-batch -j1 --job-threads 1 studies/yade.table yade_scripts/deposit.py   # every row
#   YADE_BATCH=studies/yade.table:3 yade -j1 -n -x yade_scripts/deposit.py      # line 3 only
#   yade -j1 -n -x yade_scripts/deposit.py                                      # the defaults below
#
# Parameters (columns of studies/yade.table; strings in quotes, paths relative to the repo):
#   particles   folder with particles.data + params.json (`powderpack particles`)
#   law         'hm' (Hertz-Mindlin, our set I) or 'hm+dmt' (with YADE's DMT adhesion)
#   out         output folder: final.dump, result.json, log lines, checkpoint.*
#   dt_factor   dt = dt_factor * params dt_s (the LAMMPS run's step); default 1
#   restitution YADE's (speed- and size-independent) e; 0: the params' e (our default 0.9 at
#               the reference impact, 10 um at 1 m/s; ours gives 0.98-0.99 for sample i's
#               <d> at deposition speeds, so 0.9 makes YADE the more dissipative)
#   time_limit_s  simulated-time limit; 0: the params' (the preset's: 5 fall times for quick, 20 for paper)
#   wall_limit_s  stop (with a checkpoint, resumable) after this much wall time; 0: none
#   checkpoint_minutes  O.save every this many wall minutes (default 10)
#   stop_at_s   stop (with a checkpoint, resumable) at this simulated time; 0: never (tests)
#
# Relaxation, as `powderpack run` (README "End of a run"): checks every 1/200 of the
# fall time; after the fall time, (1) kinetic energy (translation + rotation) of all but
# the 1 % most energetic particles < ke_relative N m_mean g <d> at three consecutive
# checks, or (2) Phi and z_max changing by < 1e-3 over a fall time (three samples half a
# fall time apart, in the bed's own frame, after two fall times) with the kinetic energy
# not growing; or the time limit (relaxed: false).  The criteria are analysis/sample/relaxation.py
# and Phi is analysis/sample/packing.py (Eq. 11), as for LAMMPS (NumPy only, both).
#
# Rerunning a row continues from its checkpoint; a finished row (result.json) is skipped.
import math
import os
import signal
import sys
import time

HERE = os.path.dirname(os.path.abspath(sys.argv[0]))
REPO = os.path.dirname(HERE)
sys.path[:0] = [HERE, REPO]

import json  # noqa: E402

import numpy as np  # noqa: E402

import ppyade  # noqa: E402
from analysis.atomic_write import replacing, write_csv_atomic, write_json_atomic  # noqa: E402
from analysis.sample import packing, relaxation  # noqa: E402  (NumPy only)
from yade import utils  # noqa: E402

utils.readParamsFromTable(particles="results/yade/particles/i_quick_s1", law="hm",
                          out="results/yade/i_hm_quick_s1", dt_factor=1.0, time_limit_s=0.0,
                          wall_limit_s=0.0, checkpoint_minutes=10.0, stop_at_s=0.0, restitution=0.0)
from yade.params import table as P  # noqa: E402


def repo_path(p):
    return p if os.path.isabs(p) else os.path.join(REPO, p)


def log(msg):
    print(time.strftime("%H:%M:%S"), msg, flush=True)


def fmt_time(s):
    if not math.isfinite(s):
        return "?"
    return f"{s:.0f} s" if s < 120 else (f"{s / 60:.1f} min" if s < 7200 else f"{s / 3600:.1f} h")


def collect_results(parent):
    """Rewrite parent/results.csv from every parent/*/result.json (one row a run)."""
    rows = []
    for name in sorted(os.listdir(parent)):
        f = os.path.join(parent, name, "result.json")
        if os.path.exists(f):
            with open(f) as fh:
                r = json.load(fh)
            r.pop("phi_history", None)
            rows.append(r)
    if rows:
        write_csv_atomic(os.path.join(parent, "results.csv"), rows)


def main():
    src, out = repo_path(P.particles), repo_path(P.out)
    if os.path.exists(os.path.join(out, "result.json")):
        log(f"{out}/result.json exists: row finished, nothing to do")
        return 0
    os.makedirs(out, exist_ok=True)
    data = ppyade.read_data_file(os.path.join(src, "particles.data"))
    with open(os.path.join(src, "params.json")) as fh:
        params = json.load(fh)
    n = len(data["diameters"])
    if P.restitution > 0:
        params["restitution"] = P.restitution
    law = ppyade.law_settings(params, P.law)
    dt = P.dt_factor * params["dt_s"]
    fall = params["fall_time_s"]
    time_limit = P.time_limit_s if P.time_limit_s > 0 else params["time_limit_s"]
    g = params["gravity_m_s2"]
    radii = 0.5 * data["diameters"]
    masses = params["density_kg_m3"] * 4.0 / 3.0 * math.pi * radii ** 3
    ke_target = relaxation.ke_target_j(params["ke_relative"], masses, g, params["mean_d_m"])
    n_rattlers = relaxation.n_rattlers(params["rattler_fraction"], n)
    lx, ly = data["lx"], data["ly"]
    ckpt, ckjson = os.path.join(out, "checkpoint.yade.gz"), os.path.join(out, "checkpoint.json")

    state = {"below": 0, "phi_history": [], "wall_before_s": 0.0}
    resumed = os.path.exists(ckjson)
    if resumed:
        with open(ckjson) as fh:
            state.update(json.load(fh)["state"])
        O.load(ckpt)
        log(f"resumed from {ckpt} at t = {O.time * 1e3:.3f} ms, step {O.iter}")
    else:
        ppyade.build_scene(O, data, params, law, dt)
    floor = [n + k for k in range(ppyade.FLOOR_TILES ** 2)]    # the floor boxes follow the spheres
    z0 = ppyade.floor_offset(data)
    z_top = O.cell.size[2] - z0
    log(f"{P.law}: {n} particles from {src}; box {lx * 1e6:.1f} um, dt = {dt:.4g} s "
        f"({P.dt_factor} x LAMMPS), fall time {fall * 1e3:.2f} ms, limit {time_limit * 1e3:.0f} ms; "
        f"betan = {law['betan']:.5f}, betas = {law['betas']:.5f}, gamma = {law['gamma_j_m2']} J/m2, "
        f"E_floor = {law['youngs_floor_pa']:.4g} Pa; KE target {ke_target:.3e} J "
        f"(without {n_rattlers} rattlers); {ppyade.yade_version()}, {O.numThreads} thread(s)")

    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, on_signal)

    wall_start, wall_base = time.time(), float(state["wall_before_s"])

    def checkpoint():
        with replacing(ckpt, suffix=".tmp.gz") as tmp:    # YADE compresses a *.gz
            O.save(str(tmp))
        write_json_atomic(ckjson, {
            "state": dict(state, wall_before_s=wall_base + time.time() - wall_start),
            "written": time.strftime("%Y-%m-%d %H:%M:%S"), "iter": O.iter, "time_s": O.time,
            "contacts": sum(1 for i in O.interactions if i.isReal)})

    chunk = max(200, int(fall / 200 / dt))
    relaxed, relaxed_by, ke, ke_bulk = False, None, 0.0, 0.0
    tick = last_ck = time.time()
    t0, it0 = O.time, O.iter
    n_check = 0
    while O.time < time_limit:
        O.run(chunk, True)
        t = O.time
        pos, vel, ang, rad, mass = ppyade.sphere_state(O, n, z0)
        per = relaxation.kinetic_energies(vel, ang, rad, mass)
        ke = float(per.sum())
        if not (np.isfinite(pos).all() and np.isfinite(per).all()):
            raise RuntimeError(f"step {O.iter}: NaN position/velocity: dt too large?")
        if pos[:, 2].min() < -rad.max() or pos[:, 2].max() > z_top:
            raise RuntimeError(f"step {O.iter}: a particle left the box (z in "
                               f"[{pos[:, 2].min():.3g}, {pos[:, 2].max():.3g}] m)")
        if not ppyade.floor_contacts_ok(O, floor):
            raise RuntimeError(f"step {O.iter}: a floor contact is not along z (box edge)")
        n_check += 1
        if n_check % 10 == 1:    # O(N^2): every 10th check
            missed = ppyade.missed_contacts(O, pos, rad, lx, ly)
            if missed:
                raise RuntimeError(f"step {O.iter}: the collider missed {len(missed)} overlapping "
                                   f"pair(s), e.g. bodies {missed[0][:2]} overlapping by {missed[0][2]:.3g} m")
        ke_bulk = relaxation.bulk_kinetic_energy(per, n_rattlers)
        state["below"] = relaxation.checks_below(state["below"], t, fall, ke_bulk, ke_target)
        if state["below"] >= relaxation.KE_CHECKS:
            relaxed, relaxed_by = True, "kinetic energy"
            break
        if relaxation.history_due(len(state["phi_history"]), t, fall):
            bed_now = packing.bed_packing(pos, rad, lx, ly)    # particles in flight left out
            state["phi_history"].append(relaxation.packing_row(t, bed_now, ke, ke_bulk))
            if (relaxation.frozen_rules_apply(t, fall)
                    and relaxation.packing_frozen(state["phi_history"], params["frozen_tolerance"])):
                relaxed, relaxed_by = True, "frozen packing"
                break
        wall = wall_base + time.time() - wall_start
        why = (f"signal {stop['signal']}" if stop["signal"] is not None else
               "wall limit" if P.wall_limit_s > 0 and wall > P.wall_limit_s else
               "stop_at_s" if 0 < P.stop_at_s <= t else None)
        if why or time.time() - last_ck > 60.0 * P.checkpoint_minutes:
            checkpoint()
            last_ck = time.time()
            if why:
                log(f"stopped ({why}) at t = {t * 1e3:.3f} ms, step {O.iter}: checkpoint {ckpt}; "
                    f"rerun the same row to continue")
                return 3
        if time.time() - tick > 60.0:
            tick = time.time()
            rate = (time.time() - wall_start) / max(t - t0, 1e-30)
            speed = n * (O.iter - it0) / max(time.time() - wall_start, 1e-9)
            log(f"t = {t * 1e3:.3f} ms ({t / fall:.2f} falls, limit {time_limit * 1e3:.0f} ms) "
                f"KE = {ke:.3e} J, w/o {n_rattlers} rattlers {ke_bulk:.3e} J (target {ke_target:.1e}) "
                f"step {O.iter}, {speed:.3g} particle-steps/s, wall {fmt_time(wall)}, "
                f"ETA to 3 falls ~{fmt_time(rate * max(3 * fall - t, 0))}, "
                f"to the limit ~{fmt_time(rate * (time_limit - t))}")

    pos, vel, ang, rad, mass = ppyade.sphere_state(O, n, z0)
    zhi = float(max(data["zhi"], (pos[:, 2] + rad).max()))
    ppyade.write_dump(os.path.join(out, "final.dump"), O.iter, lx, ly, zhi, data["ids"], rad, pos, vel)
    bed = packing.bed_packing(pos, rad, lx, ly)    # as powderpack run: particles in flight left out
    eq11, exact = bed["eq11"], bed["exact"]
    wall = wall_base + time.time() - wall_start
    result = {
        "sample": params["sample"], "engine": "yade", "law": P.law, "model": "none" if P.law == "hm" else "dmt",
        "preset": params["preset"], "seed": params["seed"], "n_particles": n,
        "phi_mean": eq11["phi_mean"], "phi_std": eq11["phi_std"],
        "phi_exact_mean": exact["phi_mean"], "phi_exact_std": exact["phi_std"], "z_max_m": eq11["z_max_m"],
        "n_airborne": bed["n_airborne"], "z_top_all_m": bed["z_top_all_m"], "sim_time_s": O.time, "steps": O.iter, "wall_s": wall, "relaxed": relaxed,
        "relaxed_by": relaxed_by or "time limit", "resumed": resumed,
        "phi_history": json.dumps(state["phi_history"]),
        "ke_final_j": ke, "ke_bulk_final_j": ke_bulk, "n_rattlers_excluded": n_rattlers,
        "ke_target_j": ke_target, "time_limit_s": time_limit, "dt_s": dt, "dt_factor": P.dt_factor,
        "dt_lammps_s": params["dt_s"], "fall_time_s": fall, "box_lx_m": lx,
        "stiffness_scale": params["stiffness_scale"], "youngs_pa": params["youngs_pa"],
        "youngs_floor_pa": law["youngs_floor_pa"], "poisson": params["poisson"],
        "friction": params["friction"], "density_kg_m3": params["density_kg_m3"],
        "gravity_m_s2": g, "restitution": params["restitution"], "betan": law["betan"],
        "betas": law["betas"], "gamma_j_m2": law["gamma_j_m2"], "ke_relative": params["ke_relative"],
        "frozen_tolerance": params["frozen_tolerance"], "particles": P.particles,
        "engine_version": ppyade.yade_version(), "threads": O.numThreads,
        "python": sys.version.split()[0],
        "yade_law": "Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin"
                    + (" (includeAdhesion, DMT)" if P.law == "hm+dmt" else ""),
    }
    write_json_atomic(os.path.join(out, "result.json"), result)
    if os.path.exists(ckpt):    # a finished row needs no checkpoint (and it is large)
        os.remove(ckpt)
    if os.path.exists(ckjson):
        os.replace(ckjson, ckjson + ".done")
    collect_results(os.path.dirname(os.path.abspath(out)))
    log(f"done: phi = {eq11['phi_mean']:.4f} +- {eq11['phi_std']:.4f} (Eq. 11), relaxed by "
        f"{relaxed_by or 'time limit'} at t = {O.time * 1e3:.3f} ms, {O.iter} steps, wall {fmt_time(wall)}")
    return 0


status = main()
if status:
    sys.exit(status)
