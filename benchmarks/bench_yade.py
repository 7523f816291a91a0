"""`make bench`, when YADE is installed: YADE's Hertz-Mindlin against our law (model
none) on the same settled beds as benchmarks/bench.py, at the same stiffness and dt.

For each cohesionless bed (built and cached by bench.build_bed(kind, "none")):
1. YADE: yade_scripts/bench.py in a `yade -j1` subprocess (one thread; the bed from the
   bed's final.dump, at rest, tiled k x k where YADE's periodic cell needs it, and ours
   tiled alike (sample_a: 2 x 2); Ip2_FrictMat_FrictMat_MindlinPhys +
   Law2_ScGeom_MindlinPhys_Mindlin, the floor and damping of yade_scripts/deposit.py);
   the median of ROUNDS timed runs of STEPS steps, start-up excluded.
2. Ours: bench.time_style(bed, "ours none"), ROUNDS times, median.
Rows "yade hertz-mindlin" (particle_steps_per_s) and "ours none / yade hertz-mindlin"
(ratio; target >= 3) replace earlier YADE rows of benchmarks/results.csv; bench.py's rows
are kept.

    python benchmarks/bench_yade.py [--quick]
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

from analysis.paths import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT))    # run as a script, like bench.py
from benchmarks.bench import BENCH, build_bed, machine, replace_rows, time_style  # noqa: E402
from powderpack import deposit  # noqa: E402

YADE_STYLE = "yade hertz-mindlin"
TARGET = 3.0


def replication(bed: Path) -> int:
    """k for a k x k lateral tiling whose period exceeds twice (largest sphere + the
    collider's sweep distance): YADE refuses smaller periodic cells (sample_a: k = 2)."""
    sys.path.insert(0, str(REPO_ROOT / "yade_scripts"))
    import ppyade

    data = ppyade.read_data_file(bed / "particles.data")
    need = 2.0 * (data["diameters"].max() + 0.5 * data["diameters"].min())
    return max(1, math.ceil(need / min(data["lx"], data["ly"]) * 1.001))


def yade_rate(bed: Path, steps: int, rounds: int, k: int) -> dict:
    yade = shutil.which("yade")
    if yade is None:
        raise SystemExit("bench_yade: yade is not installed (make yade)")
    cmd = [yade, "-j1", "-n", "-x", str(REPO_ROOT / "yade_scripts" / "bench.py"), str(bed), str(steps),
           str(rounds), str(k)]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=3600, cwd=REPO_ROOT)
    for line in out.stdout.splitlines():
        if line.startswith("RATE "):
            return json.loads(line[len("RATE "):])
    raise RuntimeError(f"yade bench failed:\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}")


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true", help="fewer steps and rounds")
    p.add_argument("--out", default=str(BENCH / "results.csv"))
    args = p.parse_args(argv)
    steps, rounds = (300, 3) if args.quick else (1000, 5)
    stamp = time.strftime("%Y-%m-%d %H:%M:%S")
    code = deposit.code_version()
    rows = []
    for kind in ("mono4", "sample_a"):
        bed = build_bed(kind, "none")    # the cohesionless bed: YADE's law has no adhesion
        res = json.loads((bed / "result.json").read_text())
        k = replication(bed)
        y = yade_rate(bed, steps, rounds, k)
        ours = statistics.median(time_style(bed, res, "ours none", steps, (k, k))[0] for _ in range(rounds))
        ratio = ours / y["particle_steps_per_s"]
        common = {"machine": machine(), "code_version": code, "date": stamp,
                  "bed": kind if k == 1 else f"{kind} x{k}x{k}",
                  "n_particles": y["n_particles"], "repeats": rounds, "steps": steps}
        rows.append({**common, "engine": y["engine"], "measure": "particle_steps_per_s", "style": YADE_STYLE,
                     "value": y["particle_steps_per_s"]})
        rows.append({**common, "engine": f"{y['engine']} vs LAMMPS", "measure": "ratio",
                     "style": f"ours none / {YADE_STYLE}", "value": ratio})
        print(f"{kind}: ours none / {YADE_STYLE} = {ratio:.2f} ({ours:.3e} vs {y['particle_steps_per_s']:.3e} "
              f"particle-steps/s, N = {y['n_particles']}, {y['contacts']} YADE contacts; target >= {TARGET:g}: "
              f"{'met' if ratio >= TARGET else 'NOT met'})", flush=True)
    replace_rows(args.out, rows, keep=lambda r: "yade" not in r["style"])
    print(f"wrote {args.out}")


if __name__ == "__main__":
    sys.exit(main())
