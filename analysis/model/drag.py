"""Air drag on a sphere in still air, the NumPy twin of laws/lammps/fix_powder_drag.cpp
(docs/protocol.md, "Air drag"):

    F = -3 pi mu_a d f(Re) v,   Re = rho_a |v| d / mu_a,

f = 1 (Stokes) or f = 1 + 0.15 Re^0.687 (Schiller and Naumann, Z. Ver. Dtsch. Ing. 77
(1933) 318; within 5 % of the standard drag curve for Re < 800). The drag acts on every
particle against its own velocity; buoyancy is not part of it: a deposition with drag
takes it into its gravity, g (1 - rho_a / rho_p), the same for every particle of one
density. So the terminal speed solves 3 pi mu_a d f(Re) v = (rho_p - rho_a) g pi d^3 / 6;
Stokes: v_t = (rho_p - rho_a) g d^2 / (18 mu_a).

NumPy only; SI. The air is read from data/air.csv (parameter,symbol,value,unit).
"""
from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np

from analysis.errors import ParameterError, plain
from analysis.model.fall import fall_time_s
from analysis.paths import DATA_DIR

AIR_CSV = DATA_DIR / "air.csv"
AIR_DRAG_LAWS = ("off", "stokes", "schiller-naumann")
SN_COEFFICIENT, SN_EXPONENT = 0.15, 0.687    # f = 1 + 0.15 Re^0.687


@dataclasses.dataclass(frozen=True)
class Air:
    """Still air: dynamic viscosity mu_a (Pa s) and density rho_a (kg/m^3)."""

    viscosity_pa_s: float
    density_kg_m3: float

    def __post_init__(self):
        for name, value in (("mu_a", self.viscosity_pa_s), ("rho_a", self.density_kg_m3)):
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(f"air {name}={plain(value)!r} must be a positive number")


def load_air(path: str | Path = AIR_CSV) -> Air:
    """The air of a table with columns parameter,symbol,value,unit and the symbols mu_a
    and rho_a; ParameterError naming the file and what is wrong with it."""
    path = Path(path)
    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(line for line in fh if not line.lstrip().startswith("#")))
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"air table {path}: cannot read it ({exc})") from None
    values = {}
    for row in rows:
        symbol, value = (row.get("symbol") or "").strip(), (row.get("value") or "").strip()
        if symbol in ("mu_a", "rho_a"):
            try:
                values[symbol] = float(value)
            except ValueError:
                raise ParameterError(f"air table {path}: {symbol}={value!r} is not a number") from None
    missing = [s for s in ("mu_a", "rho_a") if s not in values]
    if missing:
        raise ParameterError(f"air table {path}: no row with symbol {' or '.join(missing)} "
                             "(columns parameter,symbol,value,unit)")
    try:
        return Air(values["mu_a"], values["rho_a"])
    except ParameterError as exc:
        raise ParameterError(f"air table {path}: {exc}") from None


def check_law(law: str) -> str:
    if law not in AIR_DRAG_LAWS:
        raise ParameterError(f"air_drag={law!r} is unknown (choose from {', '.join(AIR_DRAG_LAWS)})")
    return law


def reynolds_number(speed_m_s, diameter_m, air: Air):
    """Re = rho_a |v| d / mu_a of a sphere."""
    return air.density_kg_m3 * np.asarray(speed_m_s) * np.asarray(diameter_m) / air.viscosity_pa_s


def drag_factor(law: str, reynolds):
    """f(Re): 1 for Stokes, 1 + 0.15 Re^0.687 for Schiller-Naumann, 0 for off."""
    re = np.asarray(reynolds, dtype=float)
    if check_law(law) == "off":
        return np.zeros_like(re)
    if law == "stokes":
        return np.ones_like(re)
    return 1.0 + SN_COEFFICIENT * re ** SN_EXPONENT


def drag_force(velocity_m_s, diameter_m, air: Air, law: str) -> np.ndarray:
    """The drag (N) on spheres of diameters d (N,) moving at velocities v (N, 3) through
    still air: -3 pi mu_a d f(Re) v; zero at rest."""
    v = np.asarray(velocity_m_s, dtype=float)
    d = np.asarray(diameter_m, dtype=float)
    speed = np.sqrt((v * v).sum(axis=-1))
    coefficient = 3.0 * math.pi * air.viscosity_pa_s * d * drag_factor(law, reynolds_number(speed, d, air))
    return -coefficient[..., None] * v


def buoyant_gravity(gravity_m_s2: float, particle_density_kg_m3: float, air: Air) -> float:
    """The gravity (m/s^2) of a sphere in still air, buoyancy included: g (1 - rho_a / rho_p)."""
    return gravity_m_s2 * (1.0 - air.density_kg_m3 / particle_density_kg_m3)


def terminal_speed(diameter_m: float, particle_density_kg_m3: float, gravity_m_s2: float, air: Air,
                   law: str) -> float:
    """The speed (m/s) at which the drag balances the buoyant weight: Stokes's
    (rho_p - rho_a) g d^2 / (18 mu_a), divided for Schiller-Naumann by f(Re(v_t)), which
    the fixed point v = v_Stokes / f(Re(v)) gives (a contraction: |dv'/dv| < 0.687)."""
    if check_law(law) == "off":
        raise ParameterError("air_drag='off' has no terminal speed")
    stokes = (particle_density_kg_m3 - air.density_kg_m3) * gravity_m_s2 * diameter_m ** 2 / (18.0 * air.viscosity_pa_s)
    v = stokes
    for _ in range(200):
        nxt = stokes / float(drag_factor(law, reynolds_number(v, diameter_m, air)))
        if abs(nxt - v) <= 1e-15 * nxt:
            return nxt
        v = nxt
    return v


def arrival(height_m: float, diameter_m: float, particle_density_kg_m3: float, gravity_m_s2: float,
            air: Air, law: str, release_velocity_m_s: float = 0.0) -> tuple[float, float]:
    """(time in s, speed in m/s) at which a sphere of diameter d released downward at U0
    has fallen height_m under gravity, buoyancy and the drag law:
    m dv/dt = (m - m_air) g - 3 pi mu_a d f(Re) v.  Law off: free fall, in closed form."""
    from scipy.integrate import solve_ivp

    t_free = fall_time_s(height_m, gravity_m_s2, release_velocity_m_s)
    if check_law(law) == "off":
        return t_free, release_velocity_m_s + gravity_m_s2 * t_free
    g = buoyant_gravity(gravity_m_s2, particle_density_kg_m3, air)
    mass = particle_density_kg_m3 * math.pi / 6.0 * diameter_m ** 3

    def rates(_, y):    # y = (fallen, downward speed)
        coefficient = 3.0 * math.pi * air.viscosity_pa_s * diameter_m * float(
            drag_factor(law, reynolds_number(abs(y[1]), diameter_m, air)))
        return [y[1], g - coefficient * y[1] / mass]

    def landed(_, y):
        return y[0] - height_m
    landed.terminal = True

    v_t = terminal_speed(diameter_m, particle_density_kg_m3, gravity_m_s2, air, law)
    out = solve_ivp(rates, (0.0, 10.0 * (height_m / v_t + t_free)), [0.0, release_velocity_m_s],
                    method="LSODA", events=landed, rtol=1e-10, atol=[1e-12 * height_m, 1e-12 * v_t])
    return float(out.t_events[0][0]), float(out.y_events[0][0][1])
