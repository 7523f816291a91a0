"""The arrival the experiment needs (analysis.post.arrival) on cells with known answers:
Phi exactly linear in log10 Ad, one material, so the Ad at a measured Phi and the impact
speed it takes follow in closed form."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.model import drag
from analysis.model.material import load_material
from analysis.post import arrival
from analysis.sample.psd import load_samples

SAMPLES = load_samples()
# w of set III for the glass of docs/study.md: 2 gamma + A_H / (12 pi D_min^2) (gamma 0.05
# J/m^2, A_H 1e-19 J, D_min 1.65e-10 m), over 2 rho_p (2500 kg/m^3), in m^3/s^2
W_OVER_2RHO = (2 * 0.05 + 1e-19 / (12 * math.pi * 1.65e-10 ** 2)) / (2 * 2500.0)


def _phi(ad):
    """Phi = 0.7 - 0.1 log10 Ad: 0.60 at Ad 10, 0.40 at Ad 1000."""
    return 0.7 - 0.1 * np.log10(ad)


def _cells():
    """Samples d, e, i, each released from rest and at 1 m/s, Ad = w / (2 rho_p U^2 R)."""
    rows = []
    for s in "dei":
        d_um = float(SAMPLES.loc[s, "mean_d_um"])
        for u0, u in ((0.0, 0.1), (1.0, 1.0)):
            ad = W_OVER_2RHO / (u ** 2 * d_um * 0.5e-6)
            rows.append({"model": "jkr+vdw", "sample": s, "mean_d_um": d_um, "rule": f"U0 = {u0:g} m/s",
                         "u0_m_s": u0, "impact_speed_m_s": u, "ad": ad, "phi": float(_phi(ad)),
                         "n_seeds": 2})
    return pd.DataFrame(rows)


def test_the_curve_is_read_backwards_at_the_measured_phi():
    """Phi exactly on the line: Ad needed = 10^((0.7 - Phi_exp) / 0.1) wherever that Ad
    lies between two cells (linear in log Ad is exact on the line), and U follows from
    Ad = w / (2 rho_p U^2 R); beside it the rules' speeds: from rest the cell's 0.1 m/s,
    terminal the Schiller-Naumann speed of <d>, free fall sqrt(2 g 0.12 m)."""
    need = arrival.needed_arrival(_cells(), SAMPLES).set_index("sample")
    log_ad, _ = arrival.descending_curve(_cells())
    mat = load_material()
    for s in "dei":
        ad = 10 ** ((0.7 - float(SAMPLES.loc[s, "phi_exp"])) / 0.1)
        r = 0.5e-6 * float(SAMPLES.loc[s, "mean_d_um"])
        if not (10 ** log_ad.min() <= ad <= 10 ** log_ad.max()):
            assert math.isnan(need.loc[s, "ad_needed"])
            continue
        assert need.loc[s, "ad_needed"] == pytest.approx(ad, rel=1e-9)
        assert need.loc[s, "u_needed_m_s"] == pytest.approx(math.sqrt(W_OVER_2RHO / (r * ad)), rel=1e-9)
    assert np.isfinite(need.loc[["e", "i"], "ad_needed"]).all()    # Ad 200 and 40
    assert math.isnan(need.loc["d", "ad_needed"])    # Ad 1000: beyond the cells' 573
    assert need.loc["e", "u_rest_m_s"] == pytest.approx(0.1)
    d_i = float(SAMPLES.loc["i", "mean_d_um"]) * 1e-6
    assert need.loc["i", "u_terminal_m_s"] == pytest.approx(
        drag.terminal_speed(d_i, mat.density_kg_m3, mat.gravity_m_s2, drag.load_air(), "schiller-naumann"))
    assert need.loc["d", "u_free_fall_m_s"] == pytest.approx(math.sqrt(2 * 9.81 * 0.12), rel=1e-9)


def test_a_non_monotone_curve_is_made_non_increasing_and_outside_it_is_nan():
    """Two cells of one seed each that rise with Ad (0.50 then 0.54) pool to their mean,
    0.52 (the isotonic least-squares fit); a Phi above the curve's first point or below
    its last has no Ad."""
    cells = pd.DataFrame({"model": "jkr+vdw", "ad": [1.0, 10.0, 100.0, 1000.0],
                          "phi": [0.60, 0.50, 0.54, 0.30], "n_seeds": [1, 1, 1, 1]})
    log_ad, phi = arrival.descending_curve(cells)
    np.testing.assert_allclose(phi, [0.60, 0.52, 0.52, 0.30])
    assert arrival.needed_ad(0.52, log_ad, phi) == pytest.approx(10.0)     # the first of the flat stretch
    assert arrival.needed_ad(0.56, log_ad, phi) == pytest.approx(10 ** 0.5)
    assert math.isnan(arrival.needed_ad(0.61, log_ad, phi))
    assert math.isnan(arrival.needed_ad(0.29, log_ad, phi))


def test_a_cell_with_air_drag_stays_off_the_curve():
    """A bed released with air drag far below the drag-free line (0.25 at Ad 400, where
    the line gives 0.44) leaves the curve and the Ad read at e's measured Phi unchanged;
    counted, the isotonic fit would pool it with its neighbours and move that Ad."""
    cells = _cells().assign(air_drag_on=0.0)
    drag_cell = cells.iloc[[0]].assign(ad=400.0, phi=0.25, rule="terminal speed", air_drag_on=1.0)
    with_drag = pd.concat([cells, drag_cell], ignore_index=True)
    for a, b in zip(arrival.descending_curve(cells), arrival.descending_curve(with_drag)):
        np.testing.assert_array_equal(a, b)
    need = arrival.needed_arrival(with_drag, SAMPLES).set_index("sample")
    assert need.loc["e", "ad_needed"] == pytest.approx(
        10 ** ((0.7 - float(SAMPLES.loc["e", "phi_exp"])) / 0.1), rel=1e-9)
    counted = with_drag.assign(air_drag_on=0.0)
    assert not np.array_equal(arrival.descending_curve(counted)[1], arrival.descending_curve(cells)[1])
