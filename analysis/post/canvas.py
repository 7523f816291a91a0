"""Writing a figure: a matplotlib Figure on the Agg canvas (no pyplot, no display), saved
as ``<stem>.png`` (200 dpi) and ``<stem>.pdf``; every figure module of the post layer uses
this one function."""
from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

DPI = 200


def save_figure(fig: Figure, path_stem) -> tuple[Path, Path]:
    """Write ``fig`` to ``<path_stem>.png`` and ``<path_stem>.pdf`` (folders made as
    needed); returns the two paths."""
    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    png = stem.with_name(stem.name + ".png")
    pdf = stem.with_name(stem.name + ".pdf")
    fig.savefig(png, dpi=DPI)
    fig.savefig(pdf)
    return png, pdf
