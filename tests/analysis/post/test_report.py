"""The report (analysis.post.report): every sample, the fits, settings, provenance and
figures of the committed small data; settings as printed; the structure section of the
committed quick runs (read on purpose: the report of the repository's own data); the
per-set fit table, RMS distances and compared-table lines on a synthetic results table."""
from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from analysis.post import figures, report
from analysis.post.fit import fit_experiment, fit_results, fit_sets, seed_means
from analysis.sample.psd import load_samples
from tests.helpers.data import QUICK, RESULTS_SMALL, results_table

SAMPLES = list("abcdefghi")


def test_report(figure_dir, tmp_path):
    """Markdown + HTML: every sample, the fit parameters, settings and provenance, the
    figures by relative paths that resolve, the paper-cost section only if its file
    exists."""
    cost = tmp_path / "paper_cost.json"
    cost.write_text(json.dumps({"n_particles": 6172, "wall_per_run_h": 12.5,
                                "estimate": {"total_core_h": 340.0},
                                "samples": [{"sample": "a", "hours_64_cores": 34.95255},
                                            {"sample": "i", "hours_64_cores": 1.72532}]}))
    out_md = tmp_path / "reports" / "study.md"
    rc = report.main(["--results", str(RESULTS_SMALL), "--out", str(out_md),
                      "--figures", str(figure_dir), "--paper-cost", str(cost),
                      "--convergence", str(figure_dir / "convergence.csv")])
    assert rc == 0
    md = out_md.read_text(encoding="utf-8")
    page = out_md.with_suffix(".html").read_text(encoding="utf-8")
    for s in SAMPLES:
        assert f"\n| {s} |" in md
        assert f"<td>{s}</td>" in page
    fe = fit_experiment()
    fm = fit_results(RESULTS_SMALL, "jkr+vdw")
    for f in (fe, fm):
        assert f"{f.C:.3f} ± {f.C_err:.3f}" in md
        assert f"{f.alpha:.3f} ± {f.alpha_err:.3f}" in md
        assert f"{f.r:.4f}" in md
    for word in ("set I (none)", "set II (jkr)", "set III (jkr+vdw)", "stiffness_scale",
                 "box_factor", "bed_depth_factor", "dt (ns)", "time limit (ms)",
                 "ec5bc2f", "LAMMPS 22 Jul 2025", "wall time, total",
                 "a_jkrvdw_quick_s1", "Cost of the paper preset", "6172",
                 "estimate.total_core_h", "Stiffness convergence of the quick preset"):
        assert word in md, word
    # per-sample cost records: one table row each, not a cell holding the list
    assert "| sample | hours_64_cores |" in md and "\n| a | 34.95 |" in md
    for stem in figures.FIGURE_STEMS.values():
        src = next(part.split('"')[0] for part in page.split('<img src="')[1:]
                   if stem in part.split('"')[0])
        assert not Path(src).is_absolute()
        assert (out_md.parent / src).resolve() == (figure_dir / f"{stem}.png").resolve()
        assert f"]({src})" in md
    # without the cost file and without figures: no cost section, a hint instead
    md2, _ = report.write_report(RESULTS_SMALL, tmp_path / "r2" / "s.md",
                                 figures_dir=tmp_path / "none", paper_cost=tmp_path / "x.json")
    text = md2.read_text(encoding="utf-8")
    assert "Cost of the paper preset" not in text
    assert "python -m analysis.post.figures" in text


def test_report_settings_read_as_printed():
    """Two runs of sample h made on two CPUs have <d> 44.38 um differing in the 15th digit:
    the report lists one value, not '44.38, 44.38'.  The relaxation line counts the
    criteria that ended the runs (frozen packing, kinetic energy) instead of naming one."""
    from analysis.post import report

    df = pd.DataFrame({"mean_d_um": [44.380000000000003, 44.379999999999995, 52.04]})
    assert report.distinct_values(df, "mean_d_um", ".2f") == "44.38, 52.04"
    res = pd.DataFrame({"name": ["a", "b", "c"], "relaxed": [True, True, False],
                        "relaxed_by": ["frozen packing", "kinetic energy", "time limit"]})
    text = " ".join(str(b) for b in report.settings_section(res))
    assert "2 of 3 runs relaxed (1 by frozen packing, 1 by kinetic energy)." in text
    assert "Not relaxed (time limit reached): c." in text


def test_the_dirty_note_tells_code_from_results():
    """Of three -dirty runs, one recorded no code_changes (an older run), one ran the
    commit's code beside results being written ('none'), one a changed module: the note
    counts 2 that record it, 1 with changed code; a table without the column keeps the
    plain note."""
    from analysis.post.report import settings

    res = pd.DataFrame({"code_version": ["a1-dirty", "a1-dirty", "a2-dirty", "a3"],
                        "code_changes": [None, "none", "powderpack/cost.py", "none"]})
    note = settings._dirty_note(res)
    assert "of 2 such runs that record `code_changes`, 1 ran code that differed" in note
    assert settings._dirty_note(res.drop(columns="code_changes")).endswith("(`-dirty`).")


def test_report_structure_section(tmp_path):
    """The report's structure table lists every quick run that has a structure.json, with
    its seed and its mean Z to two decimals, and the reading compares sets I and III.  Made from the
    committed results/quick on purpose: the report of the repository's own data."""
    from analysis.post import report

    results = QUICK / "results.csv"
    blocks = report.build_report(results, figures_dir=tmp_path, report_dir=tmp_path)
    md = report.render_markdown(blocks)
    assert "## Packing structure" in md
    st = json.loads((QUICK / "i_jkrvdw_quick_s1" / "structure.json").read_text())
    assert f"| i | set III (jkr+vdw) | 1 | {st['phi_eq11']:.3f} | {st['mean_coordination']:.2f} |" in md
    assert "adhesion (set III against set I) lowers Φ" in md


def test_report_fit_table_per_set(tmp_path):
    """One fit-table row per set: set III = experiment + 0.01 at all nine samples (seeds
    +0.005, +0.015) has 9 samples, 18 runs and RMS 0.010; set II with three samples has
    its fixed fit and a free fit marked not fitted, with the reason; the experiment's
    fixed and free parameters with their uncertainties; the sample table gives the mean
    ± standard error over the seeds.  With a second table (--previous), one line per set with its
    RMS (set III 0.030) beside the present one; without it (or absent), no such lines."""
    samples = load_samples()
    exp = samples["phi_exp"]
    df = results_table({"jkr": {"d": [0.45], "g": [0.47], "i": [0.48]},
                        "jkr+vdw": {s: [p + 0.005, p + 0.015] for s, p in exp.items()}})
    prev = tmp_path / "previous.csv"
    results_table({"jkr+vdw": {s: [p - 0.03] for s, p in exp.items()}}).to_csv(prev, index=False)
    md = report.render_markdown(report.build_report(df, figures_dir=tmp_path,
                                                    report_dir=tmp_path, previous=prev))
    fits = fit_sets(df)
    assert "| set III (jkr+vdw) | 9 | 18 | 0.010 |" in md
    assert "| set II (jkr) | 3 | 3 | " in md and "not fitted‡" in md
    assert "‡ Not fitted" in md and "set II (jkr), Φ∞ free: " in md and "at least 4 points" in md
    for key in (("experiment", False), ("experiment", True), ("jkr+vdw", False), ("jkr", False)):
        f = fits[key]
        assert f"| {f.C:.3f} ± {f.C_err:.3f} | {f.alpha:.3f} ± {f.alpha_err:.3f} | {f.r:.4f} |" in md
    fe = fits["experiment", True]
    assert f"| {fe.phi_inf:.3f} ± {fe.phi_inf_err:.3f} |" in md
    # one seed: +- the sub-box std of the run; two: +- the standard error, 0.0071 / sqrt(2)
    assert ("| i | 52.04 | 52.04 | 0.54 | 0.480 ± 0.010 | -0.060 | "
            f"{exp['i'] + 0.01:.3f} ± 0.005 (n=2) | +0.010 |") in md
    assert "Eq. 11, `phi_mean`" in md
    # seeds +0.005, +0.015: SD 0.01 / sqrt(2) = 0.00707 on every sample, so the pool too
    assert ("Weights of this table: set II (jkr): sub-box spread phi_std (relative; no seed "
            "scatter); set III (jkr+vdw): seed standard errors, pooled seed SD 0.00707 over 9 "
            "sample(s) with seeds.") in md
    assert "| set III (jkr+vdw) | 9 | 0.030 | 9 | 0.010 |" in md
    for previous in (None, tmp_path / "no_such.csv"):
        md = report.render_markdown(report.build_report(df, figures_dir=tmp_path,
                                                        report_dir=tmp_path, previous=previous))
        assert "Compared table" not in md
    out = tmp_path / "cli" / "r.md"
    assert report.main(["--results", str(RESULTS_SMALL), "--out", str(out), "--figures",
                        str(tmp_path), "--previous", str(prev)]) == 0
    assert "Compared table" in out.read_text(encoding="utf-8")


def test_report_measured_cost():
    """The measured cost: core-hours = wall time x MPI ranks / 3600 per run that recorded
    no CPU time.  Sample a, one run of 2 h on 4 ranks (8 core-h); sample i, seeds of 0.1 and 0.3 core-h (mean 0.20,
    min - max); 8.4 core-h in all.  Two at a time on 2 cores take the larger of half the
    total and the longest run: 8.00 h here, and 0.30 h (not 0.25) when a takes 0.1 core-h.
    The longest run is named.  A table without wall times has no such section."""
    df = results_table({"jkr+vdw": {"a": [0.2], "i": [0.5, 0.5]}})
    df["wall_s"] = [7200.0, 360.0, 1080.0]
    df["mpi_ranks"] = [4, 1, 1]
    md = report.render_markdown(report.measured_cost_section(df))
    assert "| a |" in md and "| 8.00 | 8.00 |" in md
    assert "| i |" in md and "| 0.20 (0.10 – 0.30) | 0.40 |" in md
    assert "3 runs, 8.4 core-hours in all" in md
    assert "about 8.00 h of wall time" in md and "`a_jkr+vdw_s1`, 8.00 core-hours" in md
    df["wall_s"] = [360.0, 360.0, 1080.0]
    df["mpi_ranks"] = [1, 1, 1]
    md = report.render_markdown(report.measured_cost_section(df))
    assert "about 0.30 h of wall time" in md and "`i_jkr+vdw_s2`, 0.30 core-hours" in md
    assert report.measured_cost_section(df.drop(columns="wall_s")) == []


def test_report_fixed_fit_above_phi_inf(tmp_path):
    """Set I at 0.66-0.68 on c-i and 0.60 on the finest sample, a: Eq. 12 with Phi_inf = 0.64
    and C > 0 cannot reach points above 0.64, so the fixed fit runs to a step.  The table
    says so ('above Phi_inf', no r) instead of printing the plateau as C, and the footnote
    gives the runs' mean above the finest sample, 0.670 (the data's mean, unweighted:
    equal sub-box stds)."""
    from analysis.post import report

    phi = {"a": 0.60, "c": 0.66, "d": 0.67, "e": 0.68, "f": 0.66, "g": 0.67, "h": 0.68,
           "i": 0.67}
    df = results_table({"none": {s: [p] for s, p in phi.items()}})
    md = report.render_markdown(report.build_report(df, figures_dir=tmp_path,
                                                    report_dir=tmp_path))
    f = fit_sets(df)["none", False]
    assert f.step and f.above_phi_inf and "at or above the fixed Phi_inf = 0.64" in f.describe()
    assert "| above Φ∞† | → ∞ | – |" in md
    assert "lie at or above Φ∞ = 0.64" in md and "set I (none), Φ∞ fixed: Φ = 0.670 ±" in md


def test_report_findings_first():
    """The findings open the report: set III at experiment + 0.01 (seeds +0.005 and
    +0.015, standard error 0.005) on a-e and experiment - 0.06 on f-i; set I 0.20 above
    set III everywhere, so adhesion lowers Phi by 0.20 on all nine samples; set II at
    Phi 0.47 ± 0.004 in no order of size, whose free Eq. 12 fit finds no size trend."""
    samples = load_samples()
    exp = samples["phi_exp"]
    flat = (2, -1, 1, -2, 0, 1, -1, 2, -2)   # set II: 0.47 +- 0.004, no trend with size
    set3 = {s: ([p + 0.005, p + 0.015] if s <= "e" else [p - 0.065, p - 0.055])
            for s, p in exp.items()}
    df = results_table({"none": {s: [v + 0.2 for v in seeds] for s, seeds in set3.items()},
                        "jkr": {s: [0.47 + 0.002 * dk] for s, dk in zip(exp.index, flat)},
                        "jkr+vdw": set3})
    md = report.render_markdown(report.findings_section(
        df, samples, seed_means(df), "RESULTS.csv", 0.64))
    assert md.startswith("## Findings")
    assert ("1. Set III (jkr+vdw) meets the experiment within 0.03 on 5 sample(s), "
            "Φ − Φ exp = a +0.010 ± 0.005, b +0.010 ± 0.005") in md
    assert "2. On f, g, h, i set III lies at" in md and "f -0.060 ± 0.005" in md
    assert "set III 0.041 (9 samples)" in md  # sqrt((5 * 0.01**2 + 4 * 0.06**2) / 9)
    assert "Set II (jkr) shows no size trend" in md and "Φ = 0.470" in md
    assert "lowers Φ by 0.20–0.20 on the 9 samples run with both sets" in md
