"""The ``powderpack`` command line.  SI units inside; diameters in um at this edge.

Subcommands (one module each in powderpack/commands/): forces, restitution, capture (the
force law); psd, phi, contacts, run, batch (depositions) and the analysis of their
results.  Bad input: a message naming the value, exit status 2.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from analysis.errors import ParameterError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="powderpack", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("forces", "restitution", "capture", "psd", "phi", "contacts", "run", "batch",
                 "table", "fit", "particles", "remeasure", "structure"):
        importlib.import_module(f"powderpack.commands.{name}").add_parser(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        print(f"powderpack {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
