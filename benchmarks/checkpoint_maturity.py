"""How young a checkpoint may be and still price its sample: for each finished run of a
results folder, the mean cost per simulated time up to x fall times against the whole
run's, from the progress lines of its run.log (simulated time, fall time, wall time,
which carries over a resume).

    python benchmarks/checkpoint_maturity.py [--results results/quick]

N and dt are fixed within a run, so this is also the ratio of the cost per particle-step
so far to the run's mean.  Prints, at 0.5, 1, 1.5 and 2 fall times, the median ratio,
its range and the number of runs that got that far.  Runs nothing.
"""
from __future__ import annotations

import argparse
import re
import statistics
from pathlib import Path

PROGRESS = re.compile(r"t = ([\d.]+) ms \(fall ([\d.]+) ms.*?wall ([\d.]+) (s|min|h)\b")
SECONDS = {"s": 1.0, "min": 60.0, "h": 3600.0}
AGES_FALLS = (0.5, 1.0, 1.5, 2.0)


def progress(run_log: Path) -> list[tuple[float, float]]:
    """[(simulated time in fall times, wall seconds so far)] of a run.log, in time order."""
    points = [(float(t) / float(fall), float(wall) * SECONDS[unit])
              for t, fall, wall, unit in PROGRESS.findall(run_log.read_text(errors="replace"))]
    return sorted(points)


def cost_so_far(points, age_falls: float) -> float | None:
    """The mean cost per simulated time up to ``age_falls`` over the whole run's; None where
    the run ended before that age or has no progress line at or before it."""
    before = [p for p in points if p[0] <= age_falls]
    if not before or points[-1][0] <= age_falls:
        return None
    (x, wall), (x_end, wall_end) = before[-1], points[-1]
    return (wall / x) / (wall_end / x_end)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", default="results/quick", help="the folder of finished runs")
    args = ap.parse_args(argv)
    logs = [f.parent / "run.log" for f in sorted(Path(args.results).glob("*/result.json"))
            if (f.parent / "run.log").exists()]
    if not logs:
        raise SystemExit(f"--results {args.results}: no finished run with a run.log")
    runs = [progress(f) for f in logs]
    for age in AGES_FALLS:
        ratios = [r for r in (cost_so_far(p, age) for p in runs if p) if r is not None]
        if ratios:
            print(f"at {age:g} fall times: cost so far / whole run's, median {statistics.median(ratios):.2f}, "
                  f"range {min(ratios):.2f}-{max(ratios):.2f}, {len(ratios)} of {len(logs)} runs")


if __name__ == "__main__":
    main()
