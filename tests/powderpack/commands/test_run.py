"""`powderpack run`'s options and the batch table's columns come from one source each: the
switches from the parameter table, the samples and presets from theirs."""
from __future__ import annotations

import argparse

from analysis.model import parameters as P


def _options(parser: argparse.ArgumentParser) -> dict:
    return {a.dest: a for a in parser._actions}


def test_cli_and_batch_switches_come_from_the_table():
    from powderpack.commands import law_options
    from powderpack.commands import batch, run

    from analysis.model.variants import DEFAULT_VARIANT, VARIANTS

    law, deposition = argparse.ArgumentParser(), argparse.ArgumentParser()
    law_options.add_law_options(law)
    run.add_run_options(deposition)
    variant = VARIANTS[DEFAULT_VARIANT].switches()
    for parser in (law, deposition):
        options = _options(parser)
        for p in P.SWITCHES:
            assert options[p.attribute].choices == p.choices
            assert options[p.attribute].help.startswith(p.doc)
        # a switch a variant sets is left None, so an explicit option can override it
        assert law_options.switches_from_args(parser.parse_args([])) == variant
        assert options["model"].default == P.PARAMETERS["model"].default
    for p in P.SWITCHES:
        assert batch.column_choices()[p.option] == p.choices
        assert run.RUN_OPTIONS[p.option] == (str, p.doc)


def test_samples_and_presets_have_one_source():
    from analysis.sample.psd import load_samples
    from powderpack.commands import batch, run
    from powderpack.deposit import PRESETS

    parser = argparse.ArgumentParser()
    run.add_run_options(parser)
    options = _options(parser)
    assert options["sample"].choices == tuple(load_samples().index)
    assert options["preset"].choices == tuple(PRESETS)
    assert batch.column_choices()["sample"] == tuple(load_samples().index)
    assert batch.column_choices()["preset"] == tuple(PRESETS)
