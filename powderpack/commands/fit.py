"""``powderpack fit``: fit STUDY.md Eq. 12, ``Phi = Phi_inf - C / <d>^alpha`` (<d> in um).

Usage::

    powderpack fit --experiment [--free-phi-inf] [--phi-inf 0.64] [--json]
    powderpack fit RESULTS.csv --model jkr+vdw [--free-phi-inf] [--no-weights]
                   [--relaxed-only] [--json]

``--experiment`` fits the measured packing fractions of ``data/samples.csv``; with a
results table (``results.csv`` of ``powderpack batch``) the runs of one model set are
fitted, one point per sample (its mean over the seeds), weighted by the set's pooled
seed scatter (:func:`analysis.post.fit.seed_sigma`).  ``Phi_inf`` is fixed (default 0.64) unless ``--free-phi-inf``.
``--json`` prints ``phi_inf, phi_inf_err, C, C_err, alpha, alpha_err, r, rms, n, determined,
phi_const, phi_const_err, ...`` (``determined`` false: the data fix only their mean
``phi_const``, see :mod:`analysis.post.fit`).
"""
from __future__ import annotations

import json
import math
import sys

from analysis.errors import ParameterError

PROG = "powderpack fit"


def add_parser(subparsers):
    """Add the ``fit`` subcommand to an ``argparse`` subparsers object; returns its parser."""
    from analysis.post.fit import MODELS, PHI_INF_DEFAULT

    p = subparsers.add_parser("fit", help="fit Eq. 12 (Phi vs <d>) to the experiment or a "
                                          "results table", description=__doc__.split("\n\n")[0])
    p.add_argument("results", nargs="?", metavar="RESULTS.csv",
                   help="results table of a batch (omit with --experiment)")
    p.add_argument("--experiment", action="store_true",
                   help="fit the measured packing fractions (data/samples.csv)")
    p.add_argument("--model", choices=MODELS, default=None,
                   help="model set whose runs are fitted (with RESULTS.csv)")
    p.add_argument("--phi-inf", type=float, default=PHI_INF_DEFAULT,
                   help=f"fixed Phi_inf (start value with --free-phi-inf), default "
                        f"{PHI_INF_DEFAULT}")
    p.add_argument("--free-phi-inf", action="store_true", help="fit Phi_inf too")
    p.add_argument("--no-weights", action="store_true",
                   help="do not weight the samples by their seed scatter")
    p.add_argument("--relaxed-only", action="store_true",
                   help="leave out runs that hit the time limit before relaxing")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)
    return p


def _fit(args):
    from analysis.post.fit import fit_experiment, fit_results

    if not math.isfinite(args.phi_inf):
        raise ParameterError(f"--phi-inf={args.phi_inf!r} must be a finite number")
    if args.experiment:
        if args.results is not None or args.model is not None:
            raise ParameterError("give either --experiment or RESULTS.csv --model MODEL, "
                                 "not both")
        return fit_experiment(phi_inf=args.phi_inf, free_phi_inf=args.free_phi_inf), \
            "data/samples.csv"
    if args.results is None:
        raise ParameterError("give --experiment or a results table RESULTS.csv with --model")
    if args.model is None:
        raise ParameterError(f"{args.results}: name the model set to fit with --model "
                             "(none, jkr or jkr+vdw)")
    f = fit_results(args.results, args.model, phi_inf=args.phi_inf,
                    free_phi_inf=args.free_phi_inf, use_sigma=not args.no_weights,
                    relaxed_only=args.relaxed_only)
    return f, str(args.results)


def run(args) -> int:
    """Execute ``powderpack fit``; returns the exit status (2 on bad input)."""
    try:
        f, source = _fit(args)
    except ParameterError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        out = f.as_dict()
        out["source"] = source
        print(json.dumps(out, indent=2))
        return 0
    what = "experiment" if args.experiment else f"model {f.label}"
    w = f.weighting or ("weighted" if f.weighted else "unweighted")
    print(f"Eq. 12 fit, Phi = Phi_inf - C / <d>^alpha (<d> in um), {what} ({source}), "
          f"{f.n} points, {w}:")
    if f.above_phi_inf:
        how = ("the fit runs to alpha -> inf and its covariance is singular" if f.step
               else "the fit runs to C < 0")
        print(f"  C and alpha are not determined: {how}; the data above the finest size "
              f"lie at or above the fixed Phi_inf = {f.phi_inf:g} (mean {f.phi_const:.4f} +- "
              f"{f.phi_const_err:.4f}), which Eq. 12 with C > 0 cannot reach.")
    elif f.step:
        print(f"  Phi_inf, C and alpha are not determined: the fit runs to alpha -> inf, a "
              f"step at the finest size, and its covariance is singular. The data fix only "
              f"the plateau, Phi_inf = {f.phi_const:.4f} +- {f.phi_const_err:.4f}.")
    elif not f.determined:
        print(f"  Phi_inf, C and alpha are not determined: the fit runs to alpha -> "
              f"{f.alpha:.2g}, where Eq. 12 is the constant Phi_inf - C, and its covariance "
              f"is singular. The data fix only their mean, Phi = {f.phi_const:.4f} +- "
              f"{f.phi_const_err:.4f}.")
    elif f.free_phi_inf:
        print(f"  Phi_inf = {f.phi_inf:.4f} +- {f.phi_inf_err:.4f}")
    else:
        print(f"  Phi_inf = {f.phi_inf:g} (fixed)")
    if f.determined:
        print(f"  C       = {f.C:.4g} +- {f.C_err:.2g} um^alpha")
        print(f"  alpha   = {f.alpha:.4g} +- {f.alpha_err:.2g}")
    print(f"  r = {f.r:.4f} (Pearson, data vs fit), rms residual = {f.rms:.4f}")
    return 0
