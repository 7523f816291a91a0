"""The air drag's NumPy twin (analysis.model.drag): the force against closed forms, the
terminal speeds against Stokes's law and an independent root-find, the fall with drag
against the closed form of Stokes drag, and the air table's bad values."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from analysis.errors import ParameterError
from analysis.model import drag

AIR = drag.load_air()
RHO, G = 2500.0, 9.81


def test_air_table_is_still_air_at_20_c():
    assert (AIR.viscosity_pa_s, AIR.density_kg_m3) == (1.81e-5, 1.20)


def test_drag_force():
    """F = -3 pi mu d f v against v, f = 1 (Stokes) and 1 + 0.15 Re^0.687; zero at rest
    and for the law off."""
    v = np.array([[0.0, 0.0, -0.2], [0.0, 0.0, 0.0], [0.1, -0.1, 0.0]])
    d = np.array([52e-6, 52e-6, 10e-6])
    stokes = drag.drag_force(v, d, AIR, "stokes")
    np.testing.assert_allclose(stokes[0], [0, 0, 3 * math.pi * 1.81e-5 * 52e-6 * 0.2], rtol=1e-15)
    assert (stokes[1] == 0).all() and (drag.drag_force(v, d, AIR, "off") == 0).all()
    re = 1.2 * 0.2 * 52e-6 / 1.81e-5    # 0.6895
    sn = drag.drag_force(v, d, AIR, "schiller-naumann")
    assert sn[0, 2] / stokes[0, 2] == pytest.approx(1 + 0.15 * re ** 0.687, rel=1e-14)
    np.testing.assert_allclose(np.cross(sn[2], v[2]), 0, atol=1e-30)    # against v


@pytest.mark.parametrize("d_um", [4.0, 52.0, 100.0])
def test_terminal_speeds(d_um):
    """Stokes: (rho_p - rho_a) g d^2 / (18 mu_a), 1.20 mm/s at 4 um; Schiller-Naumann: the
    root of 3 pi mu d f(Re) v = (rho_p - rho_a) g pi d^3 / 6 by brentq (0.183 m/s at 52 um,
    against Stokes's 0.203)."""
    d = d_um * 1e-6
    stokes = (RHO - 1.2) * G * d * d / (18 * 1.81e-5)
    assert drag.terminal_speed(d, RHO, G, AIR, "stokes") == pytest.approx(stokes, rel=1e-14)
    weight = (RHO - 1.2) * G * math.pi / 6 * d ** 3

    def balance(v):
        re = 1.2 * v * d / 1.81e-5
        return 3 * math.pi * 1.81e-5 * d * (1 + 0.15 * re ** 0.687) * v - weight

    root = brentq(balance, 1e-9, stokes, xtol=1e-16, rtol=1e-14)
    assert drag.terminal_speed(d, RHO, G, AIR, "schiller-naumann") == pytest.approx(root, rel=1e-12)
    if d_um == 52.0:
        assert root == pytest.approx(0.1834, abs=1e-4)


def test_fall_with_stokes_drag():
    """From U0 under Stokes drag, the fallen height is v_t t + (U0 - v_t) tau (1 - e^(-t/tau)),
    tau = v_t / g' (g' = g (1 - rho_a / rho_p)): the arrival's time and speed solve it."""
    d, h, u0 = 20e-6, 5e-4, 0.3
    v_t = drag.terminal_speed(d, RHO, G, AIR, "stokes")
    tau = v_t / drag.buoyant_gravity(G, RHO, AIR)
    t, v = drag.arrival(h, d, RHO, G, AIR, "stokes", u0)
    assert v_t * t + (u0 - v_t) * tau * (1 - math.exp(-t / tau)) == pytest.approx(h, rel=1e-8)
    assert v == pytest.approx(v_t + (u0 - v_t) * math.exp(-t / tau), rel=1e-8)
    t_free, v_free = drag.arrival(h, d, RHO, G, AIR, "off", u0)
    assert v_free == pytest.approx(math.sqrt(u0 ** 2 + 2 * G * h), rel=1e-14) and t_free < t


@pytest.mark.parametrize("text,message", [
    ("parameter,symbol,value,unit\nviscosity,mu_a,1.81e-5,Pa s\n", "no row with symbol rho_a"),
    ("parameter,symbol,value,unit\nviscosity,mu_a,x,Pa s\ndensity,rho_a,1.2,kg/m^3\n", "mu_a='x' is not a number"),
    ("parameter,symbol,value,unit\nviscosity,mu_a,-1,Pa s\ndensity,rho_a,1.2,kg/m^3\n", "mu_a=-1.0 must be a positive"),
])
def test_bad_air_table(tmp_path, text, message):
    path = tmp_path / "air.csv"
    path.write_text(text)
    with pytest.raises(ParameterError, match=f"air table {path}: .*{message}"):
        drag.load_air(path)
    with pytest.raises(ParameterError, match="cannot read"):
        drag.load_air(tmp_path / "none.csv")


def test_unknown_law():
    with pytest.raises(ParameterError, match="air_drag='newton' is unknown"):
        drag.drag_factor("newton", 1.0)
