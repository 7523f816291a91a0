"""The figures (analysis.post.figures), made without LAMMPS from the committed small data: a
synthetic results table (tests/data/results_small.csv, 3 models x 4 samples, one run not
relaxed) and a tiny synthetic deposition (tests/data/run_small: 30 spheres, start / during /
final).  Fig. 3's means over seeds, error bars, fits and the previous model's overlay are
checked on the drawn artists of synthetic results tables."""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.post import figures
from analysis.post.fit import eq12, read_results
from analysis.sample.psd import load_samples
from tests.helpers.data import DATA, RESULTS_SMALL, RUN_SMALL, results_table

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _check_pair(paths):
    png, pdf = paths
    assert png.suffix == ".png" and pdf.suffix == ".pdf"
    assert png.stat().st_size > 10_000 and pdf.stat().st_size > 2_000
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert pdf.read_bytes()[:5] == b"%PDF-"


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
    """A results table whose runs are not next to it: Fig. 2 skipped with a message; a
    --previous table that does not exist is passed over."""
    table = tmp_path / "results.csv"
    shutil.copy(RESULTS_SMALL, table)
    out = tmp_path / "figs"
    assert figures.main(["--results", str(table), "--out", str(out),
                         "--previous", str(tmp_path / "no_such.csv")]) == 0
    assert "Fig. 2 skipped" in capsys.readouterr().err
    assert not (out / "fig2_deposition.png").exists()
    assert (out / "fig3_phi.png").stat().st_size > 0


def _legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _errorbar(ax, model):
    return next(c for c in ax.containers if c.get_label() == figures.MODEL_STYLE[model]["label"])


def test_figure_phi_draws_seed_means_with_standard_errors():
    """Set III with seeds 0.50, 0.52, 0.54 at sample i and one seed at e: the marker at
    i is at 0.52 and its bar spans 0.52 -+ 0.011547 (the standard error, to 1e-12); e
    has no standard error but a faint bar of the set's pooled seed SD, 0.02 (i's seeds,
    the weight of e in the fit), and the legend says so; a set without seeds has no bar
    at its one-seed cells."""
    df = results_table({"jkr+vdw": {"i": [0.50, 0.52, 0.54], "e": [0.44]}})
    ax = figures.phi_figure(df).axes[0]
    eb = _errorbar(ax, "jkr+vdw")
    x, y = eb.lines[0].get_xdata(), eb.lines[0].get_ydata()
    np.testing.assert_allclose(x, [19.87, 52.04])
    np.testing.assert_allclose(y, [0.44, 0.52], atol=1e-12)
    bars = [s for s in eb.lines[2][0].get_segments() if len(s)]
    assert len(bars) == 1
    (x0, lo), (x1, hi) = bars[0]
    assert x0 == x1 == pytest.approx(52.04)
    sem = 0.02 / np.sqrt(3)
    assert (hi - 0.52, 0.52 - lo) == (pytest.approx(sem, abs=1e-12), pytest.approx(sem, abs=1e-12))
    assert sem == pytest.approx(0.01155, abs=1e-5)
    faint = [c for c in ax.containers if c not in (eb,) and not c.get_label().startswith("set")]
    segs = [seg for c in faint for seg in c.lines[2][0].get_segments()]
    assert len(segs) == 1
    (x0, lo), (x1, hi) = segs[0]
    assert x0 == pytest.approx(19.87) and (hi - 0.44, 0.44 - lo) == (
        pytest.approx(0.02, abs=1e-12), pytest.approx(0.02, abs=1e-12))
    texts = _legend_texts(ax)
    assert "one seed: faint bar, the set's pooled seed SD (its weight in the fit)" in texts
    assert "error bar: standard error of the mean over the seeds" in texts
    single = figures.phi_figure(results_table({"jkr+vdw": {"i": [0.5], "e": [0.44]}})).axes[0]
    assert "one seed: no error bar" in _legend_texts(single)


def test_figure_phi_fits_fixed_and_free():
    """Set III exactly on Eq. 12 at the nine sizes: its fit is drawn with Phi_inf fixed
    (solid) and free (dashed), as is the experiment's; flat data (no size dependence)
    leave the free fit undetermined: not drawn, and named in the legend."""
    d = load_samples()["mean_d_um"]
    phi = eq12(d.to_numpy(float), 0.64, 1.2, 1.1)
    exact = results_table({"jkr+vdw": {s: [p] for s, p in zip(d.index, phi)}})
    ax = figures.phi_figure(exact).axes[0]
    styles = {ln.get_label().split(":")[0] + (" free" if "(free)" in ln.get_label() else ""):
              ln.get_linestyle() for ln in ax.get_lines() if ln.get_label().startswith("Eq. 12")}
    assert styles == {"Eq. 12, experiment": "-", "Eq. 12, experiment free": "--",
                      "Eq. 12, set III": "-", "Eq. 12, set III free": "--"}
    free = next(ln for ln in ax.get_lines() if ln.get_label().startswith("Eq. 12, set III")
                and "(free)" in ln.get_label())
    np.testing.assert_allclose(free.get_ydata(), eq12(free.get_xdata(), 0.64, 1.2, 1.1),
                               atol=1e-6)
    flat = results_table({"jkr+vdw": {s: [0.45 + 0.01 * (-1) ** k]
                                      for k, s in enumerate(d.index)}})
    ax = figures.phi_figure(flat).axes[0]
    labels = [ln.get_label() for ln in ax.get_lines() if ln.get_label().startswith("Eq. 12, set III")]
    assert len(labels) == 1 and "(free)" not in labels[0]
    assert any(t.startswith("Eq. 12 not drawn: set III") and "not determined" in t
               for t in _legend_texts(ax))


def test_figure_phi_previous_model_overlay(tmp_path):
    """With a second results table its set III seed means are faint open markers labelled
    with its folder and adhesion rule (a table without the column ran with γ kept, none);
    a path that does not exist draws nothing and raises nothing."""
    now = results_table({"jkr+vdw": {"e": [0.43], "i": [0.46]}})
    prev = results_table({"jkr+vdw": {"e": [0.40, 0.42], "i": [0.50]}, "none": {"e": [0.66]}})
    path = tmp_path / "previous.csv"
    prev.to_csv(path, index=False)
    ax = figures.phi_figure(now, previous_results_csv=path).axes[0]
    label = f"{figures.PREVIOUS_LABEL} ({tmp_path.name}/, adhesion scaling none)"
    (over,) = [c for c in ax.collections if c.get_label() == label]
    np.testing.assert_allclose(over.get_offsets(), [[19.87, 0.41], [52.04, 0.50]], atol=1e-12)
    assert over.get_alpha() == pytest.approx(0.35)
    assert len(over.get_facecolors()) == 0 or over.get_facecolors()[0][3] == 0
    assert label in _legend_texts(ax)
    for missing in (tmp_path / "no_such.csv", None):
        ax = figures.phi_figure(now, previous_results_csv=missing).axes[0]
        assert not [c for c in ax.collections if c.get_label().startswith(figures.PREVIOUS_LABEL)]
        assert not [t for t in _legend_texts(ax) if t.startswith(figures.PREVIOUS_LABEL)]
    _check_pair(figures.figure_phi(now, tmp_path / "fig3", previous_results_csv=path))


def test_figure_phi_letters_table_and_set1_note():
    """Fig. 3 names each experimental point by its sample letter, lists the drawn fits'
    parameters in a table under the plot (set III exactly on Eq. 12 with C = 1.2, alpha =
    1.1: its fixed row reads them back), and notes the samples where set I lies above
    Phi_inf = 0.64 (here c and i at 0.66 and 0.67; e at 0.63 is below)."""
    d = load_samples()["mean_d_um"]
    exact = {s: [p] for s, p in zip(d.index, eq12(d.to_numpy(float), 0.64, 1.2, 1.1))}
    fig = figures.phi_figure(results_table({"jkr+vdw": exact,
                                            "none": {"c": [0.66], "e": [0.63], "i": [0.67]}}))
    ax, ax_table = fig.axes[:2]
    letters = {t.get_text() for t in ax.texts}
    assert set("abcdefghi") <= letters
    assert any(t.startswith("set I above Φ∞ on c, i ") for t in letters)
    cells = {(r, c): cell.get_text().get_text() for (r, c), cell in ax_table.tables[0].get_celld().items()}
    row = next(r for (r, c), text in cells.items() if c == 0 and text == "set III, Φ∞ fixed")
    assert cells[row, 2].startswith("1.2 ±") and cells[row, 3].startswith("1.1 ±")


def test_figure_phi_fixed_fit_above_phi_inf():
    """Set I at 0.66-0.68 above the finest sample (0.60): Eq. 12 with Phi_inf = 0.64 and
    C > 0 cannot reach it and runs to a step, so Fig. 3 draws no fixed set I line and
    names the reason in the note (the free fit, Phi_inf = 0.672, is drawn)."""
    phi = {"a": 0.60, "c": 0.66, "d": 0.67, "e": 0.68, "f": 0.66, "g": 0.67, "h": 0.68,
           "i": 0.67}
    ax = figures.phi_figure(results_table({"none": {s: [p] for s, p in phi.items()}})).axes[0]
    labels = [ln.get_label() for ln in ax.get_lines()
              if ln.get_label().startswith("Eq. 12, set I:") and "(fixed)" in ln.get_label()]
    assert labels == []
    assert any("set I, $\\Phi_\\infty$ fixed (the runs lie above $\\Phi_\\infty$ = 0.64)" in t
               for t in _legend_texts(ax))


def test_figure_deposition_start_panel_is_a_slab(tmp_path, monkeypatch):
    """The start panel draws the spheres whose centres lie within half the largest
    diameter of y = Ly/2 (counted here from the dump itself), the other panels every
    sphere: a dilute column is not drawn dense by its projection through the depth."""
    from analysis.sample.packing import read_lammps_dump

    drawn = {}
    monkeypatch.setattr(figures, "save_figure", lambda fig, stem: drawn.setdefault("fig", fig))
    figures.figure_deposition(RUN_SMALL, tmp_path / "fig2")
    paths = figures.find_snapshots(RUN_SMALL)
    start, final = read_lammps_dump(paths[0]), read_lammps_dump(paths[-1])
    mid = 0.5 * (start["box"]["ylo"] + start["box"]["yhi"])
    in_slab = np.abs(start["positions"][:, 1] - mid) <= start["radii"].max()
    counts = [len(ax.collections[0].get_offsets()) for ax in drawn["fig"].axes[:len(paths)]]
    assert counts[0] == int(in_slab.sum()) < len(start["radii"])
    assert counts[-1] == len(final["radii"])
    assert "slab of" in drawn["fig"].axes[0].get_title()
