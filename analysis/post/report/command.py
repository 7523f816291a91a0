"""``python -m analysis.post.report``: write the Markdown and HTML report."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from analysis.errors import ParameterError
from analysis.post.report.writer import DEFAULT_CONVERGENCE, DEFAULT_OUT, DEFAULT_PAPER_COST, write_report


def main(argv=None) -> int:
    """``python -m analysis.post.report``: write the Markdown and HTML report."""
    p = argparse.ArgumentParser(prog="python -m analysis.post.report",
                                description="Markdown + HTML report of a study.")
    p.add_argument("--results", default=None, help="results.csv of a batch")
    p.add_argument("--out", default=str(DEFAULT_OUT),
                   help="Markdown output (HTML beside it), default docs/results.md; only "
                        "the part between its generated markers is replaced")
    p.add_argument("--figures", default="figures",
                   help="folder with the figure PNGs (default figures/)")
    p.add_argument("--paper-cost", default=str(DEFAULT_PAPER_COST),
                   help="JSON for 'Cost of the paper preset' (default "
                        "results/paper_cost.json; skipped if absent)")
    p.add_argument("--convergence", default=str(DEFAULT_CONVERGENCE),
                   help="results.csv of studies/convergence.csv (default "
                        "results/convergence/results.csv; skipped if absent)")
    p.add_argument("--quick-scales", default="", metavar="SAMPLE=S,...",
                   help="quick preset's Y_used/Y for samples whose quick run is not in "
                        "--results yet, e.g. a=0.05")
    p.add_argument("--previous", default=None, metavar="RESULTS_CSV",
                   help="a second results.csv (the compared table): its RMS distance to the "
                        "experiment per set beside the present one (skipped if absent)")
    p.add_argument("--convergence-quick", default=None, metavar="RESULTS_CSV",
                   help="results.csv whose stiffness scales mark the quick rows of the "
                        "convergence section (default --results)")
    p.add_argument("--pouring", action="append", default=[], metavar="RESULTS_CSV",
                   help="results.csv of released runs (make adhesion-number, make pouring; "
                        "repeatable): a section on Phi against Ad and <d> each (skipped if "
                        "absent; figures from python -m analysis.post.pouring)")
    p.add_argument("--make-figures", action="store_true",
                   help="make the figures first (python -m analysis.post.figures)")
    p.add_argument("--run-dir", default=None, help="run folder for Fig. 2 (--make-figures)")
    args = p.parse_args(argv)
    prog = "analysis.post.report"
    try:
        from analysis.post.convergence import parse_quick_scales

        extra_quick = parse_quick_scales(args.quick_scales)
        if args.make_figures:
            from analysis.post import figures
            argv_f = ["--out", args.figures]
            if args.results:
                argv_f += ["--results", args.results]
            if args.run_dir:
                argv_f += ["--run-dir", args.run_dir]
            if args.convergence and Path(args.convergence).is_file():
                argv_f += ["--convergence", args.convergence]
            if args.quick_scales:
                argv_f += ["--quick-scales", args.quick_scales]
            if args.previous:
                argv_f += ["--previous", args.previous]
            if args.convergence_quick:
                argv_f += ["--convergence-quick", args.convergence_quick]
            rc = figures.main(argv_f)
            if rc:
                return rc
        md, page = write_report(args.results, args.out, figures_dir=args.figures,
                                paper_cost=args.paper_cost, convergence=args.convergence,
                                quick_scales=extra_quick, previous=args.previous,
                                convergence_quick=args.convergence_quick,
                                pouring=args.pouring)
    except ParameterError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {md}\nwrote {page}")
    return 0
