"""A parser of the psd, phi and contacts subcommands, and a call of one of them in process."""
from __future__ import annotations

import argparse

from powderpack.commands import contacts as contacts_cmd
from powderpack.commands import phi as phi_cmd
from powderpack.commands import psd as psd_cmd


def make_parser():
    ap = argparse.ArgumentParser(prog="powderpack")
    sp = ap.add_subparsers(dest="command")
    psd_cmd.add_parser(sp)
    phi_cmd.add_parser(sp)
    contacts_cmd.add_parser(sp)
    return ap


def run_cli(argv):
    args = make_parser().parse_args(argv)
    return args.func(args)
