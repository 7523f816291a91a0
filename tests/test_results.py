"""Tests of the results layer: the Eq. 12 fit (analysis.post.fit), the figures
(analysis.post.figures), the report (analysis.post.report) and ``powderpack fit``.

No LAMMPS: the figures and the report are made from a small committed, synthetic results
table (tests/data/results_small.csv, 3 models x 4 samples, one run not relaxed) and a
tiny synthetic deposition (tests/data/run_small: 30 spheres, start / during / final).
"""
from __future__ import annotations

import argparse
import ast
import json
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.errors import ParameterError
from analysis.paths import REPO_ROOT
from analysis.post import figures, report
from analysis.post.fit import eq12, fit_eq12, fit_experiment, fit_results, read_results
from analysis.sample.psd import load_samples
from powderpack.commands import fit as fit_cmd

DATA = Path(__file__).resolve().parent / "data"
RESULTS_SMALL = DATA / "results_small.csv"
RUN_SMALL = DATA / "run_small"
SAMPLES = list("abcdefghi")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

TRUE = {"phi_inf": 0.64, "C": 1.2, "alpha": 1.1}


def _synthetic(n=20, noise=0.005, seed=20140827):
    d = np.geomspace(4.0, 52.0, n)
    rng = np.random.default_rng(seed)
    phi = eq12(d, TRUE["phi_inf"], TRUE["C"], TRUE["alpha"]) + rng.normal(0.0, noise, n)
    return d, phi


# ---------------------------------------------------------------------------
# Eq. 12 fit
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [20140827, 1, 2])
def test_fit_recovers_parameters_phi_inf_fixed(seed):
    """Phi_inf = 0.64 fixed, C = 1.2, alpha = 1.1, 20 sizes 4-52 um, noise sd 0.005:
    C and alpha within 3 standard uncertainties and within 10 % of the truth."""
    d, phi = _synthetic(seed=seed)
    f = fit_eq12(d, phi)
    assert not f.free_phi_inf and f.phi_inf == 0.64 and f.phi_inf_err == 0.0
    for key in ("C", "alpha"):
        est, err = getattr(f, key), getattr(f, f"{key}_err")
        assert 0 < err < 0.1 * TRUE[key]
        assert abs(est - TRUE[key]) < 3 * err, (key, est, err)
        assert abs(est - TRUE[key]) < 0.1 * TRUE[key]
    # the rms residual estimates the noise (sd 0.005; 18 degrees of freedom)
    assert 0.5 * 0.005 < f.rms < 1.6 * 0.005
    assert f.n == 20 and f.r > 0.99


@pytest.mark.parametrize("seed", [20140827, 1, 2])
def test_fit_recovers_parameters_phi_inf_free(seed):
    """As above with Phi_inf fitted too: all three within 3 sigma and 10 %."""
    d, phi = _synthetic(seed=seed)
    f = fit_eq12(d, phi, free_phi_inf=True)
    assert f.free_phi_inf and f.phi_inf_err > 0
    for key in ("phi_inf", "C", "alpha"):
        est, err = getattr(f, key), getattr(f, f"{key}_err")
        assert abs(est - TRUE[key]) < 3 * err, (key, est, err)
        assert abs(est - TRUE[key]) < 0.1 * TRUE[key]
    assert f.covariance.shape == (3, 3)


def test_fit_noise_free_is_exact():
    """Noise-free data: parameters to 1e-6 relative, r > 0.99 (in fact 1), rms ~ 0."""
    d = np.geomspace(4.0, 52.0, 9)
    phi = eq12(d, **TRUE)
    for free in (False, True):
        f = fit_eq12(d, phi, free_phi_inf=free)
        assert f.r > 0.99
        assert f.rms < 1e-9
        assert f.C == pytest.approx(TRUE["C"], rel=1e-6)
        assert f.alpha == pytest.approx(TRUE["alpha"], rel=1e-6)
        assert f.phi_inf == pytest.approx(TRUE["phi_inf"], rel=1e-6)
        np.testing.assert_allclose(f(d), phi, atol=1e-9)


def test_fit_flags_size_independent_data_as_undetermined():
    """Data with no size dependence (constant 0.45 plus noise of 0.01): with Phi_inf free
    Eq. 12 can only reach them at alpha -> 0, where Phi_inf and C trade one for the other,
    so the fit is flagged undetermined and phi_const is the plain mean, with the standard
    error s/sqrt(n) (to 1e-12; curve_fit's own errors would be 1e5 and more). A fit
    of real Eq. 12 data (and the experiment's, with Phi_inf free: condition ~2e3) stays
    determined; with sigma given phi_const is the 1/sigma^2-weighted mean."""
    rng = np.random.default_rng(7)
    d = np.geomspace(14.0, 52.0, 5)
    phi = 0.45 + 0.01 * rng.standard_normal(d.size)
    f = fit_eq12(d, phi, free_phi_inf=True)
    assert not f.determined and abs(f.alpha) < 0.01
    assert f.phi_const == pytest.approx(phi.mean(), rel=1e-12)
    assert f.phi_const_err == pytest.approx(phi.std(ddof=1) / np.sqrt(d.size), rel=1e-12)
    assert "not determined" in f.describe() and f.as_dict()["determined"] is False
    s = np.array([0.01, 0.01, 0.02, 0.02, 0.04])
    w = fit_eq12(d, phi, sigma=s, free_phi_inf=True, absolute_sigma=True)
    assert w.phi_const == pytest.approx(np.sum(phi / s**2) / np.sum(1 / s**2), rel=1e-12)
    assert w.phi_const_err == pytest.approx(1 / np.sqrt(np.sum(1 / s**2)), rel=1e-12)
    dd, pp = _synthetic()
    assert fit_eq12(dd, pp, free_phi_inf=True).determined
    assert fit_experiment(free_phi_inf=True).determined


def test_fit_weights():
    """Equal sigma = unweighted estimates; absolute_sigma=True with the true noise gives
    errors close to the chi2-scaled ones (reduced chi2 ~ 1); weights change the fit when
    one point is declared much less certain."""
    d, phi = _synthetic()
    plain = fit_eq12(d, phi)
    same = fit_eq12(d, phi, sigma=np.full(d.size, 0.005))
    assert same.weighted and not plain.weighted
    assert same.C == pytest.approx(plain.C, rel=1e-8)
    assert same.alpha == pytest.approx(plain.alpha, rel=1e-8)
    absolute = fit_eq12(d, phi, sigma=np.full(d.size, 0.005), absolute_sigma=True)
    ratio = absolute.C_err / same.C_err
    assert ratio == pytest.approx(1.0 / np.sqrt(same.chi2_red), rel=1e-6)
    assert 0.5 < same.chi2_red < 2.0
    phi_out = phi.copy()
    phi_out[0] -= 0.1     # an outlier at the smallest size ...
    s = np.full(d.size, 0.005)
    s[0] = 1.0            # ... declared uncertain: the weighted fit nearly ignores it
    w = fit_eq12(d, phi_out, sigma=s)
    u = fit_eq12(d, phi_out)
    assert abs(w.C - plain.C) < 0.2 * abs(u.C - plain.C)


def test_fit_experiment_is_physical():
    """data/samples.csv with Phi_inf = 0.64 fixed: C > 0, alpha > 0, r > 0.9; with
    Phi_inf free: Phi_inf above every measured Phi."""
    f = fit_experiment()
    assert f.n == 9 and f.label == "experiment" and not f.weighted
    assert f.C > 0 and f.alpha > 0 and f.r > 0.9
    assert f.phi_inf == 0.64 and f.phi_inf_err == 0.0
    # Eq. 12 at the smallest and largest sizes brackets the data range
    assert f(3.88) < 0.3 and f(52.04) > 0.5
    g = fit_experiment(free_phi_inf=True)
    assert g.phi_inf > load_samples()["phi_exp"].max()
    assert g.C > 0 and g.alpha > 0 and g.r > 0.9
    assert fit_experiment(exclude=["f"]).n == 8


def test_fit_errors():
    """Fewer than 3 points (4 with Phi_inf free), bad sizes, bad sigma, unknown model."""
    with pytest.raises(ParameterError, match="at least 3 points"):
        fit_eq12([4.0, 10.0], [0.2, 0.4])
    with pytest.raises(ParameterError, match="at least 4 points"):
        fit_eq12([4.0, 10.0, 50.0], [0.2, 0.4, 0.5], free_phi_inf=True)
    with pytest.raises(ParameterError, match="positive"):
        fit_eq12([0.0, 10.0, 50.0], [0.2, 0.4, 0.5])
    with pytest.raises(ParameterError, match="positive"):
        fit_eq12([-4.0, 10.0, 50.0], [0.2, 0.4, 0.5])
    with pytest.raises(ParameterError, match="distinct sizes"):
        fit_eq12([10.0, 10.0, 10.0], [0.2, 0.4, 0.5])
    with pytest.raises(ParameterError, match="sigma"):
        fit_eq12([4.0, 10.0, 50.0], [0.2, 0.4, 0.5], sigma=[0.01, 0.0, 0.01])
    with pytest.raises(ParameterError, match="different lengths"):
        fit_eq12([4.0, 10.0, 50.0], [0.2, 0.4])
    with pytest.raises(ParameterError, match="positive"):
        eq12([-1.0], 0.64, 1.0, 1.0)
    with pytest.raises(ParameterError, match="unknown model"):
        fit_results(RESULTS_SMALL, "hertz")
    df = read_results(RESULTS_SMALL)
    with pytest.raises(ParameterError, match="at least 3 points"):
        fit_results(df[df["sample"] != "a"].iloc[:5], "jkr")   # 2 jkr rows left
    with pytest.raises(ParameterError, match="does not exist"):
        fit_results(DATA / "no_such.csv", "jkr")


def test_fit_results_table():
    """Rows of one model; weighted by phi_std (all > 0); relaxed_only drops the run that
    hit the time limit (sample a, jkr+vdw)."""
    f = fit_results(RESULTS_SMALL, "jkr+vdw")
    assert f.n == 4 and f.weighted and f.label == "jkr+vdw"
    assert f.C > 0 and f.alpha > 0 and f.r > 0.99
    assert fit_results(RESULTS_SMALL, "jkr+vdw", relaxed_only=True).n == 3
    assert not fit_results(RESULTS_SMALL, "jkr", use_sigma=False).weighted
    df = pd.read_csv(RESULTS_SMALL)
    df.loc[df["model"] == "none", "phi_std"] = np.nan   # e.g. n_sub = 1: no sigma
    assert not fit_results(df, "none").weighted
    d = fit_results(RESULTS_SMALL, "jkr").as_dict()
    for key in ("phi_inf", "phi_inf_err", "C", "C_err", "alpha", "alpha_err", "r", "rms", "n"):
        assert key in d
    json.dumps(d)


# ---------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------
def _check_pair(paths):
    png, pdf = paths
    assert png.suffix == ".png" and pdf.suffix == ".pdf"
    assert png.stat().st_size > 10_000 and pdf.stat().st_size > 2_000
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert pdf.read_bytes()[:5] == b"%PDF-"


@pytest.fixture(scope="module")
def figure_dir(tmp_path_factory):
    """Figs. 1-4 made by the command line from the committed small data (Fig. 4 from a
    synthetic convergence table); the default run folder of Fig. 2 is the jkr+vdw run of
    sample i named in the table (run_small)."""
    out = tmp_path_factory.mktemp("figures")
    table = _convergence_table(out)
    assert figures.main(["--results", str(RESULTS_SMALL), "--out", str(out),
                         "--convergence", str(table)]) == 0
    return out


def test_figures_main_makes_all_four(figure_dir):
    for stem in figures.FIGURE_STEMS.values():
        _check_pair((figure_dir / f"{stem}.png", figure_dir / f"{stem}.pdf"))


def test_find_snapshots():
    paths = figures.find_snapshots(RUN_SMALL)
    assert [p.name for p in paths] == ["snap_000.dump", "snap_001.dump", "final.dump"]
    assert figures.default_run_dir(RESULTS_SMALL) == RUN_SMALL
    assert figures.find_snapshots(DATA / "no_such_run") == []


def test_figure_deposition_with_times(tmp_path):
    """With result.json (dt_s) the panels get times; colour by z works too; a folder with
    no dumps is a ParameterError."""
    run = tmp_path / "run"
    shutil.copytree(RUN_SMALL, run)
    (run / "result.json").write_text(json.dumps({"dt_s": 1.6e-8, "sample": "i",
                                                 "model": "jkr+vdw", "n_particles": 30}))
    _check_pair(figures.figure_deposition(run, tmp_path / "fig2", color_by="z"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(ParameterError, match="at least two dumps"):
        figures.figure_deposition(tmp_path / "empty", tmp_path / "x")


def test_figure_phi_missing_models(tmp_path):
    """Fig. 3 with only set III, with only set I (no set III fit), and experiment only."""
    df = read_results(RESULTS_SMALL)
    _check_pair(figures.figure_phi(df[df["model"] == "jkr+vdw"], tmp_path / "iii"))
    _check_pair(figures.figure_phi(df[df["model"] == "none"], tmp_path / "i"))
    _check_pair(figures.figure_phi(df[df["model"] == "jkr+vdw"].iloc[:2], tmp_path / "two"))
    _check_pair(figures.figure_phi(None, tmp_path / "exp"))


def test_figures_main_skips_fig2_without_snapshots(tmp_path, capsys):
    """A results table whose runs are not next to it: Fig. 2 skipped with a message."""
    table = tmp_path / "results.csv"
    shutil.copy(RESULTS_SMALL, table)
    out = tmp_path / "figs"
    assert figures.main(["--results", str(table), "--out", str(out)]) == 0
    assert "Fig. 2 skipped" in capsys.readouterr().err
    assert not (out / "fig2_deposition.png").exists()
    assert (out / "fig3_phi.png").stat().st_size > 0


# ---------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------
def test_report(figure_dir, tmp_path):
    """Markdown + HTML: every sample, the fit parameters, settings and provenance, the
    figures by relative paths that resolve, the paper-cost section only if its file
    exists."""
    cost = tmp_path / "paper_cost.json"
    cost.write_text(json.dumps({"n_particles": 6172, "wall_per_run_h": 12.5,
                                "estimate": {"total_core_h": 340.0}}))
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


# ---------------------------------------------------------------------------
# powderpack fit
# ---------------------------------------------------------------------------
def _fit_cli(argv):
    p = argparse.ArgumentParser(prog="powderpack")
    fit_cmd.add_parser(p.add_subparsers(dest="command"))
    args = p.parse_args(["fit"] + argv)
    return args.func(args)


def test_fit_command(capsys):
    assert _fit_cli(["--experiment", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    fe = fit_experiment()
    for key in ("phi_inf", "C", "alpha", "r", "phi_inf_err", "C_err", "alpha_err"):
        assert out[key] == pytest.approx(getattr(fe, key))
    assert _fit_cli([str(RESULTS_SMALL), "--model", "jkr+vdw", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n"] == 4 and out["weighted"] and out["phi_inf_err"] == 0.0
    assert _fit_cli([str(RESULTS_SMALL), "--model", "jkr", "--free-phi-inf"]) == 0
    assert "Phi_inf = " in capsys.readouterr().out
    for argv, msg in (([str(RESULTS_SMALL)], "--model"),
                      ([], "--experiment"),
                      (["--experiment", str(RESULTS_SMALL)], "not both"),
                      ([str(DATA / "no_such.csv"), "--model", "jkr"], "does not exist")):
        assert _fit_cli(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("powderpack fit: error:") and msg in err


# ---------------------------------------------------------------------------
# the import graph of analysis/
# ---------------------------------------------------------------------------
# what the NumPy twin of the law and the post-processing never reach: the engine, the
# driver, MPI, and the compiled law (loaded through ctypes)
ENGINE = ("lammps", "powderpack", "mpi4py", "ctypes")


def _analysis_modules():
    """(name, source file) of the analysis package and every module in it, found by
    walking the package (a new module is covered without being listed here)."""
    import analysis

    found = [("analysis", analysis.__file__)]
    for info in pkgutil.walk_packages(analysis.__path__, "analysis."):
        found.append((info.name, info.module_finder.find_spec(info.name).origin))
    return sorted(found)


def _imported_names(name, path):
    """Every module an import statement of the module's source names, wherever the
    statement stands (module level or inside a function), relative imports resolved; an
    import by computed name (importlib.import_module, __import__) or NumPy's ctypes loader
    is returned as <...>, since its target is not in the statement."""
    tree = ast.parse(Path(path).read_text(encoding="utf-8"), path)
    package = name if Path(path).name == "__init__.py" else name.rpartition(".")[0]
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package.rsplit(".", node.level - 1)[0] if node.level else ""
            module = ".".join(part for part in (base, node.module) if part)
            names += [module, *(f"{module}.{alias.name}" for alias in node.names)]
        elif isinstance(node, ast.Attribute) and node.attr in ("import_module", "ctypeslib"):
            names.append(f"<{node.attr}>")
        elif isinstance(node, ast.Name) and node.id == "__import__":
            names.append("<__import__>")
    return names


def test_analysis_import_graph_reaches_no_engine():
    """analysis/ (the NumPy twin of the law, the sampling, the measurement and the
    post-processing) stands without LAMMPS and the C++: no import statement of any of its
    modules, at module level or inside a function, names lammps, powderpack, mpi4py or
    ctypes, and none imports by a computed name.  The source is read rather than run
    because this project's engine imports are lazy (inside functions): a module can reach
    LAMMPS without loading it at import, and only its statements show that.  A fresh
    interpreter that imports every module then holds none of those packages and has mapped
    no library of build/laws (the plugin, the law's C ABI)."""
    modules = _analysis_modules()
    assert {"analysis.model.forces", "analysis.model.collision", "analysis.sample.packing",
            "analysis.post.report"} <= {m for m, _ in modules}
    bad = [f"{m}: {n}" for m, path in modules for n in _imported_names(m, path)
           if n.startswith("<") or n.split(".")[0] in ENGINE]
    assert not bad, "analysis reaches the engine:\n" + "\n".join(bad)
    code = ("import importlib, json, sys\n"
            f"for m in {[m for m, _ in modules]!r}:\n    importlib.import_module(m)\n"
            "try:\n    maps = open('/proc/self/maps').read()\n"
            "except OSError:\n    maps = ''\n"
            "print(json.dumps({'modules': sorted(sys.modules), 'maps': maps}))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, capture_output=True,
                         text=True, check=True, timeout=300).stdout
    loaded = json.loads(out)
    assert not [m for m in loaded["modules"] if m.split(".")[0] in ("lammps", "powderpack", "mpi4py")]
    assert str(REPO_ROOT / "build" / "laws") not in loaded["maps"]


# the layers of analysis/ and what each may import of the others (README.md, "Layout")
LAYERS = {"analysis.model": (), "analysis.sample": ("analysis.model",),
          "analysis.post": ("analysis.model", "analysis.sample")}


def _layer(name):
    return next((layer for layer in LAYERS if name == layer or name.startswith(layer + ".")), None)


def _layer_violations(name, path):
    """The imports of module ``name`` (source ``path``) that reach a layer above its own."""
    own = _layer(name)
    allowed = (own, *LAYERS[own]) if own else ()
    return [f"{name}: {n}" for n in _imported_names(name, path)
            if _layer(n) is not None and _layer(n) not in allowed]


def test_analysis_layers_import_only_the_layers_below(tmp_path):
    """model imports nothing of sample or post, sample nothing of post, and the top-level
    helpers (errors, paths, atomic_write) none of the layers; read from the import
    statements, wherever they stand.  Every module of analysis/ but those helpers lies in
    one of the layers, and the check finds a planted upward import in each form."""
    modules = _analysis_modules()
    helpers = {"analysis", "analysis.errors", "analysis.paths", "analysis.atomic_write"}
    assert not [m for m, _ in modules if m not in helpers and _layer(m) is None]
    bad = [v for m, path in modules for v in _layer_violations(m, path)]
    assert not bad, "an analysis layer imports a layer above it:\n" + "\n".join(bad)
    for statement in ("from analysis.post.fit import MODELS", "from analysis import sample",
                      "import analysis.post.figures", "from ..post import fit"):
        planted = tmp_path / "planted.py"
        planted.write_text(f"def f():\n    {statement}\n", encoding="utf-8")
        assert _layer_violations("analysis.model.planted", planted), statement
    assert not _layer_violations("analysis.post.planted", planted)


def _convergence_table(tmp_path):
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


def test_convergence_summary_against_hand_values(tmp_path):
    """Seed mean and scatter and the distance to the stiffest scale, computed by hand:
    at 0.01 the three seeds give mean 0.50, std 0.02; the stiffest (0.1) gives 0.505.
    The box-8 run is kept out of the box-6 comparison; sub-box s.e. = 0.04 / 2."""
    from analysis.post.convergence import convergence_summary

    s = convergence_summary(_convergence_table(tmp_path), {"x": 0.01}).set_index("stiffness_scale")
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
    table = _convergence_table(tmp_path)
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
    value is the quick rule's (powderpack.deposit.auto_stiffness_scale) for a's committed
    convergence particles, whose smallest is 1.05 um: there Y/20 is the stiffest scale
    at which the smallest pair's adhesive overlap stays within 1 % of d.  This part reads
    the committed results/convergence on purpose: it checks the repository's own data
    (the Makefile's value against the committed run, the report's row for a from the
    committed table), not the code on an input of its own."""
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
    assert auto_stiffness_scale(2 * float(radii.min()), GLASS) == pytest.approx(given["a"])
    # and the report then states quick - Phi(Y) for a
    md, _ = report.write_report(None, tmp_path / "r.md", figures_dir=tmp_path,
                                convergence=REPO_ROOT / "results/convergence/results.csv",
                                quick_scales=given)
    row = next(line for line in md.read_text().splitlines() if line.startswith("| a | Eq. 11 |"))
    assert re.search(r"\| [+-]0\.\d{3} ± 0\.\d{3} \|", row), row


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

    d = paired_differences(_convergence_table(tmp_path), {"x": 0.01}).set_index("stiffness_scale")
    assert d.loc[0.05, "n_pairs"] == 1 and d.loc[0.05, "mean_difference"] == pytest.approx(0.01)
    assert np.isnan(d.loc[0.05, "difference_se"])
    df = pd.read_csv(_convergence_table(tmp_path))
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

    table = _convergence_table(tmp_path)
    png, pdf = figure_convergence(table, tmp_path / "fig4", {"x": 0.01})
    assert png.stat().st_size > 10_000 and pdf.stat().st_size > 1_000
    text = report.render_markdown(report.build_report(None, figures_dir=tmp_path, report_dir=tmp_path,
                                                      convergence=table))
    assert "Stiffness convergence of the quick preset" in text and "+0.005" in text


def test_report_settings_read_as_printed():
    """Two runs of sample h made on two CPUs have <d> 44.38 um differing in the 15th digit:
    the report lists one value, not '44.38, 44.38'.  The relaxation line counts the
    criteria that ended the runs (frozen packing, kinetic energy) instead of naming one."""
    from analysis.post import report

    df = pd.DataFrame({"mean_d_um": [44.380000000000003, 44.379999999999995, 52.04]})
    assert report._values(df, "mean_d_um", ".2f") == "44.38, 52.04"
    res = pd.DataFrame({"name": ["a", "b", "c"], "relaxed": [True, True, False],
                        "relaxed_by": ["frozen packing", "kinetic energy", "time limit"]})
    text = " ".join(str(b) for b in report._settings_section(res))
    assert "2 of 3 runs relaxed (1 by frozen packing, 1 by kinetic energy)." in text
    assert "Not relaxed (time limit reached): c." in text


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
