"""The model-choice study's arithmetic: paired differences per seed (analysis.post.sensitivity)."""
import math

import pandas as pd
import pytest

from analysis.post import sensitivity
from analysis.post.report import GENERATED_MARKERS


def _results(tmp_path, rows):
    path = tmp_path / "results.csv"
    pd.DataFrame(rows, columns=["name", "phi_mean", "phi_exact_mean", "relaxed"]).to_csv(path, index=False)
    return path


def test_paired_difference_cancels_the_seed_scatter(tmp_path):
    """Seeds whose packings differ by 0.04 but whose choice adds exactly +0.05 to each: the
    paired dPhi is 0.05 with zero standard error, while the unpaired means differ by 0.05
    with a standard error of ~0.012 each. jkr-fn-total is paired with jkr, jkr with default."""
    base = {1: 0.45, 2: 0.49, 3: 0.47}
    rows = []
    for seed, phi in base.items():
        rows += [(f"i_default_s{seed}", phi, phi + 0.01, True),
                 (f"i_fn-total_s{seed}", phi + 0.05, phi + 0.06, True),
                 (f"i_jkr_s{seed}", phi + 0.02, phi + 0.03, True),
                 (f"i_jkr-fn-total_s{seed}", phi + 0.05, phi + 0.06, True)]
    summary = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows)))
    s = summary.set_index("choice")
    assert s.loc["fn-total", "dphi_eq11"] == pytest.approx(0.05, abs=1e-12)
    assert s.loc["fn-total", "dphi_eq11_se"] == pytest.approx(0.0, abs=1e-12)
    assert s.loc["fn-total", "dphi_slab"] == pytest.approx(0.05, abs=1e-12)
    assert s.loc["default", "phi_eq11_se"] == pytest.approx(0.02 / math.sqrt(3), rel=1e-9)
    assert s.loc["jkr", "reference"] == "default" and s.loc["jkr", "dphi_eq11"] == pytest.approx(0.02)
    assert s.loc["jkr-fn-total", "reference"] == "jkr"
    assert s.loc["jkr-fn-total", "dphi_eq11"] == pytest.approx(0.03)
    assert (s["n_pairs"] == 3).all()
    assert "+0.050 ± 0.000" in sensitivity.markdown_table(summary)


def test_a_choice_without_its_reference_seed_is_not_paired(tmp_path):
    rows = [("e_default_s1", 0.44, 0.44, True), ("e_mu0.2_s1", 0.46, 0.47, True),
            ("e_mu0.2_s2", 0.50, 0.50, True)]
    s = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows))).set_index("choice")
    assert s.loc["mu0.2", "n_pairs"] == 1 and s.loc["mu0.2", "dphi_eq11"] == pytest.approx(0.02)
    assert math.isnan(s.loc["mu0.2", "dphi_eq11_se"])


def test_a_cell_whose_reference_has_not_run_says_so(tmp_path):
    """A choice with no seed of its reference has no dPhi (0 pairs, mean NaN): the table
    names the missing reference instead of printing a number."""
    rows = [("d_similar_s1", 0.44, 0.45, True), ("i_realY_s1", 0.48, 0.48, True),
            ("i_similar_s1", 0.49, 0.49, True)]
    runs = sensitivity.read_runs(_results(tmp_path, rows))
    table = sensitivity.markdown_table(sensitivity.paired_differences(runs, {"realY": None}, "realY"))
    assert "| d | similar | 0 | 1 of 1 | 0.450 | (realY not run for these seeds) |" in table
    assert "nan" not in table and "| i | similar | 1 | 1 of 1 | 0.490 | +0.010 (one seed) |" in table


def test_bad_row_name_is_refused_with_exit_2(tmp_path, capsys):
    path = _results(tmp_path, [("not-a-cell", 0.4, 0.4, True)])
    assert sensitivity.main(["--results", str(path), "--out", str(tmp_path / "s.csv"),
                             "--figure", str(tmp_path / "f.png")]) == 2
    assert "not-a-cell" in capsys.readouterr().err


def test_the_table_is_spliced_into_the_docs_between_its_markers(tmp_path):
    """--markdown replaces only the text between the target's markers: the page's own
    text before and after survives, and a second target's block is left alone."""
    rows = [("i_default_s1", 0.45, 0.46, True), ("i_mu0.2_s1", 0.47, 0.49, True)]
    page = tmp_path / "results.md"
    begin, end = (m.format("sensitivity") for m in GENERATED_MARKERS)
    other = "\n".join(m.format("validate-stiffness") for m in GENERATED_MARKERS)
    page.write_text(f"intro\n{begin}\nold table\n{end}\nmiddle\n{other}\noutro\n")
    args = ["--results", str(_results(tmp_path, rows)), "--out", str(tmp_path / "s.csv"),
            "--figure", str(tmp_path / "f.png"), "--markdown", str(page)]
    assert sensitivity.main(args) == 0
    text = page.read_text()
    assert "old table" not in text and "+0.030 (one seed)" in text
    assert text.startswith("intro\n") and "middle\n" in text and text.endswith("outro\n")
    assert other in text


def test_a_page_without_the_markers_keeps_its_text(tmp_path):
    """--markdown into a page that has no block of the target yet appends the block after
    the page's own text instead of replacing the page."""
    rows = [("i_default_s1", 0.45, 0.46, True), ("i_mu0.2_s1", 0.47, 0.49, True)]
    page = tmp_path / "results.md"
    page.write_text("# Results\n\nthe page's own text\n")
    args = ["--results", str(_results(tmp_path, rows)), "--out", str(tmp_path / "s.csv"),
            "--figure", str(tmp_path / "f.png"), "--markdown", str(page)]
    assert sensitivity.main(args) == 0 and sensitivity.main(args) == 0
    text = page.read_text()
    assert text.startswith("# Results\n\nthe page's own text\n\n")
    assert text.count(GENERATED_MARKERS[0].format("sensitivity")) == 1 and "+0.030" in text


def test_the_table_says_how_many_runs_of_a_cell_relaxed(tmp_path):
    """A run that ended at its time limit is counted apart: 1 of 2 relaxed."""
    rows = [("e_default_s1", 0.44, 0.44, True), ("e_default_s2", 0.46, 0.46, True),
            ("e_fn-total_s1", 0.50, 0.51, False), ("e_fn-total_s2", 0.52, 0.52, True)]
    summary = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows)))
    assert "| e | fn-total | 2 | 1 of 2 |" in sensitivity.markdown_table(summary)


def test_distance_to_experiment_is_the_rms_over_samples_and_its_trend(tmp_path):
    """Samples d, e, i measured at 0.40, 0.47, 0.54 (data/samples.csv). A choice off by
    +0.03, -0.03, 0 has RMS sqrt(0.0018/3) = 0.02449 and mean offset 0; its rise from d to i
    is 0.54 - 0.43 = 0.11 beside the experiment's 0.14. A choice missing a sample, or with
    one seed on a sample (its standard error undefined), is left out."""
    rows = []
    for sample, phi in (("d", 0.43), ("e", 0.44), ("i", 0.54)):
        for seed in (1, 2):
            rows.append((f"{sample}_default_s{seed}", phi, phi, True))
    rows.append(("i_mu0.2_s1", 0.56, 0.56, True))
    rows += [(f"{s}_e0.7_s{seed}", 0.5, 0.5, True) for s in "dei" for seed in (1, 2)][:-1]
    summary = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows)))
    distance = sensitivity.distance_to_experiment(summary).set_index("choice")
    assert list(distance.index) == ["default"]    # e0.7: one seed on i, no s.e. there
    row = distance.loc["default"]
    assert row["rms"] == pytest.approx(math.sqrt(0.0018 / 3), rel=1e-9)
    assert row["mean_offset"] == pytest.approx(0.0, abs=1e-12)
    assert row["rise"] == pytest.approx(0.11) and row["rise_exp"] == pytest.approx(0.14)
    assert row["rms_se"] == pytest.approx(0.0, abs=1e-12)    # identical seeds: no scatter


def test_additive_combinations_rank_by_predicted_rms_and_exclude_one_setting_twice(tmp_path):
    """Defaults off the experiment (d 0.40, e 0.47, i 0.54) by +0.03, 0, -0.03; mu0.2 adds
    -0.03 on d only and fn-total +0.03 on i only, so mu0.2+fn-total is predicted exact
    (RMS 0) and ranks first; e0.7 and e0.97 change one setting and never combine."""
    effects = {"default": (0, 0, 0), "mu0.2": (-0.03, 0, 0), "fn-total": (0, 0, 0.03),
               "e0.7": (0.01, 0.01, 0.01), "e0.97": (-0.01, -0.01, -0.01)}
    rows = []
    for choice, shift in effects.items():
        for (sample, phi), dphi in zip((("d", 0.43), ("e", 0.47), ("i", 0.51)), shift):
            for seed in (1, 2):
                rows.append((f"{sample}_{choice}_s{seed}", phi + dphi, phi + dphi, True))
    summary = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows)))
    combos = sensitivity.additive_combinations(summary, top=100)
    assert combos.loc[0, "choices"] == "mu0.2+fn-total"
    assert combos.loc[0, "rms"] == pytest.approx(0.0, abs=1e-12)
    assert combos.loc[0, "rise"] == pytest.approx(0.14)
    assert not combos["choices"].str.contains("e0.7").mul(combos["choices"].str.contains("e0.97")).any()
    assert len(combos) == 12    # 2 x 2 x 3: each of mu0.2, fn-total in or out; e0.7, e0.97 or neither


def test_only_choices_that_move_i_or_e_by_more_than_0_01_run_on_d(tmp_path):
    """The table's cost rule, on the paired sphere-slab means: vdwc-off moves e by -0.013
    (extend, though i moves +0.005); mu0.2 moves neither by more than 0.01 on three seeds
    (stop); gamma0.02 moves i by 0.008 but e has two seeds (open); fn-total moves i by
    +0.05 with e unmeasured (extend: one sample suffices); set II (jkr) is not a setting
    and stays on i and e."""
    effects = {"default": (0, 0), "jkr": (0.02, 0.02), "vdwc-off": (0.005, -0.013),
               "mu0.2": (0.002, -0.009), "gamma0.02": (-0.008, -0.02), "fn-total": (0.05, None)}
    rows = []
    for choice, shift in effects.items():
        for (sample, phi), dphi in zip((("i", 0.48), ("e", 0.45)), shift):
            for seed in (1, 2, 3):
                if dphi is None or (choice == "gamma0.02" and sample == "e" and seed == 3):
                    continue
                rows.append((f"{sample}_{choice}_s{seed}", phi + dphi, phi + dphi + seed * 1e-3, True))
    summary = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows)))
    rule = sensitivity.choices_to_extend(summary).set_index("choice")
    assert rule.loc["vdwc-off", "verdict"] == "extend" and rule.loc["vdwc-off", "moves"] == "e"
    assert rule.loc["mu0.2", "verdict"] == "stop"
    assert rule.loc["gamma0.02", "verdict"] == "open"
    assert rule.loc["fn-total", "verdict"] == "extend" and rule.loc["fn-total", "moves"] == "i"
    assert "default" not in rule.index and "jkr" not in rule.index    # set II: i and e only
    text = sensitivity.extend_markdown(sensitivity.choices_to_extend(summary))
    assert "`vdwc-off`, `fn-total`" in text and "below it: `mu0.2`" in text


def test_runs_setting_names_box_preset_and_rule(tmp_path):
    """The sensitivity figure's title line: the distinct boxes and presets of the runs and
    their adhesion rule; a table without the column ran with γ kept (none)."""
    import pandas as pd

    from analysis.post.sensitivity import CHOICE_MEANING, runs_setting

    a = tmp_path / "a.csv"
    pd.DataFrame({"box_factor": [3.5, 3.6, 3.5], "preset": ["quick"] * 3}).to_csv(a, index=False)
    assert runs_setting([a]) == "box 3.5, 3.6 ⟨d⟩, preset quick, adhesion scaling none (γ and A_H kept)"
    b = tmp_path / "b.csv"
    pd.DataFrame({"box_factor": [6.0], "preset": ["quick"],
                  "adhesion_scaling": ["similar"]}).to_csv(b, index=False)
    assert runs_setting([b]) == "box 6 ⟨d⟩, preset quick, adhesion scaling similar"
    assert CHOICE_MEANING["realY"] == "real Y (S = 1)"


def test_a_cell_of_another_preset_pairs_with_that_presets_own_reference(tmp_path):
    """Cells at the similar rule (S = 0.001) pair with similar-default, not with the
    default cell of another S: classic JKR adds +0.10 to similar-default, its hysteresis
    off takes 0.06 back from classic JKR (-0.06 against similar-cjkr, not +0.04 against
    similar-default), set II's DMT is read against set II (+0.01 on similar-set2's
    -0.02), and rolling against similar-default. The default cell of S = 0.005 sits 0.03
    below similar-default and is paired with nothing of the similar rows."""
    phi = {"default": 0.42, "similar-default": 0.45, "similar-cjkr": 0.55,
           "similar-cjkr-nohyst": 0.49, "similar-set2": 0.43, "similar-set2-dmt": 0.44,
           "similar-roll0.1": 0.47, "fn-total": 0.44}
    scatter = {1: 0.0, 2: 0.03, 3: -0.02}
    rows = [(f"i_{c}_s{seed}", p + dp, p + dp, True) for c, p in phi.items()
            for seed, dp in scatter.items()]
    s = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows))).set_index("choice")
    expect = {"similar-default": ("", 0.0), "similar-cjkr": ("similar-default", 0.10),
              "similar-cjkr-nohyst": ("similar-cjkr", -0.06),
              "similar-set2": ("similar-default", -0.02), "similar-set2-dmt": ("similar-set2", 0.01),
              "similar-roll0.1": ("similar-default", 0.02), "fn-total": ("default", 0.02)}
    for choice, (ref, dphi) in expect.items():
        assert s.loc[choice, "reference"] == ref
        assert s.loc[choice, "dphi_slab"] == pytest.approx(dphi, abs=1e-12)
        assert s.loc[choice, "dphi_slab_se"] == pytest.approx(0.0, abs=1e-12)    # paired: no scatter
    explicit = sensitivity.paired_differences(sensitivity.read_runs(_results(tmp_path, rows)),
                                              {"default": None}, "default").set_index("choice")
    assert explicit.loc["similar-cjkr", "reference"] == "default"    # --reference: one for all
