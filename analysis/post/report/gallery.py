"""Report section: the figures of analysis.post.figures, by paths relative to the report."""
from __future__ import annotations

import os
from pathlib import Path

from analysis.post.figures import FIGURE_STEMS
from analysis.post.report.document import heading, image, paragraph


FIGURE_CAPTIONS = {
    "psd": "Fig. 1. Reconstructed volume (mass) size distributions of samples a-i with the "
           "published d1, d50, d99 and the truncation size.",
    "deposition": "Fig. 2. Side view of one deposition at the start (a slab one largest "
                  "diameter thick), during the fall and at the end.",
    "phi": "Fig. 3. Packing fraction versus the volume-weighted mean size, experiment (letters: "
           "the samples) and model sets I-III (mean over seeds; error bar: standard error over "
           "the seeds; faint bar at a sample of one seed: the set's pooled seed SD), with the "
           "Eq. 12 fits weighted by that seed scatter, Φ∞ fixed (solid) and free (dashed), "
           "their parameters in the table under the plot.",
    "convergence": "Fig. 4. Packing fraction of jkr+vdw depositions versus the stiffness used "
                   "(studies/convergence.csv, γ and A_H kept); error bars: standard error of "
                   "the 4 sub-boxes.",
}


def png_link(figures_dir, stem, report_dir):
    """The PNG of figure ``stem`` in ``figures_dir`` and its path relative to ``report_dir``
    (None if the file is absent)."""
    png = Path(figures_dir) / f"{stem}.png"
    if not png.is_file():
        return png, None
    return png, Path(os.path.relpath(png.resolve(), Path(report_dir).resolve())).as_posix()


def figure_section(figures_dir, report_dir):
    blocks = [heading(2, "Figures")]
    found = False
    for key, stem in FIGURE_STEMS.items():
        png, rel = png_link(figures_dir, stem, report_dir)
        if rel is not None:
            blocks.append(image(rel, FIGURE_CAPTIONS[key]))
            found = True
        else:
            blocks.append(paragraph(f"{FIGURE_CAPTIONS[key].split('.')[0]}. {key}: not found "
                                    f"({png}); make it with `python -m analysis.post.figures`."))
    if not found:
        blocks[1:] = [paragraph(f"No figures found in {figures_dir}: make them with "
                                "`python -m analysis.post.figures --results RESULTS.csv --out "
                                f"{figures_dir}`.")]
    return blocks

