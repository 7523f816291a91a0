"""The rolling aspect, NumPy twin of laws/rolling_sds.h: the spring-dashpot-slider rolling
resistance of LAMMPS ``rolling sds`` (docs/model.md, "Rolling resistance").

Rolling velocity v_r = R_eff (w1 - w2) x e_n; history xi_r += v_r dt; F_r = -k_r xi_r -
gamma_r v_r, capped at mu_r |F_n| (xi_r then set so that spring and dashpot give the capped
F_r); torque on particle 1 R_eff e_n x F_r, on particle 2 minus it.  k_r = kappa_r k_t and
gamma_r = eta_r A_t sqrt(R xi): the tangential spring and dashpot of Eq. 5.  Three history
slots, sign +1 on transfer.  Parameters: rolling, rolling_friction (mu_r),
rolling_stiffness (kappa_r), rolling_damping (eta_r) of analysis.model.parameters.  SI."""
from __future__ import annotations

import numpy as np

from analysis.model.material import Material

# the rows of analysis.model.parameters this aspect reads
PARAMETERS = ("rolling", "rolling_friction", "rolling_stiffness", "rolling_damping")

HISTORY_SLOTS = 3
HISTORY_SIGN = 1.0    # v_r is the same seen from either atom


def rolling_coefficients(mat: Material, damping_time_s: float, stiffness_radius_m: float):
    """(k_r N/m, gamma_r N s/m) of a contact whose Eq. 5 radius is sqrt(R xi) (or the
    JKR radius a): kappa_r 4G/(2-nu) sqrt(R xi) and eta_r A_n Y/(1-nu^2) sqrt(R xi)."""
    k_t = 4.0 * mat.shear_modulus_pa / (2.0 - mat.poisson) * stiffness_radius_m
    c_t = damping_time_s * mat.youngs_pa / (1.0 - mat.poisson ** 2) * stiffness_radius_m
    return mat.rolling_stiffness * k_t, mat.rolling_damping * c_t


def rolling_torque(r_eff_m: float, k_r: float, gamma_r: float, fr_limit_n: float, relrot,
                   n, dt_s: float, xi):
    """One step: (torque on particle 1 (N m), the updated history xi_r (m)).  ``relrot`` =
    w1 - w2 (rad/s), ``n`` = e_n (unit, from 2 to 1), ``xi`` the history turned into the
    tangent plane, ``fr_limit_n`` = mu_r |F_n|."""
    relrot, n = np.asarray(relrot, float), np.asarray(n, float)
    v_roll = r_eff_m * np.cross(relrot, n)
    xi = np.asarray(xi, float) + v_roll * dt_s
    fr = -k_r * xi - gamma_r * v_roll
    magnitude = float(np.linalg.norm(fr))
    if magnitude > fr_limit_n:    # the slider: the spring and dashpot carry the capped F_r
        fr = fr * (fr_limit_n / magnitude)
        xi = -(fr + gamma_r * v_roll) / k_r if k_r > 0 else np.zeros(3)
    return r_eff_m * np.cross(n, fr), xi


def incline_acceleration(theta_rad: float, mu_r: float, g_m_s2: float = 9.81) -> float:
    """Acceleration down an incline of a solid sphere rolling without slip against a
    rolling torque mu_r R N (N = m g cos theta): (5/7) g (sin theta - mu_r cos theta), and
    0 while tan(theta) <= mu_r (the torque holds the sphere)."""
    drive = np.sin(theta_rad) - mu_r * np.cos(theta_rad)
    return float(5.0 / 7.0 * g_m_s2 * max(drive, 0.0))
