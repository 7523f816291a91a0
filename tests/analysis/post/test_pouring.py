"""The pouring sweep's analysis (analysis.post.pouring) on a synthetic results table: one
curve per model and release rule, Eq. 12 recovered from points made by it, the RMS to
the measured Phi by hand, the figure and the Markdown."""
from __future__ import annotations

import math

import pandas as pd
import pytest

from analysis.post import pouring
from analysis.sample.psd import load_samples

SAMPLES = load_samples()
SIZES = SAMPLES.loc[list("cdegi"), "mean_d_um"]


def _table(tmp_path):
    """U0 = 1 m/s follows Eq. 12 with Phi_inf 0.64, C = 1.5, alpha = 0.8 exactly; U0 = 0 is
    flat at 0.47 (two seeds, +-0.01); the terminal rule sits 0.05 above the experiment."""
    rows = []
    for s, d in SIZES.items():
        rows.append(dict(sample=s, model="jkr+vdw", mean_d_um=d, phi_mean=0.64 - 1.5 / d ** 0.8,
                         release_velocity_m_s=1.0, release_terminal=False, air_drag="off"))
        for phi in (0.46, 0.48):
            rows.append(dict(sample=s, model="jkr+vdw", mean_d_um=d, phi_mean=phi,
                             release_velocity_m_s=0.0, release_terminal=False, air_drag="off"))
        rows.append(dict(sample=s, model="jkr+vdw", mean_d_um=d, phi_mean=SAMPLES.loc[s, "phi_exp"] + 0.05,
                         release_velocity_m_s=0.0, release_terminal=True, air_drag="schiller-naumann"))
    path = tmp_path / "results.csv"
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_curves_fits_and_distance(tmp_path):
    cells = pouring.curves(_table(tmp_path))
    assert set(cells["model"]) == {"jkr+vdw, U0 = 1 m/s", "jkr+vdw, U0 = 0 m/s",
                                   "jkr+vdw, terminal, schiller-naumann"}
    rest = cells[cells["model"] == "jkr+vdw, U0 = 0 m/s"]
    assert rest["phi"].tolist() == pytest.approx([0.47] * 5) and rest["phi_sem"].tolist() == pytest.approx([0.01] * 5)
    fits = pouring.curve_fits(cells, SAMPLES).set_index("curve")
    u1 = fits.loc["jkr+vdw, U0 = 1 m/s"]
    assert (u1["C"], u1["alpha"]) == (pytest.approx(1.5, rel=1e-6), pytest.approx(0.8, rel=1e-6))
    assert fits.loc["jkr+vdw, terminal, schiller-naumann", "rms_to_experiment"] == pytest.approx(0.05)
    exp = SAMPLES.loc[list("cdegi"), "phi_exp"]
    assert fits.loc["jkr+vdw, U0 = 0 m/s", "rms_to_experiment"] == pytest.approx(
        math.sqrt(((0.47 - exp) ** 2).mean()))


def test_command_line(tmp_path):
    doc = tmp_path / "results.md"
    argv = ["--results", str(_table(tmp_path)), "--figure", str(tmp_path / "fig.png"), "--markdown", str(doc)]
    assert pouring.main(argv) == 0
    text = doc.read_text()
    assert pouring.MARKERS[0] in text and "| experiment | 0.290 | 0.400 | 0.470 | 0.520 | 0.540 |" in text
    assert (tmp_path / "fig.png").exists() and (tmp_path / "fig.pdf").exists()
    assert pouring.main(["--results", str(tmp_path / "none.csv")]) == 2
