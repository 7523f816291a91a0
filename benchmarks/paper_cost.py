"""Extrapolated cost of a preset per sample: the paper preset (Y = 63 GPa, box 12 <d>,
bed 30 <d>) by default, or the quick preset (``--preset quick``).

For each sample: the particle count of the real paper bed (sizes + placement exactly as
`powderpack run --preset paper` builds them), its time step (Eq. 13 and, for the adhesive
sets, the capture check), the free-fall time of the column, and so the number of steps to
relaxation, taken as 3 fall times (what the quick runs needed: two fall times before the
frozen-packing criterion can fire, plus its one-fall window).  The speed in
particle-steps per second is measured, not assumed: a short LAMMPS run of a contact-rich
settled bed (a finished quick run's final state, same plugin), and, for comparison, the
speed of the paper bed itself during its first (free-fall) steps.  64-core node: the
1-core time / (64 x parallel efficiency), efficiency taken as 0.8 (an assumption, stated).

    python benchmarks/paper_cost.py [--results results/quick] [--out results/paper_cost.json]
    python benchmarks/paper_cost.py --preset quick --out results/quick_cost.json

The contact-rich bed rate is an upper bound on the cost per particle-step: while the powder
falls a step is several times cheaper (docs/performance.md).  For the quick preset the
finished runs of ``--results`` are listed beside the estimate (measured wall time and the
code version that made each), as a check of the extrapolation.
"""
from __future__ import annotations

import argparse
import sys
import glob
import json
import time
from pathlib import Path

import numpy as np


from powderpack import deposit
from powderpack.deposit import instance
from powderpack.engine import LAMMPS_VERSION, new_lammps
from powderpack.lammps_input import neighbor_skin_m

EFFICIENCY_64 = 0.8
FALLS_TO_RELAX = 3.0


def measured_bed_rate(results_dir: Path, steps: int = 3000):
    """Particle-steps/s of pair_style powder (jkr+vdw) on the relaxed bed of a finished quick
    run (its particles.data and final.dump), timed as `make bench` times a style."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))    # the repo, for benchmarks/
    from benchmarks.bench import time_style

    found = [f for f in sorted(glob.glob(str(results_dir / "*" / "result.json")))
             if json.loads(Path(f).read_text()).get("model") == "jkr+vdw"]
    if not found:
        return None
    run_dir = Path(found[0]).parent
    res = json.loads(Path(found[0]).read_text())
    t0 = time.time()
    rate, n = time_style(run_dir, res, "ours jkr+vdw", steps)
    return {"bed": str(run_dir), "n_particles": n, "steps": steps, "wall_s": time.time() - t0,
            "particle_steps_per_s": rate}


def preset_bed(sample: str, model: str = "jkr+vdw", seed: int = 1, steps: int = 200,
              preset: str = "paper"):
    cfg = deposit.RunConfig(sample=sample, model=model, preset=preset, seed=seed)
    t0 = time.time()
    s = deposit.prepare(cfg)
    prep = time.time() - t0
    n = len(s.diameters_m)
    out = Path("/tmp") / f"{preset}_cost_{sample}"
    out.mkdir(exist_ok=True)
    deposit.write_data_file(out / "p.data", s)
    skin = neighbor_skin_m(s.material, s.law, float(s.diameters_m.min()), float(s.diameters_m.max()))
    lmp = new_lammps()
    lmp.commands_string(instance.lammps_setup(s, f"read_data {out / 'p.data'}", skin))
    lmp.command("run 10")
    t0 = time.time()
    lmp.command(f"run {steps} pre no post no")
    wall = time.time() - t0
    lmp.close()
    steps_relax = FALLS_TO_RELAX * s.fall_time_s / s.dt_s
    return {"sample": sample, "n_particles": n, "dt_s": s.dt_s, "dt_eq13_s": s.dt_eq13_s,
            "dt_capture_s": s.dt_capture_s, "dt_damping_s": s.dt_damping_s, "fall_time_s": s.fall_time_s,
            "steps_to_relax_est": steps_relax, "particle_steps_est": n * steps_relax,
            "free_fall_particle_steps_per_s": n * steps / wall, "prepare_wall_s": prep}


def finished_runs(results_dir: Path) -> list[dict]:
    """Measured cost of the finished runs in results_dir, with the code version that made
    each (the speed changed between versions: docs/performance.md)."""
    out = []
    for f in sorted(results_dir.glob("*/result.json")):
        r = json.loads(f.read_text())
        ps = r["n_particles"] * r["steps"]
        out.append({"run": f.parent.name, "code_version": r.get("code_version"),
                    "resumed": r.get("resumed"), "particle_steps": ps, "wall_s": r["wall_s"],
                    "us_per_particle_step": 1e6 * r["wall_s"] / ps, "relaxed_by": r["relaxed_by"],
                    "sim_time_in_falls": r["sim_time_s"] / r["fall_time_s"]})
    return out


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--results", default="results/quick",
                   help="folder(s) of finished quick runs, comma-separated: the first gives the "
                        "contact-rich bed; all give measured whole-run costs (--preset quick)")
    p.add_argument("--out", default="results/paper_cost.json")
    p.add_argument("--samples", default="abcdefghi")
    p.add_argument("--preset", choices=("paper", "quick"), default="paper")
    args = p.parse_args(argv)
    dirs = [Path(d) for d in args.results.split(",")]
    bed = measured_bed_rate(dirs[0])
    rate = bed["particle_steps_per_s"] if bed else None
    runs = [r for d in dirs for r in finished_runs(d)] if args.preset == "quick" else []
    # a whole run (fall + bed) costs less per particle-step than the settled bed alone
    run_us = float(np.median([r["us_per_particle_step"] for r in runs])) if runs else None
    rows = []
    for smp in args.samples:
        r = preset_bed(smp, preset=args.preset)
        use = rate if rate else r["free_fall_particle_steps_per_s"]
        r["hours_1_core"] = r["particle_steps_est"] / use / 3600
        r["hours_64_cores"] = r["hours_1_core"] / (64 * EFFICIENCY_64)
        if run_us is not None:
            r["hours_1_core_at_run_rate"] = r["particle_steps_est"] * run_us * 1e-6 / 3600
        rows.append(r)
        print(f"{smp}: N = {r['n_particles']}, dt = {r['dt_s']:.3g} s, fall = {r['fall_time_s'] * 1e3:.1f} ms, "
              f"{r['particle_steps_est']:.2e} particle-steps -> {r['hours_1_core']:.0f} h on 1 core, "
              f"{r['hours_64_cores']:.1f} h on 64 cores"
              + (f"; {r['hours_1_core_at_run_rate']:.1f} h at the whole-run rate" if run_us else ""),
              flush=True)
    out = {"command": "python benchmarks/paper_cost.py " + " ".join(sys.argv[1:] if argv is None else argv),
           "engine_version": f"LAMMPS {LAMMPS_VERSION}", "code_version": deposit.code_version(),
           "contact_rich_bed": bed, "efficiency_64_cores_assumed": EFFICIENCY_64,
           "falls_to_relax_assumed": FALLS_TO_RELAX, "preset": args.preset, "samples": rows,
           "finished_runs": runs, "median_us_per_particle_step_of_finished_runs": run_us,
           "written": time.strftime("%Y-%m-%d %H:%M:%S")}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
