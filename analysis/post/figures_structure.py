"""Figures of the packing structure (the ``structure.json`` of ``powderpack structure``).

* :func:`figure_structure_distributions` (Fig. 5): P(Z) and the distribution of the radical
  Voronoi local packing fraction in the Eq. 11 window, sets I-III, one row per sample;
* :func:`figure_coordination_phi` (Fig. 6): mean Z against Phi for every run, with the
  Z-Phi relations of the jamming literature;
* :func:`figure_beds_3d` (Fig. 2b): 3-D views of one bed per set, coloured by size,
  drawn by :func:`render_spheres` (a NumPy z-buffer of shaded spheres: offscreen, no
  display, no GPU).

The conventions are those of :mod:`analysis.post.figures`: :class:`matplotlib.figure.Figure`
on the Agg canvas, no ``pyplot``, ``<stem>.png`` (200 dpi) and ``<stem>.pdf``.

Command line::

    python -m analysis.post.figures_structure [--runs DIR ...] [--out figures/]

Units: SI inside; micrometres on the axes.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import Normalize
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.errors import ParameterError
from analysis.model.parameters import MODELS
from analysis.paths import REPO_ROOT
from analysis.post.canvas import save_figure
from analysis.post.figures import MODEL_STYLE
from analysis.sample.structure import PHI_BINS, STRUCTURE_FILE, read_structure

__all__ = ["STRUCTURE_STEMS", "RUN_ROOTS", "load_structures", "figure_structure_distributions",
           "figure_coordination_phi", "render_spheres", "figure_beds_3d", "song_phi_of_z", "main"]

UM = 1e-6

STRUCTURE_STEMS = {"structure": "fig5_structure", "coordination": "fig6_coordination",
                   "beds3d": "fig2b_beds3d"}
"""File stems written by :func:`main`."""

RUN_ROOTS = tuple(REPO_ROOT / "results" / name for name in
                  ("quick", "convergence", "psd_shape", "tangential_form", "checkpoint_fix"))
"""Folders whose run folders hold the committed runs."""

PHI_RCP = 0.634
"""Random close packing of frictionless spheres, Z = 6 (Song, Wang, Makse, Nature 453, 629, 2008)."""

PHI_ALP, Z_ALP = 1.0 / 8.0, 2.0
"""Adhesive loose packing point (Liu, Li, Baule, Makse, Soft Matter 11, 6492, 2015)."""


def song_phi_of_z(z):
    """Mean-field packing fraction of jammed monodisperse spheres, ``Phi = Z / (Z + 2 sqrt 3)``
    (Song, Wang, Makse 2008): 0.536 at Z = 4 (random loose, infinite friction) to 0.634 at
    Z = 6 (random close, frictionless)."""
    z = np.asarray(z, dtype=float)
    return z / (z + 2.0 * math.sqrt(3.0))


def load_structures(roots=RUN_ROOTS) -> list[dict]:
    """The ``structure.json`` of every run folder directly under the folders ``roots``
    (sorted by path), each with ``study`` (the root's name) added."""
    out = []
    for root in roots:
        root = Path(root)
        if not root.is_dir():
            continue
        for run in sorted(p for p in root.iterdir() if (p / STRUCTURE_FILE).is_file()):
            res = read_structure(run)
            res["study"] = root.name
            out.append(res)
    return out


def _pick(structures, sample, model, study="quick"):
    for s in structures:
        if s.get("sample") == sample and s.get("model") == model and s.get("study") == study \
                and s.get("preset") == "quick" and "psd_shape" not in s.get("run", ""):
            return s
    return None


def _style(model):
    return MODEL_STYLE.get(model, {"label": str(model), "color": "0.4", "marker": "o"})


# ---------------------------------------------------------------------------
# Fig. 5
# ---------------------------------------------------------------------------
def _default_samples(structures):
    """e and i, and the finest sample whose three sets are all there."""
    full = sorted({s["sample"] for s in structures
                   if all(_pick(structures, s["sample"], m) for m in MODELS)},
                  key=lambda k: _pick(structures, k, "none").get("mean_d_um") or 0.0)
    picked = [k for k in ("e", "i") if k in full]
    if full and full[0] not in picked:
        picked.insert(0, full[0])
    return picked


def figure_structure_distributions(structures, path_stem, samples=None):
    """Fig. 5: contacts per sphere P(Z) and the density of the radical Voronoi local Phi in
    the Eq. 11 window, sets I-III of the quick runs, one row per sample.

    Parameters
    ----------
    structures : list of dict
        From :func:`load_structures`.
    path_stem : str or Path
        Output path without extension.
    samples : sequence of str, optional
        Default: e, i and the finest sample with all three sets.

    Returns
    -------
    (Path, Path)
    """
    samples = list(samples) if samples else _default_samples(structures)
    if not samples:
        raise ParameterError("Fig. 5: no sample has structure.json for sets I-III (run "
                             "powderpack structure on the quick runs)")
    fig = Figure(figsize=(9.0, 2.7 * len(samples) + 0.9), layout="constrained")
    axes = fig.subplots(len(samples), 2, squeeze=False)
    centres = 0.5 * (PHI_BINS[1:] + PHI_BINS[:-1])
    for row, sample in zip(axes, samples):
        mean_d = None
        for k, model in enumerate(MODELS):
            s = _pick(structures, sample, model)
            if s is None:
                continue
            w, st = s["window"], _style(model)
            mean_d = s.get("mean_d_um")
            pz = np.asarray(w["coordination_histogram"])
            zs = np.arange(pz.size)
            row[0].bar(zs + (k - 1) * 0.27, pz, width=0.27, color=st["color"], edgecolor="k",
                       linewidth=0.3, label=f"{st['label']}: ⟨Z⟩ = {w['mean_coordination']:.2f}")
            row[1].step(centres, w["voronoi_phi_density"], where="mid", color=st["color"], lw=1.5,
                        label=f"mean {w['voronoi_phi_mean']:.3f}, width {w['voronoi_phi_std']:.3f}")
        title = f"sample {sample}" + (f", ⟨d⟩ = {mean_d:.3g} µm" if mean_d else "")
        row[0].set_title(title + ": contacts per sphere", fontsize=9.5)
        row[1].set_title(title + ": radical Voronoi local Φ", fontsize=9.5)
        row[0].set_xlim(-0.6, 12.6)
        row[0].set_ylabel("P(Z)")
        row[1].set_ylabel("probability density")
        row[1].set_xlim(0.0, 1.0)
        for ax in row:
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.legend(fontsize=7.2, loc="upper right", framealpha=0.9)
    axes[-1, 0].set_xlabel("contacts per sphere Z (overlap ξ > 0)")
    axes[-1, 1].set_xlabel(r"local packing fraction $\Phi_i = v_i / V_i$")
    fig.suptitle("Fig. 5  Contacts and local packing in the Eq. 11 window (quick preset)",
                 fontsize=11)
    return save_figure(fig, path_stem)


# ---------------------------------------------------------------------------
# Fig. 6
# ---------------------------------------------------------------------------
_STUDY_MARKER = {"quick": "o", "convergence": "s", "psd_shape": "^", "tangential_form": "v",
                 "checkpoint_fix": "P"}


def figure_coordination_phi(structures, path_stem):
    """Fig. 6: mean contacts per sphere in the Eq. 11 window against the run's Eq. 11 Phi,
    every run (colour: model set, marker: study), with the mean-field Z-Phi relation of
    jammed spheres (:func:`song_phi_of_z`) and the random-close and adhesive-loose packing
    points (Liu, Li, Baule, Makse 2015).

    Returns
    -------
    (Path, Path)
    """
    if not structures:
        raise ParameterError("Fig. 6: no structure.json found (run powderpack structure)")
    fig = Figure(figsize=(7.4, 5.8), layout="constrained")
    ax = fig.add_subplot()
    z_line = np.linspace(4.0, 6.0, 200)
    ax.plot(song_phi_of_z(z_line), z_line, color="k", lw=1.4,
            label=r"$\Phi = Z/(Z + 2\sqrt{3})$, jammed spheres, friction $\infty \to 0$ (Song et al. 2008)")
    ax.scatter([PHI_RCP], [6.0], marker="*", s=160, color="k", zorder=5,
               label="random close packing (Z = 6, Φ = 0.634)")
    ax.scatter([PHI_ALP], [Z_ALP], marker="*", s=160, facecolor="white", edgecolor="k", zorder=5,
               label="adhesive loose packing (Z = 2, Φ = 1/8; Liu et al. 2015)")
    seen_models, seen_studies = set(), set()
    for s in structures:
        phi, z = s.get("phi_eq11"), s["window"]["mean_coordination"]
        if phi is None or z is None:
            continue
        st = _style(s.get("model"))
        ax.scatter(phi, z, marker=_STUDY_MARKER.get(s["study"], "o"), s=38, color=st["color"],
                   edgecolor="k", linewidth=0.4, zorder=4)
        seen_models.add(s.get("model"))
        seen_studies.add(s["study"])
    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], ls="none", marker="o", color=_style(m)["color"], mec="k", mew=0.4,
                       label=_style(m)["label"]) for m in MODELS if m in seen_models]
    handles += [Line2D([], [], ls="none", marker=_STUDY_MARKER.get(k, "o"), color="0.7", mec="k",
                       mew=0.4, label=f"study: {k}") for k in _STUDY_MARKER if k in seen_studies]
    ax.set_xlim(0.0, 0.75)
    ax.set_ylim(0.0, 9.5)
    ax.set_xlabel(r"packing fraction $\Phi$ (Eq. 11)")
    ax.set_ylabel(r"mean contacts per sphere $\langle Z\rangle$ (Eq. 11 window)")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(handles=handles, loc="upper left", fontsize=7.2, framealpha=0.92)
    ax.set_title("Fig. 6  Coordination against packing fraction, every committed run", fontsize=11)
    return save_figure(fig, path_stem)


# ---------------------------------------------------------------------------
# 3-D rendering
# ---------------------------------------------------------------------------
def _view_basis(azimuth_deg, elevation_deg):
    """Orthonormal screen axes (right, up) and the viewing direction (into the screen)."""
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    towards_eye = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    right = np.array([-math.sin(az), math.cos(az), 0.0])
    up = np.cross(towards_eye, right)
    return right, up, -towards_eye


def render_spheres(positions_m, radii_m, colors_rgb, azimuth_deg=-60.0, elevation_deg=20.0,
                   width_px=420, light=(-0.4, 0.6, -0.7)):
    """Orthographic image of shaded spheres by a z-buffer (painter-free, exact occlusion).

    Each sphere covers the pixels within its projected radius; its surface depth there is
    ``w - sqrt(R^2 - rho^2)`` (w: depth of the centre, rho: distance from it on the
    screen), the nearest surface wins, and the colour is scaled by
    ``0.3 + 0.7 max(0, n . l)`` with the surface normal n and the light direction l
    (screen axes right, up, into the screen).

    Parameters
    ----------
    positions_m : (N, 3) array, centres (m).
    radii_m : (N,) array (m).
    colors_rgb : (N, 3) array in [0, 1].
    azimuth_deg, elevation_deg : view direction from the bed to the eye.
    width_px : image width in pixels (height follows the projected extent).

    Returns
    -------
    (image, extent_m) : (H, W, 4) float RGBA with a transparent background, and the
        screen extent (left, right, bottom, top) in metres.
    """
    pos = np.asarray(positions_m, float)
    rad = np.asarray(radii_m, float)
    col = np.asarray(colors_rgb, float)[:, :3]
    right, up, into = _view_basis(azimuth_deg, elevation_deg)
    u, v, w = pos @ right, pos @ up, pos @ into
    lo_u, hi_u = float((u - rad).min()), float((u + rad).max())
    lo_v, hi_v = float((v - rad).min()), float((v + rad).max())
    px = (hi_u - lo_u) / width_px
    height_px = int(math.ceil((hi_v - lo_v) / px))
    depth = np.full((height_px, width_px), np.inf)
    image = np.zeros((height_px, width_px, 4))
    lvec = np.asarray(light, float) / np.linalg.norm(light)
    for k in np.argsort(w):
        c0, c1 = int((u[k] - rad[k] - lo_u) / px), int(math.ceil((u[k] + rad[k] - lo_u) / px))
        r0, r1 = int((hi_v - v[k] - rad[k]) / px), int(math.ceil((hi_v - v[k] + rad[k]) / px))
        c0, r0, c1, r1 = max(c0, 0), max(r0, 0), min(c1, width_px), min(r1, height_px)
        du = (lo_u + (np.arange(c0, c1) + 0.5) * px - u[k])[None, :] / rad[k]
        dv = (hi_v - (np.arange(r0, r1) + 0.5) * px - v[k])[:, None] / rad[k]
        rho2 = du * du + dv * dv
        inside = rho2 < 1.0
        dz = np.sqrt(np.where(inside, 1.0 - rho2, 0.0))
        surf = w[k] - rad[k] * dz
        patch = depth[r0:r1, c0:c1]
        front = inside & (surf < patch)
        if not front.any():
            continue
        shade = 0.3 + 0.7 * np.clip(du * lvec[0] + dv * lvec[1] - dz * lvec[2], 0.0, None)
        patch[front] = surf[front]
        image[r0:r1, c0:c1, :3][front] = np.clip(col[k] * shade[front][:, None], 0.0, 1.0)
        image[r0:r1, c0:c1, 3][front] = 1.0
    return image, (lo_u, hi_u, lo_v, hi_v)


def figure_beds_3d(run_dirs, path_stem, azimuth_deg=-60.0, elevation_deg=20.0):
    """Fig. 2b: 3-D views of the final beds of the given run folders (one per set), coloured
    by diameter on one scale, airborne spheres left out, with the run's Phi and mean Z.

    Parameters
    ----------
    run_dirs : sequence of str or Path
        Run folders with ``final.dump`` (and ``result.json``, ``structure.json``).
    path_stem : str or Path
        Output path without extension.

    Returns
    -------
    (Path, Path)
    """
    from analysis.sample.packing import airborne_mask, read_lammps_dump

    run_dirs = [Path(d) for d in run_dirs]
    if not run_dirs:
        raise ParameterError("Fig. 2b: no run folders given")
    beds = []
    for d in run_dirs:
        frame = read_lammps_dump(d / "final.dump")
        box = frame["box"]
        pos = frame["positions"] - np.array([box["xlo"], box["ylo"], 0.0])
        pos[:, :2] = np.mod(pos[:, :2], [box["lx"], box["ly"]])
        keep = ~airborne_mask(pos, frame["radii"], box["lx"], box["ly"])
        beds.append((d, pos[keep], frame["radii"][keep], read_structure(d) or {}))
    dia = np.concatenate([2 * b[2] for b in beds]) / UM
    norm = Normalize(vmin=float(dia.min()), vmax=float(dia.max()))
    cmap = colormaps["viridis"]
    fig = Figure(figsize=(3.1 * len(beds) + 1.2, 5.6), layout="constrained")
    axes = fig.subplots(1, len(beds), squeeze=False)[0]
    images = [render_spheres(pos, rad, cmap(norm(2 * rad / UM)), azimuth_deg, elevation_deg)
              for _, pos, rad, _ in beds]
    span_u = max(e[1] - e[0] for _, e in images) / UM
    span_v = max(e[3] - e[2] for _, e in images) / UM
    for ax, (d, pos, rad, st), (img, ext) in zip(axes, beds, images):
        ax.imshow(img, extent=[e / UM for e in ext], interpolation="antialiased")
        ax.set_axis_off()
        model = st.get("model", "?")
        phi, z = st.get("phi_eq11"), (st.get("window") or {}).get("mean_coordination")
        label = _style(model)["label"].split(":")[0]
        extra = "" if phi is None or z is None else f"\nΦ = {phi:.3f}, ⟨Z⟩ = {z:.2f}"
        ax.set_title(f"{label} ({model}), sample {st.get('sample', '?')}{extra}", fontsize=9)
        # 100 um scale bar under the bed
        x0, y0 = ext[0] / UM, ext[2] / UM
        ax.plot([x0, x0 + 100.0], [y0 - 0.015 * span_v] * 2, color="k", lw=2.0)
        ax.text(x0 + 50.0, y0 - 0.025 * span_v, "100 µm", ha="center", va="top", fontsize=8)
        ax.set_xlim(x0, x0 + span_u)
        ax.set_ylim(y0 - 0.06 * span_v, y0 + span_v)
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=list(axes), shrink=0.7, pad=0.02)
    cb.set_label("diameter $d$ (µm)")
    fig.suptitle(f"Fig. 2b  Final beds in 3-D (view {azimuth_deg:g}° azimuth, "
                 f"{elevation_deg:g}° elevation, orthographic)", fontsize=10.5)
    return save_figure(fig, path_stem)


# ---------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------
def main(argv=None) -> int:
    """``python -m analysis.post.figures_structure``: write Figs. 5, 6 and 2b."""
    p = argparse.ArgumentParser(prog="python -m analysis.post.figures_structure",
                                description="Figures of the packing structure (PNG and PDF).")
    p.add_argument("--runs", nargs="+", default=[str(r) for r in RUN_ROOTS], metavar="DIR",
                   help="folders holding run folders with structure.json (default: the "
                        "committed studies)")
    p.add_argument("--out", default="figures", help="output folder (default figures/)")
    p.add_argument("--sample-3d", default="i", help="sample of the 3-D views (default i)")
    args = p.parse_args(argv)
    out = Path(args.out)
    prog = "analysis.post.figures_structure"
    try:
        structures = load_structures(args.runs)
        for path in figure_structure_distributions(structures, out / STRUCTURE_STEMS["structure"]):
            print(f"wrote {path}")
        for path in figure_coordination_phi(structures, out / STRUCTURE_STEMS["coordination"]):
            print(f"wrote {path}")
        picked = [_pick(structures, args.sample_3d, m) for m in MODELS]
        dirs = [Path(s["run"]) for s in picked if s is not None]
        if dirs:
            for path in figure_beds_3d(dirs, out / STRUCTURE_STEMS["beds3d"]):
                print(f"wrote {path}")
        else:
            print(f"{prog}: Fig. 2b skipped: no quick run of sample {args.sample_3d} has "
                  "structure.json", file=sys.stderr)
    except ParameterError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
