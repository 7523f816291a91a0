"""``powderpack psd``: reconstructed size distribution of a sample versus its published numbers.

Usage::

    powderpack psd --sample a [--truncate-um X] [--json]
    powderpack psd --file my_psd.csv [--truncate-um X] [--json]

``--sample`` fits the log-Johnson-S_B reconstruction (analysis.sample.psd) to the published d1,
d50, d99 and <d> of ``data/samples.csv``; ``--file`` reads a tabulated PSD (columns
``d_um`` and ``q3`` or ``Q3``).  The fine tail is truncated at ``--truncate-um``
(default: the sample's d1, i.e. its 1 % mass quantile; 0 disables the truncation) and
the lost mass fraction is reported.
"""
from __future__ import annotations

import json
import math
import sys

from analysis.errors import ParameterError
from analysis.sample.psd import PSD_SHAPES, UM, psd_summary, read_psd_csv, reconstruct, shape_options

PROG = "powderpack psd"


def add_parser(subparsers):
    """Add the ``psd`` subcommand to an ``argparse`` subparsers object; returns its parser."""
    p = subparsers.add_parser(
        "psd", help="reconstructed particle-size distribution vs published numbers",
        description=__doc__.split("\n\n")[0])
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--sample", metavar="{a..i}", help="published sample letter")
    src.add_argument("--file", metavar="F",
                     help="CSV with columns d_um and q3 (density) or Q3 (cumulative)")
    p.add_argument("--truncate-um", type=float, default=None, metavar="X",
                   help="lower truncation size in um (default: d1 of the sample; 0: none)")
    p.add_argument("--shape", choices=tuple(PSD_SHAPES), default="exact",
                   help="exact: meets the four published numbers (may be U-shaped); "
                        "unimodal: single-peaked, misses <d> by 0.5-3.3 %%")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)
    return p


def _summary(args):
    cut_m = None if args.truncate_um is None else args.truncate_um * UM
    if args.truncate_um is not None and not (math.isfinite(args.truncate_um)
                                             and args.truncate_um >= 0):
        raise ParameterError(f"--truncate-um={args.truncate_um!r} must be >= 0")
    if args.sample is not None:
        psd = reconstruct(args.sample, d_cut_m=cut_m, **shape_options(args.shape))
    else:
        psd = read_psd_csv(args.file)
        if cut_m is None:  # default: the table's own 1 % mass quantile ("d1")
            cut_m = float(psd.quantile(0.01))
        psd = psd.truncated(cut_m)
    return psd_summary(psd)


def _fmt(x, spec):
    return "-" if x is None else format(x, spec)


def _table(s):
    lines = [f"{s['label']}: {s['family']}",
             f"{'':10s}{'reconstructed':>14s}{'published':>12s}{'rel. error':>12s}"]
    for key, name in (("d1", "d1"), ("d50", "d50"), ("d99", "d99"), ("mean_d", "<d>")):
        err = s[f"rel_err_{key}"]
        lines.append(f"{name + ' / um':10s}{s[key + '_um']:14.4f}"
                     f"{_fmt(s['published_' + key + '_um'], '12.4f'):>12s}"
                     f"{'-' if err is None else f'{round(100 * err, 3) + 0.0:+.3f} %':>12s}")
    cut = s["d_cut_um"]
    cut_txt = "none" if cut is None else f"d >= {cut:.4g} um"
    lines.append(f"truncation: {cut_txt}, lost mass fraction "
                 f"{s['lost_mass_fraction']:.5f}; <d> of the truncated PSD "
                 f"{s['truncated_mean_d_um']:.4f} um")
    return "\n".join(lines)


def run(args) -> int:
    """Execute ``powderpack psd``; returns the exit status (2 on bad input)."""
    try:
        summary = _summary(args)
    except ParameterError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(_table(summary))
    return 0
