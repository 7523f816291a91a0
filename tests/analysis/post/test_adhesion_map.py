"""The adhesion-number map (analysis.post.adhesion_map) on a synthetic results table:
the means and standard errors over seeds, the pairs of cells at equal Ad, the Markdown
spliced into a file without losing the rest of it, and a bad table refused with exit 2."""
from __future__ import annotations

import math

import pandas as pd
import pytest

from analysis.post import adhesion_map
from analysis.post.report import GENERATED_MARKERS

# two seeds per cell; Ad of d = 10 at U0 = 0.1 equals 1.2 times that of d = 20 at 0.1
ROWS = [
    ("jkr", 10, 0.1, 1, 0.40, 120, 100, 12.0), ("jkr", 10, 0.1, 2, 0.42, 130, 100, 12.0),
    ("jkr", 20, 0.1, 1, 0.43, 140, 100, 10.0), ("jkr", 20, 0.1, 2, 0.45, 150, 100, 10.0),
    ("jkr", 20, 3.0, 1, 0.60, 250, 100, 0.01), ("jkr", 20, 3.0, 2, 0.62, 260, 100, 0.01),
]


@pytest.fixture
def results(tmp_path):
    table = pd.DataFrame(ROWS, columns=["model", "diameter_um", "release_velocity_m_s", "seed",
                                        "phi_exact_mean", "n_contacts", "n_particles", "adhesion_number"])
    table["adhesion_number_material"] = 16 * table["adhesion_number"]
    path = tmp_path / "results.csv"
    table.to_csv(path, index=False)
    return path


def test_summary_and_pairs(results):
    """Cell means and s.e. = |a - b| / 2 for two seeds; Z = 2 contacts / N; the one pair
    within a factor 1.5 of Ad is (10 um, 0.1) and (20 um, 0.1), dPhi = +0.03 ± 0.0141."""
    summary = adhesion_map.summarize(adhesion_map.read_runs(results))
    first = summary.iloc[0]
    assert (first["phi"], first["phi_se"]) == (pytest.approx(0.41), pytest.approx(0.01))
    assert (first["z"], first["z_se"]) == (pytest.approx(2.5), pytest.approx(0.1))
    pairs = adhesion_map.same_ad_pairs(summary)
    assert len(pairs) == 1
    assert pairs.iloc[0]["dphi"] == pytest.approx(0.03)
    assert pairs.iloc[0]["dphi_se"] == pytest.approx(math.hypot(0.01, 0.01))
    unscaled = adhesion_map.summarize(adhesion_map.read_runs(results), "adhesion_number_material")
    assert unscaled["ad"].tolist() == pytest.approx([192.0, 160.0, 0.16])


def test_command_line(results, tmp_path):
    """The summary, the figure (PNG and PDF) and the Markdown between the markers, the rest
    of the file kept (appended once, replaced the second time)."""
    doc = tmp_path / "results.md"
    doc.write_text("# Results\n\nkept\n")
    argv = ["--results", str(results), "--figure", str(tmp_path / "fig.png"), "--markdown", str(doc)]
    assert adhesion_map.main(argv) == 0
    assert adhesion_map.main(argv) == 0
    text = doc.read_text()
    assert text.startswith("# Results\n\nkept\n") and text.count(GENERATED_MARKERS[0].format("adhesion-number")) == 1
    assert "| jkr | 10 | 0.1 | 2 | 12 | 0.410 ± 0.010 | 2.50 ± 0.10 |" in text
    assert (tmp_path / "fig.png").exists() and (tmp_path / "fig.pdf").exists()
    assert (tmp_path / "summary.csv").exists()


def test_bad_table(tmp_path, capsys):
    path = tmp_path / "results.csv"
    pd.DataFrame({"model": ["jkr"], "phi_exact_mean": [0.4]}).to_csv(path, index=False)
    assert adhesion_map.main(["--results", str(path), "--figure", str(tmp_path / "f.png")]) == 2
    assert "no column diameter_um" in capsys.readouterr().err
