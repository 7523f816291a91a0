"""The arrival the experiment needs: a table's Phi(Ad) read backwards at the measured Phi.

The released runs of a table give Phi against the adhesion number Ad = w / (2 rho_p U^2 R)
(:mod:`analysis.post.pouring`). Where the cells of all its samples and release speeds fall
on one descending curve, the curve read at a sample's measured Phi gives the Ad, and so the
impact speed U = sqrt(w / (2 rho_p R Ad)), at which the model would pack that sample as
the experiment did. This is a diagnostic of the release rules, not a rule: it says how fast
each sample would have to arrive, to set beside the speeds the experiment's conditions
give (free fall from the funnel's outlet, a single particle's terminal speed in air).

* :func:`descending_curve`: the curve, log10 Ad ascending, Phi the non-increasing least-
  squares fit to the cells released without air drag (``scipy.optimize.isotonic_regression``,
  weighted by the seeds): Ad counts the arrival's energy against the adhesion, not the
  air's dissipation in the bed, and a bed with drag leaves the curve (sample g at its
  terminal speed, Ad 400, packs at 0.25 where the drag-free beds of Ad 60-1600 pack at
  0.445-0.475);
* :func:`needed_arrival`: per sample of the table with a measured Phi: the Ad and U
  needed (NaN where the measured Phi lies outside the curve), beside the speeds of the
  rules: from rest (the table's own cell), terminal (Schiller-Naumann, <d>) and free fall
  from the outlet.

Sizes in um at the edge, SI inside.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import optimize

from analysis.model import drag
from analysis.model.adhesion_number import work_of_adhesion_j_m2
from analysis.model.fall import arrival_speed_m_s
from analysis.model.material import load_material

__all__ = ["OUTLET_HEIGHT_M", "descending_curve", "needed_ad", "needed_arrival"]

OUTLET_HEIGHT_M = 0.12
"""Height of the funnel's outlet above the cylinder's floor in the experiment (docs/study.md)."""


def descending_curve(cells, model: str = "jkr+vdw") -> tuple[np.ndarray, np.ndarray]:
    """(log10 Ad ascending, Phi non-increasing) of the cells of ``model`` with a finite
    Ad > 0 and no air drag (rows of :func:`analysis.post.pouring.summary`; a table without
    ``air_drag_on`` has none): the isotonic least-squares fit of Phi to log Ad, each cell
    weighted by its seed count."""
    drag_on = (cells["air_drag_on"].fillna(0).astype(bool) if "air_drag_on" in cells
               else pd.Series(False, index=cells.index))
    sel = cells[(cells["model"] == model) & np.isfinite(cells["ad"]) & (cells["ad"] > 0) & ~drag_on]
    sel = sel.sort_values("ad")
    fit = optimize.isotonic_regression(sel["phi"].to_numpy(float),
                                       weights=sel["n_seeds"].to_numpy(float), increasing=False)
    return np.log10(sel["ad"].to_numpy(float)), np.asarray(fit.x, dtype=float)


def needed_ad(phi, log_ad: np.ndarray, phi_curve: np.ndarray) -> float:
    """The Ad at which the curve (log10 Ad, non-increasing Phi) passes ``phi``, linear in
    log Ad between its points (the first Ad of a flat stretch at that Phi); NaN outside
    the curve's range of Phi."""
    if not (phi_curve.min() <= phi <= phi_curve.max()):
        return math.nan
    k = int(np.argmax(phi_curve <= phi))    # the first point at or below phi
    if k == 0 or phi_curve[k] == phi:
        return float(10.0 ** log_ad[k])
    frac = (phi_curve[k - 1] - phi) / (phi_curve[k - 1] - phi_curve[k])
    return float(10.0 ** (log_ad[k - 1] + frac * (log_ad[k] - log_ad[k - 1])))


def needed_arrival(cells, samples, model: str = "jkr+vdw", air=None, material=None) -> pd.DataFrame:
    """One row per sample of ``cells`` (of ``model``) with a measured Phi: ``mean_d_um``,
    ``phi_exp``, ``ad_needed`` and ``u_needed_m_s`` (from :func:`descending_curve`; NaN
    where ``phi_exp`` lies outside it), ``u_rest_m_s`` (the impact speed of the cell
    released from rest; NaN without one), ``u_terminal_m_s`` (a sphere of <d> in still air,
    Schiller-Naumann, :func:`analysis.model.drag.terminal_speed`) and ``u_free_fall_m_s``
    (sqrt(2 g h), h the outlet's height :data:`OUTLET_HEIGHT_M`); w, rho_p and g of the
    unscaled ``material`` the cells' Ad takes (default data/glass.csv), the air of
    data/air.csv by default."""
    air = drag.load_air() if air is None else air
    mat = load_material() if material is None else material
    own = cells[cells["model"] == model]
    log_ad, phi_curve = descending_curve(own, model)
    w_over_2rho = work_of_adhesion_j_m2(mat, model) / (2.0 * mat.density_kg_m3)
    rows = []
    for letter in dict.fromkeys(own["sample"].astype(str)):
        if letter not in samples.index.astype(str):
            continue
        phi_exp = float(samples.loc[letter, "phi_exp"])
        d_m = float(samples.loc[letter, "mean_d_um"]) * 1e-6
        ad = needed_ad(phi_exp, log_ad, phi_curve)
        rest = own[(own["sample"].astype(str) == letter) & (own["u0_m_s"] == 0)]
        rows.append({"sample": letter, "mean_d_um": d_m * 1e6, "phi_exp": phi_exp,
                     "ad_needed": ad, "u_needed_m_s": math.sqrt(w_over_2rho / (0.5 * d_m * ad)),
                     "u_rest_m_s": float(rest["impact_speed_m_s"].mean()) if len(rest) else math.nan,
                     "u_terminal_m_s": drag.terminal_speed(d_m, mat.density_kg_m3, mat.gravity_m_s2,
                                                           air, "schiller-naumann"),
                     "u_free_fall_m_s": arrival_speed_m_s(0.0, OUTLET_HEIGHT_M, mat.gravity_m_s2)})
    return pd.DataFrame(rows).sort_values("mean_d_um").reset_index(drop=True)
