"""Report section: the packing structure of each run (its structure.json of
``powderpack structure``): contacts, radical Voronoi local Phi, tree-like share."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from analysis.post.report.document import heading, image, paragraph, table
from analysis.post.report.gallery import png_link
from analysis.post.report.text import fmt, model_label, row_cell


STRUCTURE_CAPTIONS = {
    "beds3d": "Fig. 2b. The final beds of sample i, sets I-III, in 3-D, coloured by diameter "
              "(orthographic z-buffer rendering).",
    "structure": "Fig. 5. Contacts per sphere P(Z) and the radical Voronoi local packing "
                 "fraction in the Eq. 11 window, sets I-III.",
    "coordination": "Fig. 6. Mean contacts per sphere against Φ for every committed run, with "
                    "the Z-Φ relation of jammed spheres and the random-close and adhesive-loose "
                    "packing points.",
}


def _structure_rows(res, results):
    """(row dict, structure dict) per run of the results table that has a structure.json."""
    if res is None or isinstance(results, pd.DataFrame) or results is None or "name" not in res.columns:
        return []
    from analysis.sample.structure import read_structure

    out = []
    for _, r in res.iterrows():
        st = read_structure(Path(results).parent / str(r["name"]))
        if st is not None:
            out.append((r, st))
    return out


def _structure_table(pairs):
    rows = []
    for r, st in pairs:
        w = st["window"]
        c = w["size_classes"]
        rows.append({"sample": r.get("sample", "–"), "set": model_label(r.get("model")),
                     "seed": row_cell(r, "seed", "d", 1.0),
                     "Φ (Eq. 11)": fmt(r.get("phi_mean"), ".3f"),
                     "⟨Z⟩": fmt(w["mean_coordination"], ".2f"),
                     "⟨Z⟩ w/o rattlers": fmt(w["mean_coordination_no_rattlers"], ".2f"),
                     "rattlers": fmt(w["rattler_fraction"], ".3f"),
                     "local Φ mean": fmt(w["voronoi_phi_mean"], ".3f"),
                     "local Φ width": fmt(w["voronoi_phi_std"], ".3f"),
                     "local Φ fines / coarse": f"{fmt(c['fines']['voronoi_phi_mean'], '.3f')} / "
                                               f"{fmt(c['coarse']['voronoi_phi_mean'], '.3f')}",
                     "⟨Z⟩ fines / coarse": f"{fmt(c['fines']['mean_coordination'], '.2f')} / "
                                           f"{fmt(c['coarse']['mean_coordination'], '.2f')}",
                     "tree-like": fmt(st["whole_bed"]["tree_like_fraction"], ".3f")})
    return pd.DataFrame(rows)


def _structure_reading(pairs):
    """What sets I and III of the same samples say, as text (means over the samples)."""
    by = {}
    for r, st in pairs:
        by.setdefault(r.get("sample"), {})[r.get("model")] = (r, st)
    both = [v for v in by.values() if "none" in v and "jkr+vdw" in v]
    if not both:
        return []

    def mean(model, get):
        return float(np.mean([get(*v[model]) for v in both]))

    phi = lambda r, st: float(r["phi_mean"])
    z = lambda r, st: st["window"]["mean_coordination"]
    width = lambda r, st: st["window"]["voronoi_phi_std"]
    fines = lambda r, st: st["window"]["size_classes"]["fines"]["voronoi_phi_mean"]
    coarse = lambda r, st: st["window"]["size_classes"]["coarse"]["voronoi_phi_mean"]
    tree = lambda r, st: st["whole_bed"]["tree_like_fraction"]
    n = len(both)
    return [paragraph(
               f"Over the {n} sample(s) run with both sets, adhesion (set III against set I) lowers Φ "
               f"from {mean('none', phi):.3f} to {mean('jkr+vdw', phi):.3f} but the mean contacts per "
               f"sphere only from {mean('none', z):.2f} to {mean('jkr+vdw', z):.2f}: an adhesive "
               f"packing is not looser for want of contacts. Its cells are: the radical Voronoi local Φ "
               f"of the fines (below d50,3) falls from {mean('none', fines):.3f} to "
               f"{mean('jkr+vdw', fines):.3f}, that of the coarse spheres only from "
               f"{mean('none', coarse):.3f} to {mean('jkr+vdw', coarse):.3f}, and the distribution "
               f"widens (width {mean('none', width):.3f} → {mean('jkr+vdw', width):.3f}). This is what "
               f"fines that stay where they first touch, instead of rolling on into the pores between "
               f"coarse spheres, would leave behind: large pores beside each fine at about the same "
               f"number of contacts. The network is not tree-like: the share of spheres on loop-free dangling "
               f"branches is {mean('none', tree):.3f} (set I) and {mean('jkr+vdw', tree):.3f} (set III), "
               f"and every adhesive bed sits far below the Z-Φ relation of jammed frictional spheres "
               f"(Fig. 6), on the side of the adhesive loose point Z = 2, Φ = 1/8 (Liu, Li, Baule, "
               f"Makse, Soft Matter 2015).")]


def structure_section(res, results, figures_dir, report_dir):
    pairs = _structure_rows(res, results)
    if not pairs:
        return []
    from analysis.post.figures_structure import STRUCTURE_STEMS

    blocks = [heading(2, "Packing structure"),
              paragraph("From the `structure.json` of each run (`powderpack structure`, "
                        "`analysis/sample/structure.py`), in the Eq. 11 window: ⟨Z⟩ contacts per sphere "
                        "(overlap ξ > 0); rattlers: Z ≤ 1; local Φ: sphere volume over its cell of "
                        "the radical Voronoi tessellation (periodic in x, y, bounded by the floor and "
                        "the top of the bed), mean and width (standard deviation over the spheres); "
                        "fines / coarse: below / above the mass median d50,3; tree-like: share of the "
                        "whole bed on loop-free branches of the contact network (outside its 2-core)."),
              table(_structure_table(pairs))]
    blocks += _structure_reading(pairs)
    for key, stem in STRUCTURE_STEMS.items():
        _, rel = png_link(figures_dir, stem, report_dir)
        if rel is not None:
            blocks.append(image(rel, STRUCTURE_CAPTIONS[key]))
    return blocks
