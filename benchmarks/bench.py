"""`make bench`: particle-steps per second of our pair style against LAMMPS's native
granular styles, on the same settled bed, same dt, same neighbour settings.

1. A bed is built by a real deposition (model none, relaxed by the kinetic-energy
   criterion) of monodisperse 4 um spheres and of sample a's PSD, at Y/10^4 (a few
   minutes of one core for mono4, about 25 for sample a; cached in POWDERPACK_BENCH_DIR,
   and an interrupted build resumes from its checkpoint).  It is then brought to the
   quick preset's stiffness for its PSD (Y 0.02 for mono4, 0.05 for sample a) and relaxed
   with jkr+vdw for 10^5 steps at the quick preset's time step (build_bed), so that its
   contacts are those of an adhesive bed.  `--beds-only` builds the beds and stops (one
   core, beside other work); the timing wants an idle machine.  The cohesionless styles
   (ours none, native hertz, YADE) are timed on the settled bed itself, at Y/10^4 and its
   step.  Each comparison (ours against native) uses one bed, one stiffness and one dt
   (the ratio, not the absolute speed, is the point).
2. Styles, run one after the other in one process, several rounds, median taken:
   ours none / jkr / jkr+vdw with fix powder/floor; native `granular hertz/material +
   mindlin + viscoelastic` and native `granular jkr + mindlin + viscoelastic`, both with
   fix wall/gran.  Ratios ours/native: none vs hertz, jkr+vdw vs jkr.
3. Scaling: the bed replicated to ~1k ... 64k particles (ours, jkr+vdw): cost per
   particle-step.  MPI: the same on 1 and 2 ranks (separate processes).

Writes benchmarks/results.csv (one row per measurement) with the machine description.
    python benchmarks/bench.py [--quick] [--beds-only] [--one BED STYLE]
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from analysis.atomic_write import write_csv_atomic
from analysis.paths import REPO_ROOT
from powderpack import deposit
from powderpack.engine import LAMMPS_VERSION, lammps_path, new_lammps
from powderpack.lammps_input import (HEADER, LawSettings, neighbor_commands, neighbor_skin_m,
                                     pair_style_command)

BENCH = REPO_ROOT / "benchmarks"
WORK = Path(os.environ.get("POWDERPACK_BENCH_DIR", "/tmp/powderpack_bench"))
STIFFNESS = 1e-4


def bed_config(kind: str, **changes) -> deposit.RunConfig:
    """The deposition that makes a bench bed (model none at Y 1e-4, so it settles in minutes)."""
    if kind == "mono4":
        table = WORK / "mono4_psd.csv"
        WORK.mkdir(parents=True, exist_ok=True)
        table.write_text("d_um,Q3\n3.999,0\n4.001,1\n")
        cfg = deposit.RunConfig(sample=None, psd_file=str(table), model="none", preset="quick",
                                stiffness_scale=STIFFNESS, box_factor=8, bed_depth_factor=8)
    else:
        cfg = deposit.RunConfig(sample="a", model="none", preset="quick", stiffness_scale=STIFFNESS,
                                box_factor=5.5, bed_depth_factor=4)
    return dataclasses.replace(cfg, **changes)


def _cached(out: Path, expect: dict) -> bool:
    if not (out / "result.json").exists():
        return False
    res = json.loads((out / "result.json").read_text())
    return all(res.get(k) == v for k, v in expect.items())


def settled_bed(kind: str) -> Path:
    """Relaxed bed (model none, Y 1e-4) -> WORK/<kind>/final.dump; cached."""
    out = WORK / kind
    cfg = bed_config(kind)
    if _cached(out, {"box_factor": cfg.box_factor, "bed_depth_factor": cfg.bed_depth_factor}):
        return out
    if (out / "checkpoint.json").exists() and not (out / "result.json").exists():
        deposit.run(None, out, progress=True, resume=True)    # an interrupted build goes on
        return out
    if out.exists():
        import shutil
        shutil.rmtree(out)
    deposit.run(cfg, out, progress=True)
    return out


ADHESION_STEPS = 100_000        # ~500 collision times of the smallest pair at the quick step


def build_bed(kind: str, model: str = "jkr+vdw") -> Path:
    """The bench bed: the settled bed of :func:`settled_bed`, brought to the quick
    preset's stiffness for its PSD (auto_stiffness_scale) and run there with ours
    ``model`` (jkr+vdw) at the quick preset's time step (Eq. 13, capture check, damping bound) for
    ADHESION_STEPS -> WORK/<kind>_adhesive; cached.  The adhesive styles are timed on it.
    For ``model="none"`` the settled bed itself is returned (Y 1e-4, its own Eq. 13 step):
    the cohesionless styles (ours none, native hertz, YADE) are timed there, because raised
    to the quick stiffness without adhesion its gravity overlaps spring apart and it keeps
    only 7 (sample a) and 23 (mono4) YADE contacts.  Each comparison uses one bed and dt.

    Relaxing with adhesion, at a stiffness and step a real run would use, is what makes
    the bed fair to the adhesive styles: a bed relaxed without adhesion at Y 1e-4 snaps
    when adhesion is switched on (docs/performance.md).  The contacts relax in a few
    hundred collision times (KE falls 30x); slow creep under gravity (ms) goes on at the
    ~1e-15 J level and is left: it moves no atom far in a timed run.  Refused if the
    kinetic energy at the end exceeds that after the first chunk (a snap)."""
    source = settled_bed(kind)
    if model == "none":    # contact-rich as settled; raised to Y 0.02-0.05 it springs apart
        return source
    out = WORK / f"{kind}_{'adhesive' if model == 'jkr+vdw' else model}"
    src = json.loads((source / "result.json").read_text())
    if _cached(out, {"source_wall_s": src["wall_s"], "adhesive_relaxation_steps": ADHESION_STEPS}):
        return out
    s = deposit.prepare(bed_config(kind, model=model, stiffness_scale=None), log=lambda *a: None)
    if len(s.diameters_m) != src["n_particles"]:
        raise RuntimeError(f"{kind}: the quick-stiffness set-up drew {len(s.diameters_m)} particles, "
                           f"the bed has {src['n_particles']}")
    res = dict(src, youngs_pa=s.material.youngs_pa, damping_time_s=s.law.damping_time_s,
               dt_s=s.dt_s, dt_eq13_s=s.dt_eq13_s, dt_capture_s=s.dt_capture_s,
               dt_damping_s=s.dt_damping_s, stiffness_scale=s.preset.stiffness_scale,
               model=model, source=str(source), source_wall_s=src["wall_s"])
    out.mkdir(parents=True, exist_ok=True)
    lmp = new_lammps(log=str(out / "log.lammps"))
    setup_bed(lmp, source, res, f"ours {model}")
    lmp.commands_string("compute ke all ke\ncompute rke all erotate/sphere\n"
                        "variable ke equal c_ke+c_rke\nthermo 0\nrun 0")
    chunk, kes = 5000, []
    for done in range(chunk, ADHESION_STEPS + 1, chunk):
        lmp.command(f"run {chunk} pre no post no")
        kes.append(float(lmp.extract_variable("ke")))
        print(f"{kind}: relaxation with {model}, step {done}, t = {done * s.dt_s * 1e6:.3f} us, "
              f"KE = {kes[-1]:.3e} J", flush=True)
    lmp.command(f"write_dump all custom {lammps_path(out / 'final.dump')} id type radius x y z vx vy vz "
                f"modify sort id format float %.17g")
    dump_step = int(lmp.extract_global("ntimestep"))    # read_dump took the source's step
    lmp.close()
    import shutil
    shutil.copy(source / "particles.data", out / "particles.data")
    res.update(steps=dump_step, source_steps=src["steps"], adhesive_relaxation_steps=ADHESION_STEPS,
               ke_first_chunk_j=kes[0], ke_final_j=kes[-1])
    (out / "result.json").write_text(json.dumps(res, indent=1))
    # what must not happen is a snap: a bed that heats up (the jkr+vdw beds' energy falls
    # 30-50x as their contacts relax)
    if not kes[-1] < kes[0]:
        raise RuntimeError(f"{kind}: the kinetic energy rose with {model} "
                           f"({kes[0]:.3e} -> {kes[-1]:.3e} J): the bed is not settled")
    return out


STYLES = ("ours none", "ours jkr", "ours jkr+vdw", "native hertz", "native jkr", "ours jkr+vdw plain")


def bed_model(style: str) -> str:
    """The bed a style is timed on: the cohesionless one for laws without adhesion."""
    return "none" if style in ("ours none", "native hertz") else "jkr+vdw"


def _style_commands(style: str, res: dict, ghost_pairs: str = "once") -> str:
    from analysis.model.material import GLASS

    mat = GLASS.replace(youngs_pa=res["youngs_pa"])
    E, nu, mu, gamma = mat.youngs_pa, mat.poisson, mat.friction, mat.surface_energy_j_m2
    if style.startswith("ours"):
        model = style.split()[1]
        law = LawSettings(model=model, damping_time_s=res["damping_time_s"])
        return f"""{pair_style_command(mat, law)} ghost_pairs {ghost_pairs}
pair_coeff * *
fix floor all powder/floor zplane 0.0
"""
    normal = f"hertz/material {E:.17g} 0.5 {nu}" if style == "native hertz" else f"jkr {E:.17g} 0.5 {nu} {gamma}"
    model = f"{normal} tangential mindlin NULL 1.0 {mu} damping viscoelastic"
    return f"""pair_style granular
pair_coeff * * {model}
fix floor all wall/gran granular {model} zplane 0.0 NULL
"""


def bed_diameters_m(bed: Path) -> np.ndarray:
    return 2.0 * np.loadtxt(bed / "final.dump", skiprows=9, usecols=2, ndmin=1)


def setup_bed(lmp, bed: Path, res: dict, style: str, replicate=(1, 1), plain: bool = False):
    """Load the settled bed with one style.  Every style gets the run settings of a
    deposition (newton off, size collections); plain=True gives the LAMMPS defaults
    instead (newton on, one bin size, ghost pairs from both sides), to measure what those
    settings gain."""
    from analysis.model.material import GLASS

    mat = GLASS.replace(youngs_pa=res["youngs_pa"])
    # one neighbour setting for all: the skin our jkr+vdw needs
    skin = neighbor_skin_m(mat, LawSettings(model="jkr+vdw"), res["d_small_um"] * 1e-6)
    lmp.commands_string(f"""
{HEADER.replace("newton off", "newton on") if plain else HEADER}
read_data {lammps_path(bed / 'particles.data')}
""")
    lmp.command(f"read_dump {lammps_path(bed / 'final.dump')} {res['steps']} x y z vx vy vz box no replace yes")
    if replicate != (1, 1):    # before any fix that stores per-atom state
        lmp.command(f"replicate {replicate[0]} {replicate[1]} 1")
    lmp.commands_string(f"""
{_style_commands(style, res, ghost_pairs="twice" if plain else "once")}
{neighbor_commands(skin, None if plain else bed_diameters_m(bed))}
fix gravity all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
timestep {res['dt_s']:.17g}
""")


def time_style(bed: Path, res: dict, style: str, steps: int, replicate=(1, 1)) -> tuple[float, int]:
    lmp = new_lammps()
    plain = style.endswith(" plain")
    setup_bed(lmp, bed, res, style.removesuffix(" plain"), replicate, plain=plain)
    lmp.command("run 50")
    t0 = time.perf_counter()
    lmp.command(f"run {steps} pre no post no")
    wall = time.perf_counter() - t0
    n = int(lmp.get_natoms())
    lmp.close()
    return n * steps / wall, n


def machine() -> str:
    cpu = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.node()} {cpu} x{os.cpu_count()} {platform.system()} {platform.release()}"


def mpi_rate(bed: Path, res: dict, nprocs: int, steps: int, replicate) -> float:
    code = (f"import json,sys; sys.path.insert(0, {str(REPO_ROOT)!r}); from benchmarks.bench import *; "
            f"r = json.loads({json.dumps(json.dumps(res))}); "
            f"rate, n = time_style(Path({str(bed)!r}), r, 'ours jkr+vdw', {steps}, {tuple(replicate)!r}); "
            f"print('RATE', rate, n)")
    cmd = [sys.executable, "-c", code]
    if nprocs > 1:
        cmd = [os.path.join(sys.prefix, "bin", "mpiexec"), "-n", str(nprocs)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=3600, cwd=REPO_ROOT)
    for line in out.stdout.splitlines():
        if line.startswith("RATE"):
            return float(line.split()[1])
    raise RuntimeError(out.stdout + out.stderr)


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true", help="fewer steps and rounds")
    p.add_argument("--out", default=str(BENCH / "results.csv"))
    p.add_argument("--beds-only", action="store_true",
                   help="build (or resume) the cached beds and stop: one core, no timing, so it "
                        "can run beside other work; the timing then runs on an idle machine")
    p.add_argument("--one", nargs=2, metavar=("BED", "STYLE"),
                   help="time one style on one cached bed (a folder of POWDERPACK_BENCH_DIR, e.g. "
                        "mono4_adhesive 'ours jkr+vdw') and print its rate: the run to count "
                        "instructions of under valgrind (docs/performance.md)")
    p.add_argument("--mpi-only", action="store_true",
                   help="only the 2-rank speed-up (rounds interleaved, median); replaces that row")
    args = p.parse_args(argv)
    common = {"machine": machine(), "engine": f"LAMMPS {LAMMPS_VERSION}", "code_version": deposit.code_version(),
              "date": time.strftime("%Y-%m-%d %H:%M:%S")}
    if args.mpi_only:    # replaces only the MPI row of the table
        replace_rows(args.out, [mpi_row(common, rounds=3, steps=100)],
                     keep=lambda r: r.get("measure") != "mpi_speedup_2_ranks")
        return 0
    if args.beds_only:
        for kind in ("mono4", "sample_a"):
            for model in ("jkr+vdw", "none"):
                print(f"{kind} ({model}): {build_bed(kind, model)}", flush=True)
        return 0
    steps, rounds = (300, 3) if args.quick else (1000, 5)
    if args.one:
        bed, style = WORK / args.one[0], args.one[1]
        if style not in STYLES or not (bed / "result.json").is_file():
            print(f"bench: --one {args.one[0]!r} {style!r}: the bed must be a built bed in {WORK} "
                  f"and the style one of {', '.join(STYLES)}", file=sys.stderr)
            return 2
        rate, n = time_style(bed, json.loads((bed / "result.json").read_text()), style, steps - 50)
        print(f"{args.one[0]}: {style}: {rate:.4g} particle-steps/s, N = {n}, {steps} steps")
        return 0

    def save(rows):    # the YADE rows are bench_yade.py's (make bench runs it next)
        replace_rows(args.out, rows, keep=lambda r: "yade" in r["style"])

    rows = []
    for kind in ("mono4", "sample_a"):
        beds = {m: build_bed(kind, m) for m in ("jkr+vdw", "none")}
        res = {m: json.loads((b / "result.json").read_text()) for m, b in beds.items()}
        rates = {s: [] for s in STYLES}
        for _ in range(rounds):    # interleaved: every style once per round
            for s in STYLES:
                m = bed_model(s)
                rate, n = time_style(beds[m], res[m], s, steps)
                rates[s].append(rate)
        med = {s: statistics.median(v) for s, v in rates.items()}
        for s in STYLES:
            rows.append({**common, "bed": f"{kind} ({'cohesionless' if bed_model(s) == 'none' else 'adhesive'})",
                         "measure": "particle_steps_per_s", "style": s,
                         "n_particles": n, "value": med[s], "repeats": rounds, "steps": steps})
        for ours, native in (("ours none", "native hertz"), ("ours jkr+vdw", "native jkr"),
                             ("ours jkr", "native jkr"), ("ours jkr+vdw", "ours jkr+vdw plain")):
            ratio = med[ours] / med[native]
            rows.append({**common, "bed": kind, "measure": "ratio", "style": f"{ours} / {native}",
                         "n_particles": n, "value": ratio, "repeats": rounds, "steps": steps})
            print(f"{kind}: {ours} / {native} = {ratio:.3f} ({med[ours]:.3e} vs {med[native]:.3e} "
                  f"particle-steps/s, N = {n})", flush=True)
    save(rows)
    # scaling with N (monodisperse bed replicated), ours jkr+vdw
    bed = build_bed("mono4")
    res = json.loads((bed / "result.json").read_text())
    base = res["n_particles"]
    for target in (1000, 4000, 16000, 64000):
        k = max(1, int(round((target / base) ** 0.5)))
        rate, n = time_style(bed, res, "ours jkr+vdw", max(20, steps * 1000 // max(target, 1000)), (k, k))
        rows.append({**common, "bed": "mono4", "measure": "seconds_per_particle_step", "style": "ours jkr+vdw",
                     "n_particles": n, "value": 1.0 / rate, "repeats": 1, "steps": steps})
        print(f"scaling: N = {n}: {1e6 / rate:.3f} us per particle-step", flush=True)
    save(rows)
    rows.append(mpi_row(common, rounds, max(20, steps // 10)))
    save(rows)
    print(f"wrote {args.out}")


def mpi_speedup(rounds: int, steps: int):
    """2 ranks / 1 rank on the mono4 bed replicated to ~64k particles, 1- and 2-rank runs
    interleaved, median of the per-round ratios.  Returns (ratio, n_particles, ratios)."""
    bed = build_bed("mono4")
    res = json.loads((bed / "result.json").read_text())
    base = res["n_particles"]
    k = max(1, int(round((64000 / base) ** 0.5)))
    ratios = [mpi_rate(bed, res, 2, steps, (k, k)) / mpi_rate(bed, res, 1, steps, (k, k))
              for _ in range(rounds)]
    return statistics.median(ratios), base * k * k, ratios


def mpi_row(common: dict, rounds: int, steps: int) -> dict:
    """The results.csv row of the 2-rank speed-up (printed too)."""
    ratio, n, ratios = mpi_speedup(rounds, steps)
    print(f"MPI: 2 ranks / 1 rank = {ratio:.2f} on {n} particles (rounds: "
          + ", ".join(f"{r:.2f}" for r in ratios) + ")", flush=True)
    return {**common, "bed": "mono4", "measure": "mpi_speedup_2_ranks", "style": "ours jkr+vdw",
            "n_particles": n, "value": ratio, "repeats": rounds, "steps": steps}


def replace_rows(path, new_rows, keep):
    """Rewrite results.csv with the existing rows for which keep(row) is true, then
    new_rows (columns of the existing table; missing values left empty)."""
    out = Path(path)
    kept = []
    if out.exists():
        with open(out, newline="") as fh:
            kept = [r for r in csv.DictReader(fh) if keep(r)]
    fields = list(kept[0]) if kept else list(new_rows[0])
    write_csv_atomic(out, [{k: r.get(k, "") for k in fields} for r in kept + new_rows], fields)


if __name__ == "__main__":
    sys.exit(main())
