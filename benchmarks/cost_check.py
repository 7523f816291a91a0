"""How well the dry-run prices a row before it runs: each finished run of a results folder
priced from every other measured run (leave one out, powderpack.cost.expected_cost), its
measured core-hours against that estimate.

    python benchmarks/cost_check.py [--results results/quick] [--rates 'results/**/result.json']

Prints per run the estimate, the measured core-hours and their ratio, then the median
ratio, the spread of log(ratio) and the ratio of the sums.  Runs nothing.
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from powderpack import cost


def priced_runs(results: Path, rates_glob: str):
    """[(name, estimated core-hours, measured core-hours)] for each finished run of
    ``results``, priced from the other runs the dry-run would use (result.json files
    matching ``rates_glob``, repository-relative, and the checkpoints of unfinished runs
    under results/ past two fall times)."""
    rates = cost.measured_rates((rates_glob,))
    out = []
    for f in sorted(Path(results).resolve().glob("*/result.json")):
        r = json.loads(f.read_text())
        if cost.measured_run(r) is None:
            continue
        others = cost.Rates(tuple(run for run in rates.runs if run.source != str(f.parent)))
        limit = float(r["time_limit_s"]) / float(r["fall_time_s"]) if r.get("time_limit_s") else math.inf
        who = (r.get("sample"), r.get("model"), (r.get("box_factor"), r.get("bed_depth_factor")))
        est = cost.expected_cost(others, who, int(r["n_particles"]), float(r["dt_s"]),
                                 float(r["fall_time_s"]), limit).core_hours
        out.append((f.parent.name, est, float(r["wall_s"]) * float(r.get("mpi_ranks") or 1) / 3600.0))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", default="results/quick", help="the folder of finished runs to price")
    ap.add_argument("--rates", default="results/**/result.json",
                    help="glob of the runs the estimates come from (repository-relative)")
    args = ap.parse_args(argv)
    rows = priced_runs(Path(args.results), args.rates)
    if not rows:
        raise SystemExit(f"--results {args.results}: no finished run (result.json) to price")
    print(f"{'run':<28} {'expected':>9} {'measured':>9} {'ratio':>6}   (core-hours)")
    for name, est, meas in rows:
        print(f"{name:<28} {est:>9.2f} {meas:>9.2f} {meas / est:>6.2f}")
    logs = [math.log(meas / est) for _, est, meas in rows]
    print(f"{len(rows)} runs: median ratio {math.exp(statistics.median(logs)):.2f}, "
          f"spread of log(ratio) {statistics.pstdev(logs):.2f}, sum measured / sum expected "
          f"{sum(m for *_, m in rows) / sum(e for _, e, _ in rows):.2f}")


if __name__ == "__main__":
    main()
