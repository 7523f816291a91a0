"""The stiffness convergence of the quick preset (analysis.post.convergence): the summary,
the trend, the paired differences and the tolerance verdict against hand values, the quick
scales given on the command line, Fig. 4 and the report's section."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.errors import ParameterError
from analysis.paths import REPO_ROOT
from analysis.post import report
from tests.helpers.data import convergence_table


def test_convergence_summary_against_hand_values(tmp_path):
    """Seed mean and scatter and the distance to the stiffest scale, computed by hand:
    at 0.01 the three seeds give mean 0.50, std 0.02; the stiffest (0.1) gives 0.505.
    The box-8 run is kept out of the box-6 comparison; sub-box s.e. = 0.04 / 2."""
    from analysis.post.convergence import convergence_summary

    s = convergence_summary(convergence_table(tmp_path), {"x": 0.01}).set_index("stiffness_scale")
    assert list(s.index) == [0.01, 0.05, 0.1]
    assert s.loc[0.01, "n_seeds"] == 3 and s.loc[0.01, "phi"] == pytest.approx(0.50)
    assert s.loc[0.01, "seed_std"] == pytest.approx(0.02)
    assert s.loc[0.01, "delta_to_stiffest"] == pytest.approx(-0.005)
    assert s.loc[0.1, "delta_to_stiffest"] == 0.0 and np.isnan(s.loc[0.1, "seed_std"])
    assert s.loc[0.01, "phi_sem"] == pytest.approx(0.02)
    assert s["is_quick"].tolist() == [True, False, False]


def test_stiffness_trend_recovers_a_known_line(tmp_path):
    """The trend fit against hand values: on Phi = 0.46 + 0.01 log10(S) exactly (four
    scales, two seeds at one of them), slope 0.01 per decade and Phi_1 = 0.46 with zero
    residual; quick at 0.005 then lies b log10(0.005) = -0.023 from Phi_1.  On the
    six-run table (box-8 run left out) the line through (log10 s, Phi) matches
    numpy.polyfit."""
    from analysis.post.convergence import stiffness_trend

    scales = [0.002, 0.005, 0.005, 0.01, 0.05]
    df = pd.DataFrame({"sample": "y", "stiffness_scale": scales, "box_factor": 6,
                       "seed": [1, 1, 2, 1, 1], "phi_mean": [0.46 + 0.01 * np.log10(s) for s in scales],
                       "phi_std": 0.04, "model": "jkr+vdw", "mean_d_um": 50.0})
    t = stiffness_trend(df, {"y": 0.005}).iloc[0]
    assert t["slope_per_decade"] == pytest.approx(0.01, abs=1e-12)
    assert t["phi_at_Y"] == pytest.approx(0.46, abs=1e-12) and t["residual_std"] < 1e-12
    assert t["quick_minus_phi_at_Y"] == pytest.approx(0.01 * np.log10(0.005), abs=1e-12)
    # seed 2 was run at one scale only: it carries no information on the slope
    assert t["n_runs"] == 4 and t["n_seeds"] == 1 and t["n_scales"] == 4
    assert stiffness_trend(df, {"y": 0.005}, seed_effects=False).iloc[0]["n_runs"] == 5
    table = convergence_table(tmp_path)
    x = stiffness_trend(table, {"x": 0.01}, seed_effects=False).iloc[0]
    b, a = np.polyfit(np.log10([0.01, 0.01, 0.01, 0.05, 0.1]), [0.50, 0.52, 0.48, 0.51, 0.505], 1)
    assert x["slope_per_decade"] == pytest.approx(b, rel=1e-9) and x["phi_at_Y"] == pytest.approx(a, rel=1e-9)
    assert x["n_runs"] == 5
    # with seed effects only seed 1 (three scales) is left: the line through its runs
    x = stiffness_trend(table, {"x": 0.01}).iloc[0]
    b, a = np.polyfit(np.log10([0.01, 0.05, 0.1]), [0.50, 0.51, 0.505], 1)
    assert x["slope_per_decade"] == pytest.approx(b, rel=1e-9) and x["phi_at_Y"] == pytest.approx(a, rel=1e-9)
    # two seeds on parallel lines 0.03 apart, seed 2 at the two softest scales only: one
    # intercept per seed recovers the slope 0.01 exactly, and Phi(Y) is the mean of the
    # intercepts (0.475); a single line would be pulled by the offset
    sc = [0.002, 0.01, 0.05, 0.002, 0.01]
    two = pd.DataFrame({"sample": "z", "stiffness_scale": sc, "box_factor": 6, "seed": [1, 1, 1, 2, 2],
                        "phi_mean": [0.46 + 0.01 * np.log10(v) + (0.03 if k >= 3 else 0.0)
                                     for k, v in enumerate(sc)],
                        "phi_std": 0.04, "model": "jkr+vdw", "mean_d_um": 50.0})
    z = stiffness_trend(two).iloc[0]
    assert z["slope_per_decade"] == pytest.approx(0.01, abs=1e-12) and z["residual_std"] < 1e-12
    assert z["phi_at_Y"] == pytest.approx(0.475, abs=1e-12) and z["n_seeds"] == 2
    assert abs(stiffness_trend(two, seed_effects=False).iloc[0]["slope_per_decade"] - 0.01) > 1e-3
    # the sphere-slab measure is fitted from phi_exact_mean; an unknown measure is refused
    df["phi_exact_mean"] = df["phi_mean"] + 0.01
    ex = stiffness_trend(df, {"y": 0.005}, measure="phi_exact").iloc[0]
    assert ex["phi_at_Y"] == pytest.approx(0.47, abs=1e-12) and ex["slope_per_decade"] == pytest.approx(0.01)
    with pytest.raises(ParameterError, match="measure='phi_max'"):
        stiffness_trend(df, measure="phi_max")


def test_quick_scales_given_for_samples_the_quick_table_lacks(tmp_path):
    """Sample a's quick scale was run in the convergence study only.  ``--quick-scales``
    adds it: parsed as SAMPLE=S, merged under the quick table (which wins), refused with
    the bad item named when S is not in (0, 1] or contradicts the table.  The Makefile's
    value is the quick rule's (powderpack.deposit.auto_stiffness_scale, with gamma kept as
    in the convergence study) for a's committed convergence particles, whose smallest is
    1.05 um: there Y/20 is the stiffest scale at which the smallest pair's adhesive overlap
    stays within 1 % of d.  This part reads the committed results/convergence on purpose:
    it checks the repository's own data (the Makefile's value against the committed run,
    the report's row for a from the committed table), not the code on an input of its own."""
    import re

    from analysis.model.material import GLASS
    from analysis.post.convergence import parse_quick_scales, quick_scales_from
    from analysis.sample.packing import read_lammps_dump
    from powderpack.deposit import auto_stiffness_scale

    assert parse_quick_scales("a=0.05, b=0.02") == {"a": 0.05, "b": 0.02}
    assert parse_quick_scales("") == {} and parse_quick_scales(None) == {}
    for bad in ("a=0", "a=1.5", "a", "a=x", "=0.05"):
        with pytest.raises(ParameterError, match=re.escape(repr(bad))):
            parse_quick_scales(bad)
    quick = pd.DataFrame({"sample": ["e", "e"], "stiffness_scale": [0.01, 0.01],
                          "model": ["none", "jkr"], "mean_d_um": 19.87, "phi_mean": [0.67, 0.44]})
    assert quick_scales_from(quick, {"a": 0.05}) == {"e": 0.01, "a": 0.05}
    assert quick_scales_from(None, {"a": 0.05}) == {"a": 0.05}
    with pytest.raises(ParameterError, match="e=0.02 contradicts"):
        quick_scales_from(quick, {"e": 0.02})
    make = (REPO_ROOT / "Makefile").read_text()
    given = parse_quick_scales(re.search(r"^QUICK_SCALES \?= (.*)$", make, re.M).group(1))
    assert given == {"a": 0.05}
    radii = read_lammps_dump(REPO_ROOT / "results/convergence/a_S0.05_box5.5/final.dump")["radii"]
    assert 2 * radii.min() == pytest.approx(1.05e-6, rel=0.01)
    assert auto_stiffness_scale(2 * float(radii.min()), GLASS, "none") == pytest.approx(given["a"])
    # and the report then states quick - Phi(Y) for a
    md, _ = report.write_report(None, tmp_path / "r.md", figures_dir=tmp_path,
                                convergence=REPO_ROOT / "results/convergence/results.csv",
                                quick_scales=given)
    row = next(line for line in md.read_text().splitlines() if line.startswith("| a | Eq. 11 |"))
    assert re.search(r"\| [+-]0\.\d{3} ± 0\.\d{3} \|", row), row


def test_convergence_quick_rows_from_the_table_it_checks(tmp_path):
    """The convergence study checks one table's softening: with ``convergence_quick`` the
    report marks that table's scale (0.05 for sample x), not the scale of the results it
    reports (0.001, a softening the study never ran), and names the table."""
    conv = convergence_table(tmp_path)
    now = pd.DataFrame({"sample": "x", "stiffness_scale": [0.001], "model": "jkr+vdw",
                        "mean_d_um": 10.0, "phi_mean": 0.5, "seed": 1})
    checked = tmp_path / "checked.csv"
    now.assign(stiffness_scale=0.05).to_csv(checked, index=False)

    def quick_rows(**kw):
        md = report.render_markdown(report.build_report(now, figures_dir=tmp_path, report_dir=tmp_path,
                                                        convergence=conv, **kw))
        return md, [ln for ln in md.splitlines() if ln.startswith("| x | 0.") and "| yes |" in ln]

    md, rows = quick_rows(convergence_quick=checked)
    assert len(rows) == 1 and rows[0].startswith("| x | 0.05 | yes |")
    assert f"the runs of `{checked}`" in md
    assert quick_rows()[1] == []


def test_tolerance_verdict_at_one_standard_error():
    """Against the issue's 0.02: +0.009 +- 0.016 straddles it (open), +0.028 +- 0.007
    exceeds it by more than one s.e. (no), -0.005 +- 0.010 is inside (yes; the sign does
    not matter), a NaN s.e. (one run) gives no verdict, and a negative s.e. is refused.
    In stiffness_trend the verdict of an exact line quick - Phi(Y) = -0.023 is "no"."""
    from analysis.post.convergence import stiffness_trend, tolerance_verdict

    v = tolerance_verdict([0.009, 0.028, -0.005, 0.01], [0.016, 0.007, 0.010, np.nan])
    assert v.tolist() == ["open", "no", "yes", "–"]
    assert tolerance_verdict(0.015, 0.004, tolerance=0.01).tolist() == ["no"]
    with pytest.raises(ParameterError, match="standard_error=-0.1"):
        tolerance_verdict([0.0], [-0.1])
    scales = [0.002, 0.005, 0.01, 0.05]
    df = pd.DataFrame({"sample": "y", "stiffness_scale": scales, "box_factor": 6, "seed": 1,
                       "phi_mean": [0.46 + 0.01 * np.log10(s) for s in scales],
                       "phi_std": 0.04, "model": "jkr+vdw", "mean_d_um": 50.0})
    assert stiffness_trend(df, {"y": 0.005}).iloc[0]["within_tolerance"] == "no"


def test_paired_differences_by_hand(tmp_path):
    """Phi(0.05) - Phi(0.01) over the common seeds: only seed 1 was run at both, so one
    pair (0.51 - 0.50 = +0.01, no s.e.); with seeds 2 and 3 added at 0.05 (0.53, 0.47)
    the differences are +0.01, +0.01, -0.01: mean +0.01/3, s.e. std([.01,.01,-.01])/sqrt(3)."""
    from analysis.post.convergence import paired_differences

    d = paired_differences(convergence_table(tmp_path), {"x": 0.01}).set_index("stiffness_scale")
    assert d.loc[0.05, "n_pairs"] == 1 and d.loc[0.05, "mean_difference"] == pytest.approx(0.01)
    assert np.isnan(d.loc[0.05, "difference_se"])
    df = pd.read_csv(convergence_table(tmp_path))
    extra = df.iloc[[3, 3]].copy()
    extra["seed"], extra["phi_mean"] = [2, 3], [0.53, 0.47]
    d = paired_differences(pd.concat([df, extra]), {"x": 0.01}).set_index("stiffness_scale")
    diffs = np.array([0.01, 0.01, -0.01])
    assert d.loc[0.05, "n_pairs"] == 3 and d.loc[0.05, "seeds"] == "1,2,3"
    assert d.loc[0.05, "mean_difference"] == pytest.approx(diffs.mean())
    assert d.loc[0.05, "difference_se"] == pytest.approx(diffs.std(ddof=1) / np.sqrt(3))


def test_convergence_figure_and_report_section(tmp_path):
    """Fig. 4 is written from a small table without LAMMPS, and the report gets its section."""
    from analysis.post.convergence import figure_convergence

    table = convergence_table(tmp_path)
    png, pdf = figure_convergence(table, tmp_path / "fig4", {"x": 0.01})
    assert png.stat().st_size > 10_000 and pdf.stat().st_size > 1_000
    text = report.render_markdown(report.build_report(None, figures_dir=tmp_path, report_dir=tmp_path,
                                                      convergence=table))
    assert "Stiffness convergence of the quick preset" in text and "+0.005" in text
