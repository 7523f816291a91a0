"""`powderpack table`: the results beside the experiment, one cell per sample and model."""
from __future__ import annotations

import pandas as pd


def test_table_flags_unrelaxed_and_repeated_cells(tmp_path):
    """`powderpack table`: one cell per sample and model beside the experiment; a run that
    hit its time limit is marked *, a cell with several runs shows the first marked + and
    lists every run below (the two forms of studies/tangential_form.csv, say)."""
    from powderpack.commands.table import format_table
    rows = pd.DataFrame({
        "name": ["i_a", "i_b", "e_a"], "sample": ["i", "i", "e"], "model": ["jkr+vdw"] * 3,
        "phi_mean": [0.4628, 0.4738, 0.43], "phi_std": [0.042, 0.067, 0.03],
        "phi_exact_mean": [0.462, 0.464, 0.44], "relaxed": [True, True, False],
        "relaxed_by": ["frozen packing"] * 2 + ["time limit"], "stiffness_scale": [0.005] * 2 + [0.01],
        "box_factor": [6.0] * 3, "n_particles": [1368, 1368, 1495]})
    rows.to_csv(tmp_path / "r.csv", index=False)
    out = format_table(tmp_path / "r.csv").splitlines()
    line_i = next(x for x in out if x.split()[:1] == ["i"])
    line_e = next(x for x in out if x.split()[:1] == ["e"])
    assert line_i.rstrip().endswith("0.463 +- 0.042+") and "0.54" in line_i
    assert line_e.rstrip().endswith("0.430 +- 0.030*")
    listed = [x for x in out if x.strip().startswith(("i_a", "i_b", "e_a"))]
    assert len(listed) == 3 and "0.4738" in next(x for x in listed if "i_b" in x)


def test_table_cell_of_seeds_is_their_mean_and_standard_error(tmp_path):
    """Three seeds of one sample and model are one cell: Phi 0.44, 0.45, 0.46 give the mean
    0.450 +- s/sqrt(3) = 0.010/1.732 = 0.006 with n=3 (the error bar of Fig. 3), not the
    first run; a single seed keeps +- its sub-box std, and the runs are listed below."""
    from powderpack.commands.table import format_table
    rows = pd.DataFrame({
        "name": ["e_s1", "e_s2", "e_s3", "i_s1"], "sample": ["e", "e", "e", "i"],
        "model": ["jkr+vdw"] * 4, "seed": [1, 2, 3, 1], "mean_d_um": [19.87] * 3 + [52.04],
        "phi_mean": [0.44, 0.45, 0.46, 0.50], "phi_std": [0.03, 0.02, 0.04, 0.05],
        "phi_exact_mean": [0.44, 0.45, 0.46, 0.5], "relaxed": [True] * 4,
        "relaxed_by": ["frozen packing"] * 4, "stiffness_scale": [0.001] * 4,
        "box_factor": [6.0] * 4, "n_particles": [1495, 1414, 1601, 1368]})
    rows.to_csv(tmp_path / "r.csv", index=False)
    out = format_table(tmp_path / "r.csv").splitlines()
    line_e = next(x for x in out if x.split()[:1] == ["e"])
    line_i = next(x for x in out if x.split()[:1] == ["i"])
    assert line_e.rstrip().endswith("0.450 +- 0.006 n=3")
    assert line_i.rstrip().endswith("0.500 +- 0.050")
    assert len([x for x in out if x.strip().startswith(("e_s", "i_s"))]) == 4
