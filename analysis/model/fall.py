"""Free fall of the column top, released downward at U0 from height H (no drag; with
drag, analysis.model.drag.arrival): the clock of a deposition's relaxation criteria and
the arrival speed of its adhesion number (docs/protocol.md, "Release speed"). Math only."""
from __future__ import annotations

import math


def fall_time_s(height_m: float, gravity_m_s2: float, release_velocity_m_s: float = 0.0) -> float:
    """Time (s) the column top takes to fall its height H when released downward at U0:
    the root of H = U0 t + g t^2 / 2, t = (sqrt(U0^2 + 2 g H) - U0) / g, written as
    2 H / (U0 + sqrt(U0^2 + 2 g H)) (no cancellation at large U0); sqrt(2 H / g) from rest."""
    if release_velocity_m_s == 0:
        return math.sqrt(2 * height_m / gravity_m_s2)
    u0 = release_velocity_m_s
    return 2 * height_m / (u0 + math.sqrt(u0 * u0 + 2 * gravity_m_s2 * height_m))


def arrival_speed_m_s(release_velocity_m_s: float, drop_height_m: float, gravity_m_s2: float) -> float:
    """Speed (m/s) after a free fall of drop_height_m from a downward speed U0,
    sqrt(U0^2 + 2 g h) (energy conservation)."""
    return math.sqrt(release_velocity_m_s ** 2 + 2.0 * gravity_m_s2 * drop_height_m)
