"""The committed inputs of the tests, and synthetic convergence and results tables.

tests/data/results_small.csv is a small synthetic results table (3 models x 4 samples, one
run not relaxed), tests/data/run_small a tiny synthetic deposition (30 spheres, start /
during / final); :func:`results_table` builds a synthetic results table of the published
samples.  results/quick holds the committed runs of the quick study, which the
tests that check the repository's own results read on purpose.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from analysis.paths import REPO_ROOT

DATA = Path(__file__).resolve().parents[1] / "data"
RESULTS_SMALL = DATA / "results_small.csv"
RUN_SMALL = DATA / "run_small"
QUICK = REPO_ROOT / "results" / "quick"


def convergence_table(tmp_path):
    rows = [  # sample x: three seeds at 0.01, one run at 0.05 and 0.1, a box-8 run
        ("x", 0.01, 6, 1, 0.50), ("x", 0.01, 6, 2, 0.52), ("x", 0.01, 6, 3, 0.48),
        ("x", 0.05, 6, 1, 0.51), ("x", 0.1, 6, 1, 0.505), ("x", 0.01, 8, 1, 0.49),
    ]
    df = pd.DataFrame(rows, columns=["sample", "stiffness_scale", "box_factor", "seed", "phi_mean"])
    df["phi_std"] = 0.04
    df["model"], df["mean_d_um"], df["wall_s"], df["relaxed_by"] = "jkr+vdw", 10.0, 600.0, "frozen packing"
    path = tmp_path / "convergence.csv"
    df.to_csv(path, index=False)
    return path


def results_table(phi, phi_std=0.01):
    """A synthetic results table of the published samples: ``phi`` maps a model to
    ``{sample: [Phi of seed 1, seed 2, ...]}``; one relaxed run per seed, at the sample's
    published <d> (data/samples.csv), with sub-box spread ``phi_std``."""
    from analysis.sample.psd import load_samples

    d = load_samples()["mean_d_um"]
    rows = [{"name": f"{s}_{m}_s{k}", "sample": s, "model": m, "seed": k,
             "mean_d_um": float(d[s]), "phi_mean": float(p), "phi_std": phi_std,
             "relaxed": True}
            for m, by_sample in phi.items() for s, seeds in by_sample.items()
            for k, p in enumerate(seeds, 1)]
    return pd.DataFrame(rows)
