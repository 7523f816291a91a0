"""Particles thrown back up: the share of a deposition in flight above its final bed
after the column has landed.

A column released fast enough throws part of itself back up: its first layers rebound
(two 52 um spheres of set III part with e = 0.97, ``powderpack restitution``), the
rebounds meet the particles still falling, and the share sent up comes back at the speed
of its fall from the height it reached, not at the release speed U0.  The top of such a
bed is built at that lower speed, at a larger Ad than U0's (docs/results.md, "How the
powder arrives").  The share is read from the run's snapshots: at every snapshot taken
after the column top's landing time t_land (analysis.model.fall.fall_time_s), the fraction
of the particles whose centre lies more than one mean diameter above the highest point of
the final bed; the largest of these fractions is the run's rebound share.

NumPy only.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from analysis.model.fall import fall_time_s
from analysis.sample.packing import read_lammps_dump

__all__ = ["share_above", "rebound_share", "landing_time_s", "run_rebound_share"]


def share_above(z_centres_m, threshold_m: float) -> float:
    """Fraction of the particles whose centre height (m, shape (N,)) exceeds
    ``threshold_m``; NaN for no particle."""
    z = np.asarray(z_centres_m, float)
    return float(np.mean(z > threshold_m)) if z.size else math.nan


def rebound_share(frames, bed_top_m: float, mean_diameter_m: float, landed_s: float) -> float:
    """Largest :func:`share_above` (threshold: the final bed's top ``bed_top_m`` plus one
    mean diameter) over the ``frames``, a sequence of (time s, centre heights m, shape (N,)),
    taken at or after ``landed_s``; NaN when no frame is that late."""
    threshold = bed_top_m + mean_diameter_m
    shares = [share_above(z, threshold) for t, z in frames if t >= landed_s]
    return max(shares) if shares else math.nan


def landing_time_s(record: dict) -> float:
    """When the column top lands (s), from a run's result.json: its free fall from the
    fill height at the release speed (analysis.model.fall.fall_time_s; from rest when the
    record has no speed); a terminal-speed release falls at the drag-limited speed, whose
    clock the run records as ``fall_time_s``."""
    if record.get("release_terminal"):
        return float(record["fall_time_s"])
    u0 = float(record.get("release_velocity_m_s") or 0.0)
    return fall_time_s(float(record["fill_height_m"]), float(record["gravity_m_s2"]), u0)


def run_rebound_share(run_dir) -> float:
    """:func:`rebound_share` of a finished run: its folder's ``snapshots/*.dump`` (times:
    step x ``dt_s``) against ``z_top_all_m`` and ``mean_d_um`` of its ``result.json``;
    NaN when the folder holds no result or no snapshot."""
    run_dir = Path(run_dir)
    paths = sorted(run_dir.glob("snapshots/*.dump"))
    if not paths or not (run_dir / "result.json").is_file():
        return math.nan
    record = json.loads((run_dir / "result.json").read_text())
    dt_s = float(record["dt_s"])
    frames = []
    for p in paths:
        frame = read_lammps_dump(p)
        frames.append((frame["step"] * dt_s, frame["positions"][:, 2]))
    return rebound_share(frames, float(record["z_top_all_m"]), float(record["mean_d_um"]) * 1e-6,
                         landing_time_s(record))
