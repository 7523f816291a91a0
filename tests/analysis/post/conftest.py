"""Fixtures of the post-processing tests."""
from __future__ import annotations

import pytest

from analysis.post import figures
from tests.helpers.data import RESULTS_SMALL, convergence_table


@pytest.fixture(scope="package")
def figure_dir(tmp_path_factory):
    """Figs. 1-4 made by the command line from the committed small data (Fig. 4 from a
    synthetic convergence table); the default run folder of Fig. 2 is the jkr+vdw run of
    sample i named in the table (run_small)."""
    out = tmp_path_factory.mktemp("figures")
    table = convergence_table(out)
    assert figures.main(["--results", str(RESULTS_SMALL), "--out", str(out),
                         "--convergence", str(table)]) == 0
    return out
