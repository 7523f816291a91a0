"""The command line (powderpack.cli): bad input is refused by a message that names the
parameter and its value, and every subcommand prints its help."""
from __future__ import annotations

import re

import pytest


@pytest.mark.parametrize("argv,pattern", [
    (["forces", "--d1", "0", "--d2", "4", "--csv", "x.csv"], r"\bd1='?0'?(?![\d.])"),
    (["forces", "--d1", "-4", "--d2", "4", "--csv", "x.csv"], r"\bd1='?-4'?(?![\d.])"),
    (["forces", "--model", "lj", "--d1", "4", "--d2", "4", "--csv", "x.csv"], r"--model: invalid choice: 'lj'"),
    (["restitution", "--d", "4", "--v", "1", "--restitution", "1.5"], r"restitution( e)?=1\.5(?![\d.])"),
    (["restitution", "--d", "4", "--v", "1", "--restitution", "0"], r"restitution( e)?=0(\.0)?(?![\d.])"),
    (["capture", "--d1", "4", "--d2", "4", "--material", "nonexistent.csv"], r"nonexistent\.csv does not exist"),
    (["forces", "--vdw-contact", "maybe", "--d1", "4", "--d2", "4", "--csv", "x.csv"],
     r"--vdw-contact: invalid choice: 'maybe'"),
    (["run", "--sample", "i", "--vdw-contact", "sometimes"], r"--vdw-contact: invalid choice: 'sometimes'"),
    (["run", "--sample", "i", "--material", "nonexistent.csv"], r"nonexistent\.csv does not exist"),
])
def test_cli_rejects_bad_input(tmp_path, monkeypatch, capsys, argv, pattern):
    """Exit status 2 and an error line that names the parameter and the bad value.  Only
    the last line of stderr counts: the usage above it names every option of the
    subcommand, so it would match any option's name.  In process (powderpack.cli.main),
    before anything starts LAMMPS."""
    from powderpack.cli import main

    monkeypatch.chdir(tmp_path)
    try:
        status = main(argv)
    except SystemExit as exc:    # argparse's own errors
        status = exc.code
    assert status == 2
    error = capsys.readouterr().err.strip().splitlines()[-1]
    assert error.startswith(f"powderpack {argv[0]}: error:") and re.search(pattern, error), error
    assert not (tmp_path / "x.csv").exists()


def test_every_subcommand_prints_its_help(capsys):
    """`powderpack CMD --help` exits 0 and names the command for every subcommand: argparse
    %-formats each help string, so a bare '%' in one crashes `run --help` and
    `particles --help`."""
    from powderpack.cli import build_parser, main
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    assert len(sub.choices) >= 12
    for name in sub.choices:
        with pytest.raises(SystemExit) as exc:
            main([name, "--help"])
        assert exc.value.code == 0, name
        assert f"powderpack {name}" in capsys.readouterr().out, name


def test_every_option_help_gives_its_default(capsys):
    """An option with a default (a number, a name, True) ends its help with it, or says it
    in its own words; every positional argument of `batch` has a help text."""
    from powderpack.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, parser in sub.choices.items():
        text = " ".join(parser.format_help().split())
        for action in parser._actions:
            if action.option_strings and action.default not in (None, False, [], "==SUPPRESS=="):
                words = " ".join((action.help or "").split())
                assert "default" in words or f"(default: {action.default})" in text, (name, action.dest)
    batch = sub.choices["batch"]
    assert all(a.help for a in batch._actions), [a.dest for a in batch._actions if not a.help]
