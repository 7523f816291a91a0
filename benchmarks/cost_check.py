"""How well the dry-run prices a row before it runs: each finished run of a results folder
priced from every other measured run (leave one out, powderpack.cost.expected_cost), its
measured core-hours against that estimate.

    python benchmarks/cost_check.py [--results results/quick] [--rates 'results/**/result.json']
        [--markdown docs/results.md]

Prints per run the estimate, the measured core-hours and their ratio, then the median
ratio, the spread of log(ratio) and the ratio of the sums; with --markdown, that summary
and the runs priced worst go into the file's `make cost-check` section.  Runs nothing.
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

from analysis.post.report.writer import write_generated
from powderpack import cost

# a run outside this band of measured / expected is named in the Markdown summary
NAMED_BAND = (0.6, 1.6)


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
        out.append((f.parent.name, est, cost.core_seconds(r.get("core_s"), r["wall_s"], r.get("mpi_ranks")) / 3600.0))
    return out


def summary(rows) -> str:
    """'the n runs took lo-hi times their estimate, the median, the spread of log(ratio) and
    sum measured / sum expected' of ``rows`` [(name, expected core-h, measured core-h)]."""
    logs = [math.log(meas / est) for _, est, meas in rows]
    return (f"the {len(rows)} runs took {math.exp(min(logs)):.2f}–{math.exp(max(logs)):.2f} times their "
            f"estimate, median {math.exp(statistics.median(logs)):.2f}, standard deviation of "
            f"the log ratio {statistics.pstdev(logs):.2f}, "
            f"{sum(m for *_, m in rows) / sum(e for _, e, _ in rows):.2f} times in sum")


def markdown(rows, results) -> str:
    """The Markdown of the `make cost-check` section: the summary of all ``rows``, of all
    but the one priced worst, and the runs outside :data:`NAMED_BAND`."""
    worst = max(rows, key=lambda r: abs(math.log(r[2] / r[1])))
    text = (f"Each finished run of `{results}` priced from all the other committed runs "
            f"(`make cost-check`, `benchmarks/cost_check.py`; the prices move as runs are "
            f"added): {summary(rows)}")
    if len(rows) > 2:
        rest = summary([r for r in rows if r is not worst]).replace("the ", "the other ", 1)
        text += f"; without `{worst[0]}` ({worst[2]:.2f} core-hours against {worst[1]:.2f}) {rest}"
    named = [r for r in sorted(rows, key=lambda r: r[2] / r[1], reverse=True)
             if not NAMED_BAND[0] <= r[2] / r[1] <= NAMED_BAND[1]]
    if named:
        text += (f". Outside {NAMED_BAND[0]:g}–{NAMED_BAND[1]:g} times their estimate: " +
                 ", ".join(f"`{n}` {m / e:.2f} ({m:.2f} against {e:.2f})" for n, e, m in named))
    return text + ".\n\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", default="results/quick", help="the folder of finished runs to price")
    ap.add_argument("--rates", default="results/**/result.json",
                    help="glob of the runs the estimates come from (repository-relative)")
    ap.add_argument("--markdown", default=None,
                    help="Markdown file whose `make cost-check` section gets the summary")
    args = ap.parse_args(argv)
    rows = priced_runs(Path(args.results), args.rates)
    if not rows:
        raise SystemExit(f"--results {args.results}: no finished run (result.json) to price")
    print(f"{'run':<28} {'expected':>9} {'measured':>9} {'ratio':>6}   (core-hours)")
    for name, est, meas in rows:
        print(f"{name:<28} {est:>9.2f} {meas:>9.2f} {meas / est:>6.2f}")
    print(summary(rows))
    if args.markdown:
        write_generated(args.markdown, markdown(rows, args.results), "cost-check")


if __name__ == "__main__":
    main()
