"""The figures (analysis.post.figures), made without LAMMPS from the committed small data: a
synthetic results table (tests/data/results_small.csv, 3 models x 4 samples, one run not
relaxed) and a tiny synthetic deposition (tests/data/run_small: 30 spheres, start / during /
final)."""
from __future__ import annotations

import json
import shutil

import pytest

from analysis.errors import ParameterError
from analysis.post import figures
from analysis.post.fit import read_results
from tests.helpers.data import DATA, RESULTS_SMALL, RUN_SMALL

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _check_pair(paths):
    png, pdf = paths
    assert png.suffix == ".png" and pdf.suffix == ".pdf"
    assert png.stat().st_size > 10_000 and pdf.stat().st_size > 2_000
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert pdf.read_bytes()[:5] == b"%PDF-"


def test_figures_main_makes_all_four(figure_dir):
    for stem in figures.FIGURE_STEMS.values():
        _check_pair((figure_dir / f"{stem}.png", figure_dir / f"{stem}.pdf"))


def test_find_snapshots():
    paths = figures.find_snapshots(RUN_SMALL)
    assert [p.name for p in paths] == ["snap_000.dump", "snap_001.dump", "final.dump"]
    assert figures.default_run_dir(RESULTS_SMALL) == RUN_SMALL
    assert figures.find_snapshots(DATA / "no_such_run") == []


def test_figure_deposition_with_times(tmp_path):
    """With result.json (dt_s) the panels get times; colour by z works too; a folder with
    no dumps is a ParameterError."""
    run = tmp_path / "run"
    shutil.copytree(RUN_SMALL, run)
    (run / "result.json").write_text(json.dumps({"dt_s": 1.6e-8, "sample": "i",
                                                 "model": "jkr+vdw", "n_particles": 30}))
    _check_pair(figures.figure_deposition(run, tmp_path / "fig2", color_by="z"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(ParameterError, match="at least two dumps"):
        figures.figure_deposition(tmp_path / "empty", tmp_path / "x")


def test_figure_phi_missing_models(tmp_path):
    """Fig. 3 with only set III, with only set I (no set III fit), and experiment only."""
    df = read_results(RESULTS_SMALL)
    _check_pair(figures.figure_phi(df[df["model"] == "jkr+vdw"], tmp_path / "iii"))
    _check_pair(figures.figure_phi(df[df["model"] == "none"], tmp_path / "i"))
    _check_pair(figures.figure_phi(df[df["model"] == "jkr+vdw"].iloc[:2], tmp_path / "two"))
    _check_pair(figures.figure_phi(None, tmp_path / "exp"))


def test_figures_main_skips_fig2_without_snapshots(tmp_path, capsys):
    """A results table whose runs are not next to it: Fig. 2 skipped with a message."""
    table = tmp_path / "results.csv"
    shutil.copy(RESULTS_SMALL, table)
    out = tmp_path / "figs"
    assert figures.main(["--results", str(table), "--out", str(out)]) == 0
    assert "Fig. 2 skipped" in capsys.readouterr().err
    assert not (out / "fig2_deposition.png").exists()
    assert (out / "fig3_phi.png").stat().st_size > 0
