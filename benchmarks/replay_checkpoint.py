"""Replay a deposition from its checkpoint with fine diagnostics (a post-mortem tool).

    python -m benchmarks.replay_checkpoint RUN_DIR [--until STEP] [--every N] [--spin]

Rebuilds the run's LAMMPS state from ``RUN_DIR/checkpoint.restart`` exactly as
``powderpack run --resume`` does, then advances it ``--every`` steps at a time up to step
``--until`` (or until the kinetic energy exceeds 1e-12 J).  Each line gives the simulated
time, the kinetic energy (translation + rotation, J), the fastest particle (|v|, m/s) and
the fastest spinner (|omega| r, m/s) with their atom IDs, and the tangential springs'
ledger of fix POWDER_HISTORY (gained, held, removed by sliding, J; counted from the
replay's start).  Nothing in RUN_DIR is written; the LAMMPS log goes to --log.

``--spin`` instead runs 1000 steps and lists the ten particles with the largest rotational
energy, their contacts, the angle between spin and each contact normal and the slip speed
at each contact point: rolling and twisting (slip << |omega| r) are modes the law of
STUDY.md does not resist.  Used on results/convergence/a_S0.05_box5.5
(docs/notes).  The trajectory is chaotic: a replay does not repeat the run bit for
bit once the run had been resumed from the checkpoint in another process.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from analysis.sample import packing
from powderpack import deposit
from powderpack.deposit import checkpoint, instance
from powderpack.engine import ChunkRunner, lammps_path, new_lammps
from powderpack.lammps_input import neighbor_skin_m


def _lammps_from_checkpoint(run_dir: Path, log: str):
    saved = json.loads((run_dir / "checkpoint.json").read_text())
    cfg = checkpoint.config_from_json(saved["config"])
    cfg.dt_s = saved["dt_s"]
    s = deposit.prepare(cfg)
    skin = neighbor_skin_m(s.material, s.law, float(s.diameters_m.min()), float(s.diameters_m.max()))
    lmp = new_lammps(log=log)
    lmp.commands_string(instance.lammps_setup(s, f"read_restart {lammps_path(checkpoint.restart_file(run_dir))}", skin))
    return lmp, s, int(saved["state"]["steps"])


def _gather(lmp, name, k):
    a = np.ctypeslib.as_array(lmp.gather_atoms(name, 1, k))
    return a.reshape(-1, k) if k > 1 else a


def replay(run_dir: Path, until: int, every: int, log: str):
    lmp, s, steps = _lammps_from_checkpoint(run_dir, log)
    runner = ChunkRunner(lmp)    # setup on the first chunk only, as in deposit.run
    while steps < until:
        runner.run(every)
        steps += every
        v, w, r = _gather(lmp, "v", 3), _gather(lmp, "omega", 3), _gather(lmp, "radius", 1)
        speed, spin = np.linalg.norm(v, axis=1), np.linalg.norm(w, axis=1) * r
        k, kw = int(np.argmax(speed)), int(np.argmax(spin))
        ke = float(lmp.extract_variable("ekin"))
        ledger = [float(lmp.extract_fix("POWDER_HISTORY", 0, 1, i)) for i in range(3)]
        print(f"step {steps} t {steps * s.dt_s * 1e3:.5f} ms KE {ke:.3e} J  max|v| {speed[k]:.3f} "
              f"(id {k + 1})  max|w r| {spin[kw]:.3f} (id {kw + 1})  springs: gained "
              f"{ledger[0]:.3e} held {ledger[1]:.3e} slid {ledger[2]:.3e}", flush=True)
        if ke > 1e-12:
            break
    lmp.close()


def spin_report(run_dir: Path, log: str, top: int = 10):
    lmp, s, _ = _lammps_from_checkpoint(run_dir, log)
    lmp.command("run 1000")
    x, v, w, r = (_gather(lmp, "x", 3), _gather(lmp, "v", 3), _gather(lmp, "omega", 3),
                  _gather(lmp, "radius", 1))
    lmp.close()
    m = s.material.density_kg_m3 * 4.0 / 3.0 * np.pi * r**3
    ke_t = 0.5 * m * np.sum(v * v, axis=1)
    ke_r = 0.5 * 0.4 * m * r**2 * np.sum(w * w, axis=1)    # solid sphere, I = 2/5 m r^2
    print(f"KE translation {ke_t.sum():.3e} J, rotation {ke_r.sum():.3e} J")
    pairs = packing.contact_pairs(x, r, s.lx_m, s.lx_m)
    lx = s.lx_m
    order = np.argsort(-ke_r)[:top]
    for k in order:
        mine = pairs[(pairs[:, 0] == k) | (pairs[:, 1] == k)]
        print(f"id {k + 1} r {r[k] * 1e6:.2f} um  KE_rot {ke_r[k]:.2e} J  |w| {np.linalg.norm(w[k]):.2e} "
              f"rad/s  |w r| {np.linalg.norm(w[k]) * r[k]:.3f}  |v| {np.linalg.norm(v[k]):.3f} m/s  "
              f"contacts {len(mine)}")
        for a, b in mine:
            j = b if a == k else a
            d = x[k] - x[j]
            d[:2] -= lx * np.round(d[:2] / lx)
            n = d / np.linalg.norm(d)
            vr = v[k] - v[j]
            slip = vr - np.dot(vr, n) * n - np.cross(r[k] * w[k] + r[j] * w[j], n)
            print(f"    nb {j + 1} r {r[j] * 1e6:.2f} um: |cos(w, n)| "
                  f"{abs(np.dot(w[k], n)) / np.linalg.norm(w[k]):.3f}, slip {np.linalg.norm(slip):.2e} m/s")
    print(f"the {top} largest hold {ke_r[order].sum() / ke_r.sum():.2f} of the rotational energy")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.replay_checkpoint", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--until", type=int, default=None, help="last step (default: 100 chunks)")
    p.add_argument("--every", type=int, default=2000, help="steps per line")
    p.add_argument("--spin", action="store_true", help="the rotational-energy report instead")
    p.add_argument("--log", default="none", help="LAMMPS log file (default: none)")
    a = p.parse_args(argv)
    if not (a.run_dir / "checkpoint.json").exists():
        p.error(f"{a.run_dir}: no checkpoint.json there")
    if a.spin:
        spin_report(a.run_dir, a.log)
        return 0
    start = json.loads((a.run_dir / "checkpoint.json").read_text())["state"]["steps"]
    replay(a.run_dir, a.until if a.until is not None else start + 100 * a.every, a.every, a.log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
