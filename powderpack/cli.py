"""The ``powderpack`` command line.  SI units inside; diameters in um at this edge.

Subcommands (one module each in powderpack/commands/): forces, restitution, capture (the
force law); psd, phi, contacts, run, batch (depositions) and the analysis of their
results.  Bad input: a message naming the value, exit status 2.
"""
from __future__ import annotations

import argparse
import errno
import importlib
import sys

from analysis.errors import ParameterError


class DefaultsHelpFormatter(argparse.HelpFormatter):
    """Help that ends each option with its default, unless the option has none (None,
    False, an empty list) or its help already says it."""

    def _get_help_string(self, action):
        text = (action.help or "").strip()
        default = action.default
        if ("default" in text or default in (None, False, [], argparse.SUPPRESS)
                or not action.option_strings):
            return text
        return f"{text} (default: %(default)s)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="powderpack", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("forces", "restitution", "capture", "psd", "phi", "contacts", "run", "batch",
                 "table", "fit", "particles", "remeasure", "structure"):
        importlib.import_module(f"powderpack.commands.{name}").add_parser(sub)
    for command in sub.choices.values():
        command.formatter_class = DefaultsHelpFormatter
        for action in command._actions:    # an option without help still shows its default
            if not action.help and action.default not in (None, False, [], argparse.SUPPRESS):
                action.help = "(default: %(default)s)"
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        print(f"powderpack {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:    # an output that cannot be written: one line, not a traceback
        full = exc.errno in (errno.ENOSPC, errno.EDQUOT)
        where = f" {exc.filename}" if exc.filename else ""
        print(f"powderpack {args.command}: error: cannot write{where}: {exc.strerror or exc}"
              + (" (the disk is full: free space, then rerun to continue)" if full else ""),
              file=sys.stderr)
        return 3 if full else 2


if __name__ == "__main__":
    sys.exit(main())
