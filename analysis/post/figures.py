"""Figures of the study (after Figs. 1-3 of Parteli et al., Sci. Rep. 4:6227, 2014).

* :func:`figure_psd` (Fig. 1): reconstructed size distributions of samples a-i;
* :func:`figure_deposition` (Fig. 2): side views of one deposition run at three times;
* :func:`figure_phi` (Fig. 3): packing fraction versus mean particle size, experiment and
  model sets I-III, with the Eq. 12 fits.

Each function writes ``<path_stem>.png`` (200 dpi) and ``<path_stem>.pdf`` and returns
the two paths.  Rendering uses :class:`matplotlib.figure.Figure` with the Agg canvas
directly (no ``pyplot``), so importing this module changes no global matplotlib state
and needs no display.

Command line::

    python -m analysis.post.figures [--results RESULTS.csv] [--run-dir DIR] [--out figures/]
        [--previous RESULTS_CSV]

Units: SI inside (dumps are in metres); micrometres on every axis.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
from matplotlib.collections import EllipseCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator
from scipy import special

from analysis.errors import ParameterError
from analysis.post.canvas import save_figure
from analysis.post.fit import (PHI_INF_DEFAULT, SET_NAME, adhesion_rule, fit_sets,
                                read_results, seed_means, seed_sigma)

__all__ = ["figure_psd", "figure_deposition", "figure_phi", "phi_figure", "find_snapshots",
           "default_run_dir", "main", "sample_letters", "MODEL_STYLE", "FIGURE_STEMS"]

UM = 1e-6
UNRELAXED_COLOR = "#d62728"

MODEL_STYLE = {
    "none": {"label": "set I: viscoelastic + friction (none)", "color": "#1f77b4", "marker": "s"},
    "jkr": {"label": "set II: + JKR (jkr)", "color": "#ff7f0e", "marker": "^"},
    "jkr+vdw": {"label": "set III: + JKR + vdW (jkr+vdw)", "color": "#2ca02c", "marker": "D"},
}
"""Legend label, colour and marker of each model set."""

FIGURE_STEMS = {"psd": "fig1_psd", "deposition": "fig2_deposition", "phi": "fig3_phi",
                "convergence": "fig4_convergence"}
"""File stems written by :func:`main` into the output folder."""


# ---------------------------------------------------------------------------
# Fig. 1: size distributions
# ---------------------------------------------------------------------------
def _psd_grid(full):
    """Diameters (m) resolving a reconstructed q3: uniform in z of the S_B plus log-uniform."""
    z = np.linspace(-8.5, 8.5, 1701)
    d_z = np.asarray(full.quantile(special.ndtr(z)), dtype=float)
    d_log = np.geomspace(full.d_min_m, full.d_max_m, 800)
    d = np.unique(np.concatenate([d_z, d_log]))
    return d[(d > full.d_min_m) & (d < full.d_max_m)]


_QUANTILE_LINES = {"d1_3_um": ("#d62728", ":"), "d50_3_um": ("#9467bd", "--"),
                   "d99_3_um": ("#8c564b", "-.")}
_Q3_FLOOR = 1e-3   # lower end of the q3 axis of Fig. 1


def _reconstruction_note(psd, summ):
    """How the reconstruction meets the published numbers, as a panel's second line."""
    keys = ("d1", "d50", "d99", "mean_d")
    err = max(abs(summ[f"rel_err_{k}"]) for k in keys)
    if err < 1e-3:
        return rf"$d_{{1}}, d_{{50}}, d_{{99}}, \langle d\rangle$ met to {err:.0e}"
    worst = max(keys, key=lambda k: abs(summ[f"rel_err_{k}"]))
    sym = {"d1": "$d_{1}$", "d50": "$d_{50}$", "d99": "$d_{99}$",
           "mean_d": r"$\langle d\rangle$"}[worst]
    return f"reconstruction misses {sym} by {summ[f'rel_err_{worst}']:+.1%}"


def _psd_panel(ax, letter, row, psd, summ, d_range_um):
    """One panel of Fig. 1: d q3 of the untruncated fit, the truncated part shaded, the
    published quantiles as vertical lines."""
    full = psd.untruncated()
    d = _psd_grid(full)
    y = full.q3(d) * d
    d_um = d / UM
    floor = _Q3_FLOOR * 0.1
    cut_um = psd.d_cut_m / UM if psd.d_cut_m is not None else None
    ax.plot(d_um, np.maximum(y, floor), color="k", lw=1.2)
    if cut_um is not None:
        below = d_um <= cut_um
        ax.fill_between(d_um[below], floor, np.maximum(y[below], floor),
                        color="0.6", alpha=0.6, lw=0)
        ax.axvspan(d_range_um[0], cut_um, color="0.85", alpha=0.5, lw=0, zorder=0)
    for col, (c, ls) in _QUANTILE_LINES.items():
        ax.axvline(row[col], color=c, ls=ls, lw=1.1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(*d_range_um)
    ax.set_ylim(_Q3_FLOOR, 1e3)
    ax.text(0.04, 0.95, f"({letter})  " + r"$\langle d\rangle$" + f" = {row['mean_d_um']:.4g} µm",
            transform=ax.transAxes, va="top", ha="left", fontsize=9,
            bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.5})
    if cut_um is not None:
        ax.text(0.04, 0.82, f"cut at {cut_um:.3g} µm: {psd.lost_mass_fraction:.1%} of mass removed"
                f"\n{_reconstruction_note(psd, summ)}", transform=ax.transAxes, va="top",
                ha="left", fontsize=7.5, color="0.25",
                bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1.0})
    ax.grid(True, which="major", lw=0.3, alpha=0.5)


def _psd_legend(fig):
    handles = [Line2D([], [], color="k", lw=1.2, label=r"reconstruction (log-Johnson $S_B$), untruncated")]
    names = {"d1_3_um": r"published $d_{1}$", "d50_3_um": r"published $d_{50}$",
             "d99_3_um": r"published $d_{99}$"}
    handles += [Line2D([], [], color=c, ls=ls, lw=1.1, label=names[col])
                for col, (c, ls) in _QUANTILE_LINES.items()]
    handles.append(Patch(color="0.8", label="below the truncation size (not simulated)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=8.5,
               frameon=False)


def figure_psd(path_stem, samples=None, d_range_um=(0.5, 150.0)):
    """Fig. 1: reconstructed mass density of the sizes of samples a-i (3 x 3 panels).

    Each panel shows ``d q3(d) = dQ3/d(ln d)`` of the untruncated reconstruction
    (:func:`analysis.sample.psd.reconstruct`) on logarithmic axes, the part below the truncation
    size (the published ``d1``, where the simulated sizes start) shaded, and the
    published ``d1``, ``d50``, ``d99`` as vertical lines.  The area under the curve over
    an interval of ``ln d`` is the mass fraction in it.

    Parameters
    ----------
    path_stem : str or Path
        Output path without extension (``.png`` and ``.pdf`` are written).
    samples : DataFrame, optional
        Sample table as from :func:`analysis.sample.psd.load_samples`; default
        ``data/samples.csv``.
    d_range_um : (float, float)
        Common diameter axis, um.

    Returns
    -------
    (Path, Path)
        The PNG and PDF written.
    """
    from analysis.sample.psd import load_samples, psd_summary, reconstruct

    table = load_samples() if samples is None else samples
    letters = list(table.index)[:9]
    fig = Figure(figsize=(9.0, 7.6), layout="constrained")
    axes = fig.subplots(3, 3, sharex=True, sharey=True)
    for ax, s in zip(axes.flat, letters):
        psd = reconstruct(s, samples=table)
        _psd_panel(ax, s, table.loc[s], psd, psd_summary(psd), d_range_um)
    for ax in axes.flat[len(letters):]:
        ax.set_visible(False)
    for ax in axes[-1, :]:
        ax.set_xlabel("particle diameter $d$ (µm)")
    for ax in axes[:, 0]:
        ax.set_ylabel(r"$d\,q_3(d) = \mathrm{d}Q_3/\mathrm{d}\ln d$")
    _psd_legend(fig)
    fig.suptitle("Fig. 1  Reconstructed volume (mass) size distributions of samples a-i",
                 fontsize=11)
    return save_figure(fig, path_stem)


# ---------------------------------------------------------------------------
# Fig. 2: deposition snapshots
# ---------------------------------------------------------------------------
_SNAP_RE = re.compile(r"snap_(\d+)\.dump$")


def find_snapshots(run_dir) -> list[Path]:
    """Start, middle and final dump of a run folder (up to three paths, in time order).

    The start is ``snapshots/snap_000.dump`` (the lowest number), the middle the
    numbered snapshot in the middle of the numbered ones, the final ``final.dump``, or
    else ``snapshots/snap_final.dump``, or else the last numbered snapshot.  Returns an
    empty list if the folder has no dumps.
    """
    run_dir = Path(run_dir)
    snap_dir = run_dir / "snapshots"
    numbered = []
    if snap_dir.is_dir():
        for p in snap_dir.iterdir():
            m = _SNAP_RE.match(p.name)
            if m:
                numbered.append((int(m.group(1)), p))
    numbered = [p for _, p in sorted(numbered)]
    final = None
    for cand in (run_dir / "final.dump", snap_dir / "snap_final.dump"):
        if cand.is_file():
            final = cand
            break
    if final is None and len(numbered) >= 2:
        final = numbered.pop()
    out = []
    if numbered:
        out.append(numbered[0])
        if len(numbered) >= 2:
            out.append(numbered[len(numbered) // 2])
    if final is not None:
        out.append(final)
    return out


def _run_info(run_dir: Path) -> dict:
    f = run_dir / "result.json"
    if f.is_file():
        try:
            return json.loads(f.read_text())
        except (OSError, ValueError):
            return {}
    return {}


def _fmt_time_s(t):
    if t < 1e-3:
        return f"t = {t * 1e6:.3g} µs"
    if t < 1.0:
        return f"t = {t * 1e3:.3g} ms"
    return f"t = {t:.3g} s"


def figure_deposition(run_dir, path_stem, color_by="size"):
    """Fig. 2: side views (x-z projection) of a run at the start, during deposition and
    at the end.

    Every sphere is drawn as a circle of its true radius in data units, the spheres
    nearer the viewer (smaller y) on top.  The start panel shows a slab, the spheres
    within half the largest diameter of the middle plane y = Ly/2, so that the dilute
    column (Phi = 0.2) is not drawn dense by its projection; the others the whole depth.  If the run folder holds ``result.json`` with
    ``dt_s``, the panel titles give the simulated time ``step * dt``; otherwise
    "start", "during deposition", "final".

    Parameters
    ----------
    run_dir : str or Path
        Run folder with ``snapshots/snap_NNN.dump`` and ``final.dump``
        (LAMMPS text dumps ``id type radius x y z``, metres).
    path_stem : str or Path
        Output path without extension.
    color_by : {'size', 'z'}
        Colour by diameter (um) or by height z (um).

    Returns
    -------
    (Path, Path)

    Raises
    ------
    ParameterError
        If the folder holds fewer than two dumps, or ``color_by`` is unknown.
    """
    from analysis.sample.packing import read_lammps_dump

    if color_by not in ("size", "z"):
        raise ParameterError(f"color_by={color_by!r} must be 'size' or 'z'")
    run_dir = Path(run_dir)
    paths = find_snapshots(run_dir)
    if len(paths) < 2:
        raise ParameterError(f"{run_dir}: need at least two dumps (snapshots/snap_NNN.dump, "
                             f"final.dump), found {len(paths)}")
    frames = [read_lammps_dump(p) for p in paths]
    info = _run_info(run_dir)
    dt = info.get("dt_s")
    names = ["start", "during deposition", "final"] if len(frames) == 3 else ["start", "final"]
    colour = _frame_colours(frames, color_by)
    view = _side_view(frames)
    fig = Figure(figsize=view["figsize"], layout="constrained")
    axes = fig.subplots(1, len(frames), sharex=True, sharey=True, squeeze=False)[0]
    slab = _start_slab(frames[0])
    frames[0], colour["values"][0] = _in_slab(frames[0], slab), colour["values"][0][slab["keep"]]
    names[0] = f"{names[0]}, slab of {slab['width_um']:.3g} µm in y"
    for ax, frame, name, c in zip(axes, frames, names, colour["values"]):
        coll = _draw_side_view(ax, frame, c, colour, view)
        title = name
        if dt is not None and math.isfinite(float(dt)):
            title = f"{name}\n{_fmt_time_s(frame['step'] * float(dt))}"
        ax.set_title(title, fontsize=9.5)
    axes[0].set_ylabel("$z$ (µm)")
    cb = fig.colorbar(coll, ax=list(axes), shrink=0.8, pad=0.02)
    cb.set_label(colour["label"])
    n = info.get("n_particles", len(frames[-1]["radii"])) if info else len(frames[-1]["radii"])
    what = (f": sample {info.get('sample', '?')}, model {info.get('model', '?')}, {n} particles"
            if info else f": {n} particles")
    fig.suptitle(f"Fig. 2  Deposition, side view (x-z){what}", fontsize=10.5)
    return save_figure(fig, path_stem)


def _start_slab(frame):
    """The spheres of the start (a dilute column, which a projection through the whole
    depth would show as dense) whose centres lie within half the largest diameter of the
    box's middle plane y = Ly/2."""
    box = frame["box"]
    width = 2.0 * float(np.max(frame["radii"]))
    mid = 0.5 * (box["ylo"] + box["yhi"])
    keep = np.abs(frame["positions"][:, 1] - mid) <= 0.5 * width
    return {"keep": keep, "width_um": width / UM}


def _in_slab(frame, slab):
    keep = slab["keep"]
    return {**frame, "positions": frame["positions"][keep], "radii": frame["radii"][keep]}


def _frame_colours(frames, color_by):
    """Colour values per sphere of each frame (diameter or height, um), their label, map
    and common limits."""
    if color_by == "size":
        values = [2 * f["radii"] / UM for f in frames]
        label, cmap = "diameter $d$ (µm)", "viridis"
    else:
        values = [f["positions"][:, 2] / UM for f in frames]
        label, cmap = "height $z$ (µm)", "plasma"
    vmin = min(float(v.min()) for v in values)
    vmax = max(float(v.max()) for v in values)
    if vmax <= vmin:
        vmax = vmin + 1.0
    return {"values": values, "label": label, "cmap": cmap, "clim": (vmin, vmax)}


def _side_view(frames):
    """Axis limits (um) common to the panels and the figure size that fits them."""
    box = frames[0]["box"]
    xlo, xhi = box["xlo"], box["xhi"]
    zmax = max(float(np.max(f["positions"][:, 2] + f["radii"])) for f in frames)
    zmin = min(0.0, min(float(np.min(f["positions"][:, 2] - f["radii"])) for f in frames))
    pad = 0.02 * (xhi - xlo)
    width_um = (xhi - xlo + 2 * pad) / UM
    height_um = (zmax - zmin) / UM * 1.02
    aspect = height_um / width_um
    # panels as large as fits in ~ 7.5 in x 3.2 in each, figure sized to them
    panel_h = min(7.5, 3.2 * aspect)
    panel_w = max(0.8, panel_h / aspect)
    n_pan = len(frames)
    return {"xlim": ((xlo - pad) / UM, (xhi + pad) / UM),
            "zlim": (zmin / UM, zmin / UM + height_um), "panel_w": panel_w,
            "figsize": (n_pan * (panel_w + 0.3) + 2.2, max(panel_h, 2.0) + 1.3)}


def _draw_side_view(ax, frame, c, colour, view):
    """Every sphere of a frame as a circle of its radius in the x-z plane, the nearer
    (smaller y) on top; returns the collection (for the colour bar)."""
    pos = frame["positions"] / UM
    dia = 2 * frame["radii"] / UM
    order = np.argsort(-pos[:, 1])  # far (large y) first, near ones on top
    coll = EllipseCollection(dia[order], dia[order], np.zeros(dia.size), units="xy",
                             offsets=pos[order][:, [0, 2]], offset_transform=ax.transData,
                             cmap=colour["cmap"], edgecolors="k", linewidths=0.15)
    coll.set_array(c[order])
    coll.set_clim(*colour["clim"])
    ax.add_collection(coll)
    ax.axhline(0.0, color="k", lw=1.0)
    ax.set_xlim(*view["xlim"])
    ax.set_ylim(*view["zlim"])
    ax.set_aspect("equal")
    ax.set_xlabel("$x$ (µm)")
    ax.xaxis.set_major_locator(MaxNLocator(nbins=3 if view["panel_w"] < 1.8 else 5))
    return coll


# ---------------------------------------------------------------------------
# Fig. 3: packing fraction versus size
# ---------------------------------------------------------------------------
PREVIOUS_LABEL = "set III, compared table"
"""Start of the legend label of a second table's set III in Fig. 3 (``--previous``)."""

_FIT_LINESTYLE = {False: "-", True: "--"}   # Phi_inf fixed, free


def _fit_label(name, f):
    """The legend line of a drawn Eq. 12 fit; its parameters go to the table under the plot."""
    if f.free_phi_inf:
        return rf"Eq. 12, {name}: $\Phi_\infty$ = {f.phi_inf:.3f} (free)"
    return rf"Eq. 12, {name}: $\Phi_\infty$ = {f.phi_inf:g} (fixed)"


def _fit_row(name, f):
    """The cells of a drawn fit in the parameter table under Fig. 3."""
    how = "free" if f.free_phi_inf else "fixed"
    if f.step:
        return [f"{name}, Φ∞ {how}", f"{f.phi_const:.3f} ± {f.phi_const_err:.3f} (step)",
                "–", "→ ∞", f"{f.r:.3f}"]
    if not f.determined:
        return [f"{name}, Φ∞ {how}", "–", "–", "→ 0", f"{f.r:.3f}"]
    pi = f"{f.phi_inf:.3f} ± {f.phi_inf_err:.3f}" if f.free_phi_inf else f"{f.phi_inf:g}"
    return [f"{name}, Φ∞ {how}", pi, f"{f.C:.3g} ± {f.C_err:.2g}",
            f"{f.alpha:.3g} ± {f.alpha_err:.2g}", f"{f.r:.3f}"]


def _note(text):
    """A legend line of text only (an invisible handle)."""
    return Line2D([], [], ls="none", label=text)


def _set_name(data):
    return data if data == "experiment" else f"set {SET_NAME.get(data, data)}"


def _draw_cells(ax, cells):
    """Seed means of every model set (:func:`analysis.post.fit.seed_means`) with their
    standard errors, a ring at cells with a run that did not relax; returns the legend
    handles and notes."""
    handles, notes, pooled_shown = [], [], False
    for model, sel in cells.groupby("model", sort=False):
        st = MODEL_STYLE.get(model, {"label": model, "color": "0.4", "marker": "o"})
        d, phi = sel["mean_d_um"].to_numpy(float), sel["phi"].to_numpy(float)
        sem = np.where(sel["n_seeds"] >= 2, sel["phi_sem"].to_numpy(float), np.nan)
        handles.append(ax.errorbar(d, phi, yerr=sem, fmt=st["marker"], color=st["color"],
                                   ms=6.5, mec="k", mew=0.5, capsize=2.5, elinewidth=1.0,
                                   label=st["label"], zorder=4))
        sigma, absolute, _ = seed_sigma(sel)
        one = (sel["n_seeds"] == 1).to_numpy()
        if absolute and one.any():   # the fit's weight of a one-seed cell: the pooled SD
            ax.errorbar(d[one], phi[one], yerr=sigma[one], fmt="none", color=st["color"],
                        alpha=0.45, capsize=0, elinewidth=0.8, ls=":", zorder=3.8)
            pooled_shown = True
    bad = ~cells["relaxed"].to_numpy(bool)
    if bad.any():
        ax.scatter(cells["mean_d_um"].to_numpy(float)[bad], cells["phi"].to_numpy(float)[bad],
                   s=230, facecolors="none", edgecolors=UNRELAXED_COLOR, linewidths=1.4,
                   zorder=6)
        handles.append(Line2D([], [], ls="none", marker="o", ms=11, mfc="none",
                              mec=UNRELAXED_COLOR, mew=1.4,
                              label="ring: not relaxed (time limit reached)"))
    if (cells["n_seeds"] >= 2).any():
        notes.append(_note("error bar: standard error of the mean over the seeds"))
    if pooled_shown:
        notes.append(_note("one seed: faint bar, the set's pooled seed SD (its weight in the fit)"))
    elif (cells["n_seeds"] == 1).any():
        notes.append(_note("one seed: no error bar"))
    return handles, notes


def _draw_previous(ax, previous_results_csv):
    """A second table's set III seed means as faint open markers, if the table
    exists; returns the legend handles (none otherwise)."""
    if previous_results_csv is None or not Path(previous_results_csv).is_file():
        return []
    prev = seed_means(previous_results_csv)
    prev = prev[prev["model"] == "jkr+vdw"]
    if prev.empty:
        return []
    where = Path(previous_results_csv).parent.name
    rule = adhesion_rule(previous_results_csv)
    return [ax.scatter(prev["mean_d_um"].to_numpy(float), prev["phi"].to_numpy(float), s=55,
                       marker=MODEL_STYLE["jkr+vdw"]["marker"], facecolors="none",
                       edgecolors="0.45", linewidths=1.3, alpha=0.35, zorder=3.5,
                       label=f"{PREVIOUS_LABEL} ({where}/, adhesion scaling {rule})")]


def _draw_fits(ax, fits, grid):
    """Eq. 12 fits (:func:`analysis.post.fit.fit_sets`) as lines, Phi_inf fixed solid and
    free dashed; a free fit that is undetermined, a fixed one that runs to a step (the
    runs above Phi_inf), and any fit that failed, are left out and named in a note.
    Returns the legend handles and the rows of the parameter table."""
    handles, left_out, rows = [], [], []
    for (data, free), f in fits.items():
        name = _set_name(data)
        failed = isinstance(f, ParameterError)
        if failed or (free and not f.determined) or f.above_phi_inf:
            why = ("no fit" if failed else
                   rf"the runs lie above $\Phi_\infty$ = {f.phi_inf:g}" if f.above_phi_inf else
                   rf"not determined: a step, $\Phi_\infty$ = {f.phi_const:.3f}" if f.step else
                   "not determined")
            how = "free" if free else "fixed"
            left_out.append(rf"{name}, $\Phi_\infty$ {how} ({why})")
            continue
        color = "k" if data == "experiment" else MODEL_STYLE[data]["color"]
        (ln,) = ax.plot(grid, f(grid), color=color, ls=_FIT_LINESTYLE[free], lw=1.4,
                        zorder=3, label=_fit_label(name, f))
        handles.append(ln)
        rows.append(_fit_row(name, f))
    if left_out:
        handles.append(_note("Eq. 12 not drawn: " + ";\n    ".join(left_out)))
    return handles, rows


def _fit_table(ax, rows):
    """The parameters of the drawn Eq. 12 fits as a table (C in um^alpha)."""
    ax.axis("off")
    if not rows:
        return
    tab = ax.table(cellText=rows, colLabels=["Eq. 12 fit", "Φ∞", "C (µm^α)", "α", "r"],
                   loc="upper center", cellLoc="center", colLoc="center")
    tab.auto_set_font_size(False)
    tab.set_fontsize(7.6)
    tab.scale(1.0, 1.25)


def sample_letters(ax, table):
    """Each sample's letter beside its experimental point."""
    for s, row in table.iterrows():
        ax.annotate(str(s), (row["mean_d_um"], row["phi_exp"]), xytext=(-4, -11),
                    textcoords="offset points", fontsize=8, color="0.25", ha="right")


def _above_phi_inf_note(ax, cells, phi_inf):
    """Where set I lies above Phi_inf, which Eq. 12 with C > 0 cannot reach: a note."""
    if cells is None:
        return
    set1 = cells[cells["model"] == "none"]
    above = set1[set1["phi"] > phi_inf]
    if len(above):
        ax.text(0.012, phi_inf + 0.012, f"set I above Φ∞ on {', '.join(map(str, above['sample']))} "
                "(Eq. 12 with C > 0 stays below Φ∞)", transform=ax.get_yaxis_transform(),
                fontsize=7.5, color=MODEL_STYLE["none"]["color"], va="bottom")


def phi_figure(results_csv, samples=None, phi_inf=PHI_INF_DEFAULT,
               previous_results_csv=None) -> Figure:
    """Fig. 3 as a :class:`matplotlib.figure.Figure` (see :func:`figure_phi`)."""
    from analysis.sample.psd import load_samples

    table = load_samples() if samples is None else samples
    res = None if results_csv is None else read_results(results_csv)
    fig = Figure(figsize=(11.6, 8.0), layout="constrained")
    ax, ax_table = fig.subplots(2, 1, height_ratios=(4.6, 1.4))
    handles = [ax.scatter(table["mean_d_um"], table["phi_exp"], s=55, facecolors="none",
                          edgecolors="k", linewidths=1.4, zorder=5, label="experiment")]
    sample_letters(ax, table)
    d_all = list(table["mean_d_um"])
    phi_top = [float(table["phi_exp"].max())]
    notes, cells = [], None
    if res is not None:
        cells = seed_means(res)
        cell_handles, notes = _draw_cells(ax, cells)
        handles += cell_handles
        d_all += list(cells["mean_d_um"][np.isfinite(cells["mean_d_um"])])
        phi_top += list(cells["phi"] + np.nan_to_num(cells["phi_sem"]))
    handles += _draw_previous(ax, previous_results_csv) + notes
    d_hi = 1.1 * max(d_all)
    grid = np.linspace(max(0.5, 0.8 * min(d_all)), d_hi, 400)
    fit_handles, fit_rows = _draw_fits(ax, fit_sets(res, table, phi_inf), grid)
    handles += fit_handles
    ax.axhline(phi_inf, color="0.5", lw=0.8, ls=":", zorder=1)
    ax.text(0.985 * d_hi, phi_inf + 0.005, r"$\Phi_\infty$" + f" = {phi_inf:g}", ha="right",
            va="bottom", fontsize=8, color="0.35")
    _above_phi_inf_note(ax, cells, phi_inf)
    ax.set_xlim(0.0, d_hi)
    ax.set_ylim(0.0, max([0.7] + [float(v) + 0.05 for v in phi_top if np.isfinite(v)]))
    ax.set_xlabel(r"volume-weighted mean particle diameter $\langle d\rangle$ (µm)")
    ax.set_ylabel(r"packing fraction $\Phi$ (Eq. 11; models: mean over seeds)")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_title("Fig. 3  Packing fraction versus particle size (letters: samples a-i)",
                 fontsize=11)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0, fontsize=7.6, framealpha=0.9)
    _fit_table(ax_table, fit_rows)
    return fig


def figure_phi(results_csv, path_stem, samples=None, phi_inf=PHI_INF_DEFAULT,
               previous_results_csv=None):
    """Fig. 3: packing fraction Phi versus the mean particle size <d> (um).

    The experiment is drawn as open circles.  Each model set (set I ``none``, II ``jkr``,
    III ``jkr+vdw``) is drawn per sample as the mean of Eq. 11's Phi over its seeds
    (:func:`analysis.post.fit.seed_means`), with an error bar of the standard error of
    that mean, ``s / sqrt(n)`` (``ddof = 1``), where ``n >= 2``; a cell of one seed has
    a faint bar of the set's pooled seed SD, its weight in the fit
    (:func:`analysis.post.fit.seed_sigma`), or none when the set has no seeds, and the
    legend says which.  The Eq. 12 fits weight each sample by that pooled seed scatter.  A cell with a run that hit the time limit before
    relaxing (``relaxed == False``) gets a red ring.  Eq. 12,
    ``Phi = Phi_inf - C / <d>^alpha``, is fitted to the experiment and to each set
    (:func:`analysis.post.fit.fit_sets`) with ``Phi_inf`` fixed (solid lines) and free
    (dashed), the parameters in the legend; a free fit that is undetermined
    (``alpha -> 0``) and any fit that fails are not drawn and are named in the legend.
    With ``previous_results_csv``, if that file exists, its set III seed means are
    overlaid as faint open markers, labelled :data:`PREVIOUS_LABEL` with its folder and
    adhesion rule.

    Parameters
    ----------
    results_csv : str, Path, DataFrame or None
        Results table (``model, mean_d_um, phi_mean``, optionally ``sample``,
        ``phi_std``, ``relaxed``); None: experiment only.
    path_stem : str or Path
        Output path without extension.
    samples : DataFrame, optional
        Sample table (:func:`analysis.sample.psd.load_samples`); default ``data/samples.csv``.
    phi_inf : float
        The fixed ``Phi_inf`` of the fits (start value of the free ones), default 0.64.
    previous_results_csv : str or Path, optional
        A second results table (the compared table, e.g. the γ-kept quick table);
        nothing is drawn if None or absent.

    Returns
    -------
    (Path, Path)
    """
    return save_figure(phi_figure(results_csv, samples=samples, phi_inf=phi_inf,
                                  previous_results_csv=previous_results_csv), path_stem)


# ---------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------
def default_run_dir(results_csv, sample="i", model="jkr+vdw"):
    """Folder of the first run of ``sample`` with ``model`` in a results table:
    ``results_csv.parent / name`` (None if there is no such row or ``name`` column)."""
    try:
        df = read_results(results_csv)
    except ParameterError:
        return None
    if "name" not in df.columns or "sample" not in df.columns:
        return None
    sel = df[(df["sample"] == sample) & (df["model"] == model)]
    for name in sel["name"].astype(str):
        cand = Path(results_csv).parent / name
        if cand.is_dir():
            return cand
    return None


def main(argv=None) -> int:
    """``python -m analysis.post.figures``: write Figs. 1-3 into the output folder."""
    p = argparse.ArgumentParser(prog="python -m analysis.post.figures",
                                description="Figures 1-3 of the study (PNG and PDF).")
    p.add_argument("--results", default=None, help="results.csv of a batch (Figs. 2 and 3)")
    p.add_argument("--run-dir", default=None,
                   help="run folder with snapshots/ for Fig. 2 (default: the jkr+vdw run of "
                        "sample i named in the results table, next to it)")
    p.add_argument("--out", default="figures", help="output folder (default figures/)")
    p.add_argument("--convergence", default=None,
                   help="results.csv of studies/convergence.csv: Fig. 4 (Phi versus stiffness)")
    p.add_argument("--quick-scales", default="", metavar="SAMPLE=S,...",
                   help="quick preset's Y_used/Y for samples whose quick run is not in "
                        "--results yet (Fig. 4's dotted line), e.g. a=0.05")
    p.add_argument("--convergence-quick", default=None, metavar="RESULTS_CSV",
                   help="results.csv whose stiffness scales Fig. 4 marks as the quick "
                        "preset's (the table the convergence study checks; default --results)")
    p.add_argument("--previous", default=None, metavar="RESULTS_CSV",
                   help="a second results.csv (the compared table): its set III in Fig. 3 as faint "
                        "open markers (skipped if the file does not exist)")
    args = p.parse_args(argv)
    out = Path(args.out)
    prog = "analysis.post.figures"
    try:
        for path in figure_psd(out / FIGURE_STEMS["psd"]):
            print(f"wrote {path}")
        run_dir = Path(args.run_dir) if args.run_dir else (
            default_run_dir(args.results) if args.results else None)
        if run_dir is None or len(find_snapshots(run_dir)) < 2:
            where = f" in {run_dir}" if run_dir is not None else ""
            print(f"{prog}: Fig. 2 skipped: no run folder with snapshots found{where}",
                  file=sys.stderr)
        else:
            for path in figure_deposition(run_dir, out / FIGURE_STEMS["deposition"]):
                print(f"wrote {path}")
        for path in figure_phi(args.results, out / FIGURE_STEMS["phi"],
                               previous_results_csv=args.previous):
            print(f"wrote {path}")
        if args.convergence:
            from analysis.post.convergence import (figure_convergence, parse_quick_scales,
                                                   quick_scales_from)

            quick_table = args.convergence_quick or args.results
            quick = quick_scales_from(quick_table, parse_quick_scales(args.quick_scales))
            rule = None if quick_table is None else adhesion_rule(quick_table)
            label = ("quick preset" if quick_table is None else
                     f"quick preset of {Path(quick_table).parent.name}/ "
                     f"({'γ kept' if rule == 'none' else 'adhesion ' + rule})")
            for path in figure_convergence(args.convergence, out / FIGURE_STEMS["convergence"],
                                           quick, quick_label=label):
                print(f"wrote {path}")
    except ParameterError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
