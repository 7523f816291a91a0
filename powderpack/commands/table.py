"""`powderpack table RESULTS.csv`: Phi per sample and model beside the experiment, the mean
over seeds +- its standard error where a cell has several seeds."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from analysis.errors import ParameterError
from analysis.model.parameters import MODELS


def add_parser(sub):
    p = sub.add_parser("table", help="Phi per sample and model beside the experiment")
    p.add_argument("results", help="results.csv of a batch")
    p.set_defaults(func=run)


CELL_WIDTH = 20


def _cell(sel) -> str:
    """Phi of the runs of one sample and model: several runs of distinct seeds are one
    cell, their mean +- its standard error and the seed count (as Fig. 3 and
    docs/results.md); one run, +- the std over its 4 sub-boxes; runs of other settings
    (seeds repeated), the first of them marked +."""
    from analysis.post.fit import seed_means

    flag = "" if bool(sel.get("relaxed", pd.Series([True])).all()) else "*"
    seeds = sel["seed"] if "seed" in sel else None
    if len(sel) >= 2 and seeds is not None and seeds.is_unique:
        c = seed_means(sel.assign(mean_d_um=sel.get("mean_d_um", 1.0))).iloc[0]
        return f"{c.phi:.3f} +- {c.phi_sem:.3f} n={int(c.n_seeds)}{flag}"
    r = sel.iloc[0]
    flag = ("" if bool(r.get("relaxed", True)) else "*") + ("+" if len(sel) > 1 else "")
    return f"{r['phi_mean']:.3f} +- {r['phi_std']:.3f}{flag}"


def format_table(results_csv: Path) -> str:
    from analysis.sample.psd import load_samples

    path = Path(results_csv)
    if not path.exists():
        raise ParameterError(f"results table {path} does not exist")
    try:
        res = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        res = pd.DataFrame()
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ParameterError(f"results table {path} is not a readable CSV table ({exc})") from None
    if res.empty or "phi_mean" not in res:    # an interrupted batch's table before its first row
        raise ParameterError(f"results table {path} holds no finished run yet")
    exp = load_samples()
    lines = [f"{'sample':>6} {'<d>/um':>7} {'exp':>6} " + " ".join(f"{m:>{CELL_WIDTH}}" for m in MODELS)]
    for s, row in exp.iterrows():
        cells = []
        for m in MODELS:
            sel = res[(res["sample"] == s) & (res["model"] == m)] if "sample" in res else res.iloc[0:0]
            cells.append(_cell(sel) if len(sel) else "-")
        lines.append(f"{s:>6} {row['mean_d_um']:7.2f} {row['phi_exp']:6.2f} "
                     + " ".join(f"{c:>{CELL_WIDTH}}" for c in cells))
    lines.append("Phi (Eq. 11): one run, +- the std over its 4 sub-boxes; n=k, the mean over k seeds "
                 "+- its standard error; * = a run hit the time limit before relaxing; "
                 "+ = the first of several runs of other settings, all listed below")
    if "sample" in res and res.duplicated(["sample", "model"]).any():
        # several runs per sample and model (seeds, a convergence study): list them all
        lines.append("")
        lines.append(f"{'name':>24} {'sample':>6} {'model':>8} {'Y scale':>8} {'box':>5} {'N':>6} "
                     f"{'Phi':>7} {'std':>6} {'exact':>7} {'relaxed_by':>15}")
        for _, r in res.sort_values(["sample", "model", "stiffness_scale", "box_factor"]).iterrows():
            lines.append(f"{str(r.get('name', '')):>24} {r['sample']:>6} {r['model']:>8} "
                         f"{r['stiffness_scale']:8.3g} {r['box_factor']:5.1f} {int(r['n_particles']):6d} "
                         f"{r['phi_mean']:7.4f} {r['phi_std']:6.3f} {r['phi_exact_mean']:7.4f} "
                         f"{str(r.get('relaxed_by', '')):>15}")
    return "\n".join(lines)


def run(args) -> int:
    print(format_table(Path(args.results)))
    return 0
