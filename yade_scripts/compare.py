"""The cross-check table: YADE rows (results/yade/*/result.json) beside the LAMMPS quick
runs of the same particles (<lammps>/<sample>_<model>_quick_s1/result.json, default
results/quick).

    python3 yade_scripts/compare.py [--lammps results/quick] [--out results/yade/comparison.md]

A pair is compared only when both ran the same particle count at the same stiffness
scale; otherwise its row says what differs (run the YADE row again from `powderpack
particles` of the current preset).

Pure Python (json only); runs in YADE's Python or the venv.  Set I (law hm vs model
none) is the check: |Delta Phi| <= 0.02.  The DMT variant is set beside set II
(JKR) for orientation only: the adhesion laws differ.
"""
import argparse
import json
import os

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOLERANCE = 0.02
PAIRS = {"hm": "none", "hm+dmt": "jkr"}


def load(path):
    with open(path) as fh:
        return json.load(fh)


def rows(lammps_dir):
    ydir = os.path.join(REPO, "results", "yade")
    out = []
    for name in sorted(os.listdir(ydir)):
        f = os.path.join(ydir, name, "result.json")
        if not os.path.exists(f):
            continue
        y = load(f)
        model = PAIRS[y["law"]]
        lf = os.path.join(lammps_dir, f"{y['sample']}_{model.replace('+', '')}_quick_s{y['seed']}",
                          "result.json")
        out.append((y, load(lf) if os.path.exists(lf) else None, model))
    return out


def fmt(r):
    return f"{r['phi_mean']:.3f} ± {r['phi_std']:.3f}"


def mismatch(y, lmp):
    """What makes a YADE row and a LAMMPS run not the same deposition, or None."""
    for key, label in (("n_particles", "N"), ("stiffness_scale", "S")):
        if y.get(key) != lmp.get(key):
            return f"{label} {y.get(key):g} (YADE) vs {lmp.get(key):g} (LAMMPS)"
    return None


def table(lammps_dir):
    lines = ["| sample | N | YADE law | LAMMPS model | Φ YADE | Φ LAMMPS | ΔΦ | check | Φ exact YADE / LAMMPS "
             "| ΔΦ exact | check exact | steps YADE / LAMMPS | sim time (ms) YADE / LAMMPS "
             "| relaxed by YADE / LAMMPS | wall (min) YADE / LAMMPS |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for y, lmp, model in rows(lammps_dir):
        why = "no run" if lmp is None else mismatch(y, lmp)
        if why:
            lines.append(f"| {y['sample']} | {y['n_particles']} | {y['law']} | {model} | {fmt(y)} "
                         f"| (not comparable: {why}) | | | | | | | | | |")
            continue
        d = y["phi_mean"] - lmp["phi_mean"]
        d_exact = y["phi_exact_mean"] - lmp["phi_exact_mean"]

        def verdict(delta):
            out = ("pass" if abs(delta) <= TOLERANCE else "FAIL") if y["law"] == "hm" else "(orientation)"
            return out + ("" if y["relaxed"] else ", YADE not relaxed")
        check, check_exact = verdict(d), verdict(d_exact)
        lines.append(
            f"| {y['sample']} | {y['n_particles']} | {y['law']} | {model} | {fmt(y)} | {fmt(lmp)} | {d:+.3f} | {check} "
            f"| {y['phi_exact_mean']:.3f} / {lmp['phi_exact_mean']:.3f} | {d_exact:+.3f} | {check_exact} "
            f"| {y['steps']:.3g} / {lmp['steps']:.3g} "
            f"| {y['sim_time_s'] * 1e3:.1f} / {lmp['sim_time_s'] * 1e3:.1f} | {y['relaxed_by']} / {lmp['relaxed_by']} "
            f"| {y['wall_s'] / 60:.0f} / {lmp['wall_s'] / 60:.0f} |")
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--lammps", default=os.path.join(REPO, "results", "quick"),
                   help="folder of the LAMMPS quick runs (default results/quick)")
    p.add_argument("--out", default=os.path.join(REPO, "results", "yade", "comparison.md"))
    args = p.parse_args()
    text = table(args.lammps)
    lammps_rel = os.path.relpath(os.path.abspath(args.lammps), REPO)
    with open(args.out, "w") as fh:
        fh.write("# YADE vs LAMMPS, same particles (quick preset, seed 1)\n\n"
                 "Made by `python3 yade_scripts/compare.py` from results/yade/*/result.json and "
                 f"{lammps_rel}/*/result.json.  Φ: Eq. 11 of the bed (particles in flight left out, "
                 "`analysis.sample.packing.bed_packing`; `powderpack remeasure` measures older runs the same "
                 "way), mean ± std over the 4 sub-boxes; Φ exact: the sphere-slab intersection in the same window, "
                 "which does not jump when one large sphere's centre crosses the window edge.  "
                 f"Check: |ΔΦ| ≤ {TOLERANCE} for set I, on both measures.\n\n" + text)
    print(text, end="")


if __name__ == "__main__":
    main()
