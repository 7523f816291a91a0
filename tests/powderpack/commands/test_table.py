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
