"""Packing under a release speed (analysis.post.pouring) on synthetic tables with known
answers: the release rule of a run, the cells (seed mean, standard error, Ad), each curve's
Eq. 12 fit and RMS to the experiment, the two figures, the command line and the report
section."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.errors import ParameterError
from analysis.post import pouring, report
from analysis.post.fit import eq12
from analysis.sample.psd import load_samples

SAMPLES = load_samples()
SIZES = SAMPLES.loc[list("cdegi"), "mean_d_um"]


def _run(bed, model, u0, seed, phi, ad, **extra):
    """One released run: ``bed`` a sample letter or a diameter in um (a one-size bed)."""
    one_size = not isinstance(bed, str)
    return {"name": f"{bed}_{model}_{u0}_s{seed}", "sample": "" if one_size else bed,
            "diameter_um": float(bed) if one_size else math.nan, "model": model, "seed": seed,
            "mean_d_um": float(bed) if one_size else float(SAMPLES.loc[bed, "mean_d_um"]),
            "release_velocity_m_s": u0, "phi_mean": phi, "phi_exact_mean": phi, "phi_std": 0.01,
            "impact_speed_m_s": (u0 if u0 == u0 else 0.0) + 0.1, "adhesion_number": 0.01 * ad,
            "adhesion_number_material": ad, "relaxed": True, **extra}


def _sweep():
    """U0 = 1 m/s lies on Eq. 12 (Phi_inf 0.64, C 1.5, alpha 0.8) with seeds +-0.01 on c-i;
    from rest (blank U0) 0.05 above the experiment, one seed; a one-size bed of 5 um at
    U0 = 0.3 with seeds 0.40 and 0.44 and Ad 2.0 and 2.2; one run released at the terminal
    speed with Schiller-Naumann drag."""
    rows = []
    for s, d in SIZES.items():
        p = float(eq12(d, 0.64, 1.5, 0.8))
        rows += [_run(s, "jkr+vdw", 1.0, k, p + dp, 1.0 / d) for k, dp in ((1, -0.01), (2, 0.01))]
        rows.append(_run(s, "jkr+vdw", math.nan, 1, SAMPLES.loc[s, "phi_exp"] + 0.05, 30.0 / d))
    rows += [_run(5, "jkr", 0.3, 1, 0.40, 2.0), _run(5, "jkr", 0.3, 2, 0.44, 2.2)]
    rows.append(_run("i", "jkr+vdw", 0.0, 1, 0.55, 5.0, release_terminal=True,
                     air_drag="schiller-naumann"))
    return pd.DataFrame(rows)


def test_rule_label():
    """A blank or zero U0 is the release from rest; drag is named when on; a terminal
    release names its drag law."""
    assert pouring.rule_label({"release_velocity_m_s": math.nan}) == "U0 = 0 m/s"
    assert pouring.rule_label({"release_velocity_m_s": 1.5, "air_drag": "off"}) == "U0 = 1.5 m/s"
    assert pouring.rule_label({"release_velocity_m_s": 0.3, "air_drag": "stokes"}) == \
        "U0 = 0.3 m/s, drag stokes"
    assert pouring.rule_label({"release_terminal": "True", "air_drag": "schiller-naumann"}) == \
        "terminal speed, drag schiller-naumann"


def test_summary_cells():
    """The 5 um bed: Phi 0.42 (mean of 0.40, 0.44), standard error 0.02 (SD 0.0283 over
    sqrt 2), two seeds, Ad 2.1 (mean of 2.0, 2.2), bed named '5 µm'; sample i from rest: one
    seed, no standard error; the terminal run a cell of its own with U0 NaN.  A table
    without the release columns is refused, naming the column."""
    cells = pouring.summary(_sweep())
    bed = cells[cells["sample"] == "5 µm"].iloc[0]
    assert (bed["phi"], bed["phi_sem"], bed["n_seeds"], bed["ad"]) == (
        pytest.approx(0.42, abs=1e-12), pytest.approx(0.02, abs=1e-12), 2,
        pytest.approx(2.1, abs=1e-12))
    assert bed["rule"] == "U0 = 0.3 m/s" and bed["u0_m_s"] == pytest.approx(0.3)
    rest = cells[(cells["sample"] == "i") & (cells["rule"] == "U0 = 0 m/s")].iloc[0]
    assert rest["n_seeds"] == 1 and np.isnan(rest["phi_sem"]) and rest["u0_m_s"] == 0.0
    assert rest["phi"] == pytest.approx(SAMPLES.loc["i", "phi_exp"] + 0.05)
    term = cells[cells["rule"] == "terminal speed, drag schiller-naumann"]
    assert len(term) == 1 and np.isnan(term["u0_m_s"].iloc[0])
    assert len(cells) == 5 + 5 + 1 + 1
    with pytest.raises(ParameterError, match="adhesion_number_material"):
        pouring.summary(_sweep().drop(columns="adhesion_number_material"))


def test_summary_cost():
    """The cost of a run without CPU time is wall time x MPI ranks: the 5 um bed's two
    seeds at 120 s on 2 ranks and 300 s on 1 rank cost 4 and 5 core-minutes, 4.5 on
    average; without ``mpi_ranks`` every run counts one rank (2 and 5: 3.5; c at U0 =
    1 m/s, 60 s: 1); a run with CPU time counts that (c at 1 m/s, 30 core-s: 0.5)."""
    runs = _sweep()
    runs["wall_s"], runs["mpi_ranks"] = 60.0, 1
    bed = (runs["diameter_um"] == 5) & (runs["seed"] == 1)
    runs.loc[bed, ["wall_s", "mpi_ranks"]] = 120.0, 2
    runs.loc[(runs["diameter_um"] == 5) & (runs["seed"] == 2), "wall_s"] = 300.0
    cells = pouring.summary(runs)
    assert cells.loc[cells["sample"] == "5 µm", "core_min"].iloc[0] == pytest.approx(4.5)
    alone = pouring.summary(runs.drop(columns="mpi_ranks"))
    assert alone.loc[alone["sample"] == "5 µm", "core_min"].iloc[0] == pytest.approx(3.5)
    assert alone.loc[(alone["sample"] == "c") & (alone["rule"] == "U0 = 1 m/s"),
                     "core_min"].iloc[0] == pytest.approx(1.0)
    c1 = (runs["sample"] == "c") & (runs["release_velocity_m_s"] == 1.0)
    timed = pouring.summary(runs.assign(core_s=np.where(c1, 30.0, np.nan)))
    assert timed.loc[(timed["sample"] == "c") & (timed["rule"] == "U0 = 1 m/s"),
                     "core_min"].iloc[0] == pytest.approx(0.5)


def test_curve_fits_and_distance():
    """U0 = 1 m/s: Eq. 12 (Phi_inf fixed) recovers C = 1.5 and alpha = 0.8 (to 1e-6) from
    seed means on the curve, weighted by the pooled seed SD (0.01 sqrt 2) over sqrt 2, so
    the sigmas are absolute; from rest: RMS to the experiment 0.05 exactly; the terminal
    curve (one sample) has no fit and says why; the one-size bed is no published sample."""
    fits = pouring.curve_fits(pouring.summary(_sweep()), SAMPLES).set_index("rule")
    u1 = fits.loc["U0 = 1 m/s"]
    assert (u1["fit"].C, u1["fit"].alpha) == (pytest.approx(1.5, rel=1e-6),
                                              pytest.approx(0.8, rel=1e-6))
    assert u1["fit"].absolute_sigma and "pooled seed SD 0.0141" in u1["fit"].weighting
    d = SIZES.to_numpy(float)
    assert u1["rms"] == pytest.approx(math.sqrt(np.mean(
        (eq12(d, 0.64, 1.5, 0.8) - SAMPLES.loc[list("cdegi"), "phi_exp"].to_numpy()) ** 2)))
    assert fits.loc["U0 = 0 m/s", "rms"] == pytest.approx(0.05, abs=1e-12)
    assert isinstance(fits.loc["terminal speed, drag schiller-naumann", "fit"], ParameterError)
    assert "U0 = 0.3 m/s" not in fits.index


def test_ad_figure_marks_liu_boundaries_and_seed_errors():
    """Log Ad axis; dotted lines at Ad = 1 and 20; the 5 um bed's bar spans 0.42 -+ 0.02
    at Ad = 2.1, its marker the one of set II (^)."""
    ax = pouring.ad_figure(pouring.summary(_sweep())).axes[0]
    assert ax.get_xscale() == "log"
    vertical = sorted(ln.get_xdata()[0] for ln in ax.lines
                      if ln.get_linestyle() == ":" and len(ln.get_xdata()) == 2
                      and ln.get_xdata()[0] == ln.get_xdata()[1])
    assert vertical == [1.0, 20.0]
    eb = next(c for c in ax.containers if c.get_label() == "5 µm, set II")
    assert eb.lines[0].get_marker() == "^"
    (x0, lo), (_, hi) = eb.lines[2][0].get_segments()[0]
    assert x0 == pytest.approx(2.1) and (lo, hi) == (pytest.approx(0.40), pytest.approx(0.44))
    term = next(c for c in ax.containers
                if c.get_label() == "i, set III, terminal speed, drag schiller-naumann")
    assert term.lines[0].get_markerfacecolor() == "none"   # drag: open marker


def test_size_figure_draws_each_fit():
    """The Eq. 12 line of the U0 = 1 m/s curve is Eq. 12 with C 1.5, alpha 0.8 (1e-6);
    the curve from rest (determined: a size trend) has one too; the table lists every
    curve of published samples."""
    fig = pouring.size_figure(pouring.summary(_sweep()), SAMPLES)
    ax = fig.axes[0]
    lines = [ln for ln in ax.lines if len(ln.get_xdata()) == 300]
    x = lines[0].get_xdata()
    assert any(np.allclose(ln.get_ydata(), eq12(x, 0.64, 1.5, 0.8), atol=1e-6) for ln in lines)
    cells = [c.get_text().get_text() for c in fig.axes[1].tables[0].get_celld().values()]
    assert "set III, U0 = 1 m/s" in cells and "set III, terminal speed, drag schiller-naumann" in cells


def test_command_line(tmp_path, capsys):
    """The figures and the summary go to --out under fig_<folder of the table>; a missing
    file or column exits 2 with a one-line message naming it."""
    table = tmp_path / "pouring" / "results.csv"
    table.parent.mkdir()
    _sweep().to_csv(table, index=False)
    out = tmp_path / "figs"
    assert pouring.main(["--results", str(table), "--out", str(out)]) == 0
    for name in ("fig_pouring.csv", "fig_pouring_ad.png", "fig_pouring_ad.pdf",
                 "fig_pouring_size.png", "fig_pouring_size.pdf"):
        assert (out / name).is_file(), name
    assert len(pd.read_csv(out / "fig_pouring.csv")) == 12
    capsys.readouterr()
    assert pouring.main(["--results", str(tmp_path / "none.csv")]) == 2
    assert "none.csv does not exist" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    _sweep().drop(columns="release_velocity_m_s").to_csv(bad, index=False)
    assert pouring.main(["--results", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("analysis.post.pouring: error:") and "release_velocity_m_s" in err


def test_report_section(tmp_path):
    """With --pouring the report has the section: the 5 um bed's row (2 seeds, 0.420 ±
    0.020, Ad 2.1), the fit of U0 = 1 m/s (C 1.500, alpha 0.800) and the figures found
    under fig_<folder>; an absent table adds nothing."""
    table = tmp_path / "pouring" / "results.csv"
    table.parent.mkdir()
    _sweep().to_csv(table, index=False)
    figs = tmp_path / "figs"
    assert pouring.main(["--results", str(table), "--out", str(figs)]) == 0
    md = report.render_markdown(report.build_report(None, figures_dir=figs, report_dir=tmp_path,
                                                    pouring=[table]))
    assert "## Packing under a release speed (pouring): Φ against Ad and ⟨d⟩" in md
    assert "| 5 µm | set II (jkr) | U0 = 0.3 m/s | 2 | 0.420 ± 0.020 | 0.4 | 2.1 |" in md
    assert "| set III (jkr+vdw) | U0 = 1 m/s | 5 | 1.500 ± " in md and "| 0.800 ± " in md
    assert "(figs/fig_pouring_ad.png)" in md and "(figs/fig_pouring_size.png)" in md
    md = report.render_markdown(report.build_report(None, figures_dir=figs, report_dir=tmp_path,
                                                    pouring=tmp_path / "none.csv"))
    assert "release speed" not in md


def test_release_finding():
    """The report's finding on a table of released runs: from rest 0.05 above the
    experiment on c-i (0.29 + 0.05 = 0.340 to 0.54 + 0.05 = 0.590, RMS 0.050), U0 = 1 m/s
    on Eq. 12 (C 1.5, alpha 0.8) with its RMS from the closed form, the nearer of the two
    named; the terminal rule (one sample) and the one-size bed are left out."""
    from analysis.post.report.findings import _release_line

    d = SIZES.to_numpy(float)
    on_eq12 = eq12(d, 0.64, 1.5, 0.8)
    rms_u1 = math.sqrt(np.mean((on_eq12 - SAMPLES.loc[list("cdegi"), "phi_exp"].to_numpy()) ** 2))
    line = _release_line("t.csv", pouring.summary(_sweep()), SAMPLES, 0.64)
    assert "U0 = 0 m/s Φ = 0.340–0.590 on 5 samples (RMS 0.050)" in line
    assert (f"U0 = 1 m/s Φ = {on_eq12.min():.3f}–{on_eq12.max():.3f} on 5 samples "
            f"(RMS {rms_u1:.3f})") in line
    assert f"Nearest the experiment: {'U0 = 0 m/s' if 0.05 < rms_u1 else 'U0 = 1 m/s'}" in line
    assert "terminal" not in line and "0.3 m/s" not in line
