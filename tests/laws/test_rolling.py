"""The rolling aspect (laws/rolling_sds.h) in LAMMPS: a rolling pair against LAMMPS's own
``pair_style granular ... rolling sds`` and the NumPy twin (analysis/model/rolling_sds.py),
a sphere on an incline against the closed form of rolling with a torque limit, and the
refusal of rolling without friction."""
from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.model import rolling_sds
from analysis.model.material import GLASS
from powderpack import two_body as tb
from powderpack.lammps_input import LawSettings, pair_style_command

pytestmark = [pytest.mark.usefixtures("plugin")]

D_M = 10e-6
OVERLAP_M = 2e-9
DAMPING_TIME_S = 2e-10
MU_R = 0.05
MAT = GLASS.replace(rolling_friction=MU_R, rolling_stiffness=0.7, rolling_damping=1.3)


def _contact(adhesion="none"):
    """R_eff, e_n (from 2 on +x to 1 at 0), the cap's F_n and (k_r, gamma_r) of the held
    pair, from the closed forms (not the law's code), with Eq. 5's radius r5:
    none: F_n = (4/3) E* sqrt(R) xi^(3/2) (the cap `ve` at rest), r5 = sqrt(R xi);
    classic JKR: a from xi = a^2/R - sqrt(4 pi gamma a/E*) (a root-finder), the cap
    |F_ne + 2 F_po| with F_ne = 4E* a^3/(3R) - 4 sqrt(pi gamma E* a^3) and F_po = 3 pi gamma R
    (LAMMPS's Fncrit of jkr), r5 = a; then k_r = kappa_r 4G/(2-nu) r5 and
    gamma_r = eta_r A_n Y/(1-nu^2) r5."""
    from scipy.optimize import brentq

    r_eff = D_M / 4
    e_star = MAT.youngs_pa / (2 * (1 - MAT.poisson ** 2))
    gamma = MAT.surface_energy_j_m2
    if adhesion == "none":
        fn = 4 / 3 * e_star * np.sqrt(r_eff) * OVERLAP_M ** 1.5
        r5 = np.sqrt(r_eff * OVERLAP_M)
    else:
        a0 = (4 * np.pi * gamma * r_eff ** 2 / e_star) ** (1 / 3)
        r5 = brentq(lambda a: a * a / r_eff - np.sqrt(4 * np.pi * gamma * a / e_star) - OVERLAP_M,
                    a0, 10 * a0, xtol=1e-22, rtol=1e-15)
        f_ne = 4 * e_star * r5 ** 3 / (3 * r_eff) - 4 * np.sqrt(np.pi * gamma * e_star * r5 ** 3)
        fn = abs(f_ne + 6 * np.pi * gamma * r_eff)
    shear = MAT.youngs_pa / (2 * (1 + MAT.poisson))
    k_r = MAT.rolling_stiffness * 4 * shear / (2 - MAT.poisson) * r5
    gamma_r = MAT.rolling_damping * DAMPING_TIME_S * MAT.youngs_pa / (1 - MAT.poisson ** 2) * r5
    return r_eff, np.array([-1.0, 0.0, 0.0]), fn, k_r, gamma_r


def _spin_and_step(adhesion="none"):
    """A spin whose rolling force reaches the cap after ~20 of 40 steps (the spring, the
    dashpot and the slider all act), and the step."""
    r_eff, _, fn, k_r, gamma_r = _contact(adhesion)
    dt = 1e-9
    v_roll = MU_R * fn / (k_r * 20 * dt + gamma_r)    # |F_r| = k_r 20 dt v + gamma_r v = cap
    return v_roll / (2 * r_eff), dt


# (our law's switches, LAMMPS's normal model) of each reading of the rolling pair
READINGS = {"none": ({"model": "none"}, "hertz/material {Y} 0.0 {nu}"),
            "jkr": ({"model": "none", "adhesion": "jkr", "friction_normal": "pulloff"},
                    "jkr {Y} 0.0 {nu} {gamma}")}


@pytest.mark.lammps
@pytest.mark.parametrize("adhesion", list(READINGS))
def test_rolling_pair_equals_native_lammps_rolling_sds_and_the_twin(adhesion):
    """Two equal spheres held at an overlap and spun as a rolling pair (w1 = -w2 about z,
    no sliding at the contact point): the torques of ours and of LAMMPS's native
    hertz/material (or jkr, against ours under classic JKR with the cap |F_ne + 2 F_po|)
    + rolling sds (k_roll, gamma_roll from the closed forms of the contact, mu_roll = mu_r)
    agree to 1e-9 relative at every step, through the spring, the dashpot and the
    slider; the particles take opposite torques; and the NumPy twin gives the same."""
    r_eff, n, fn, k_r, gamma_r = _contact(adhesion)
    spin, dt = _spin_and_step(adhesion)
    switches, normal = READINGS[adhesion]
    law = LawSettings(**switches, rolling="sds", damping_time_s=DAMPING_TIME_S)
    ours = tb.rolling_pair_torques(D_M, OVERLAP_M, spin, 40, dt, MAT,
                                   pair_style_command(MAT, law) + "\npair_coeff * *")
    normal = normal.format(Y=f"{MAT.youngs_pa:.17g}", nu=f"{MAT.poisson:.17g}",
                           gamma=f"{MAT.surface_energy_j_m2:.17g}")
    native_style = (f"pair_style granular\npair_coeff * * {normal} tangential linear_history 1.0 0.0 "
                    f"{MAT.friction:.17g} rolling sds {k_r:.17g} {gamma_r:.17g} {MU_R:.17g} "
                    "damping viscoelastic")
    native = tb.rolling_pair_torques(D_M, OVERLAP_M, spin, 40, dt, MAT, native_style)
    scale = r_eff * MU_R * fn
    np.testing.assert_allclose(ours, native, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_array_equal(ours[:, 0], -ours[:, 1])
    magnitude = np.linalg.norm(ours[:, 0], axis=1)
    assert magnitude[:15] == pytest.approx(r_eff * (k_r * dt * np.arange(1, 16) + gamma_r)
                                           * 2 * r_eff * spin, rel=1e-9)    # spring + dashpot
    assert magnitude[25:] == pytest.approx(scale, rel=1e-12)                 # the slider
    xi, twin = np.zeros(3), []
    for _ in range(40):
        torque, xi = rolling_sds.rolling_torque(r_eff, k_r, gamma_r, MU_R * fn,
                                                [0, 0, 2 * spin], n, dt, xi)
        twin.append(torque)
    np.testing.assert_allclose(ours[:, 0], twin, rtol=1e-9, atol=1e-9 * scale)
    assert np.all(ours[:, 0, 2] < 0)    # against the spin of particle 1


@pytest.mark.lammps
def test_rolling_history_keeps_its_sign_when_the_contact_changes_sides():
    """The rolling pair with the atoms' local order reversed after step 8 (a spatial
    sort), so that the contact passes to the other atom's neighbour list and its history
    is read as the other atom stores it: the torques are those of the run without the
    reversal to 1e-12 (v_r = R_eff (w1 - w2) x e_n is the same seen from either atom, so
    the slots carry sign +1; with -1 the torque would turn over at step 8)."""
    spin, dt = _spin_and_step()
    law = LawSettings(model="none", rolling="sds", damping_time_s=DAMPING_TIME_S)
    command = pair_style_command(MAT, law) + "\npair_coeff * *"
    swapped = tb.rolling_pair_torques(D_M, OVERLAP_M, spin, 16, dt, MAT, command, swap_at=8)
    kept = tb.rolling_pair_torques(D_M, OVERLAP_M, spin, 16, dt, MAT, command, swap_at=100)
    assert np.all(np.diff(kept[:, 0, 2]) < 0)    # the spring loads throughout
    np.testing.assert_allclose(swapped, kept, rtol=1e-12, atol=0)


@pytest.mark.lammps
@pytest.mark.parametrize("tan_ratio", [0.5, 2.0])
def test_sphere_on_an_incline_rolls_only_beyond_the_rolling_threshold(tan_ratio):
    """A 20 um sphere released on the floor tilted by theta (gravity tilted), mu = 0.5 so
    that it cannot slide: below the threshold (tan theta = mu_r/2) it stays (moves less
    than 1e-3 of what free rolling would travel); above it (tan theta = 2 mu_r) it rolls
    with the closed-form acceleration (5/7) g (sin theta - mu_r cos theta), to 2 %."""
    mu_r = 0.1
    mat = GLASS.replace(rolling_friction=mu_r)
    law = LawSettings(model="none", rolling="sds", damping_time_s=1e-8)
    theta = float(np.arctan(tan_ratio * mu_r))
    times = np.array([0.4e-3, 0.7e-3, 1.0e-3])
    x = tb.incline_run(20e-6, theta, times, mat, law, dt_s=2e-8)
    free = 0.5 * rolling_sds.incline_acceleration(theta, 0.0) * times[-1] ** 2
    if tan_ratio < 1:
        assert abs(x[-1]) < 1e-3 * free
        return
    # x = x0 + v0 t + a t^2 / 2 through the three times: a from the second difference
    t0, t1, t2 = times
    a = 2 * ((x[2] - x[1]) / (t2 - t1) - (x[1] - x[0]) / (t1 - t0)) / (t2 - t0)
    assert a == pytest.approx(rolling_sds.incline_acceleration(theta, mu_r), rel=0.02)


def test_rolling_without_friction_is_refused_naming_it():
    """rolling sds needs a contact that grips: friction 0 is refused by the pair-style
    writer (and so by every command) with the value named."""
    law = LawSettings(model="none", rolling="sds")
    with pytest.raises(ParameterError, match=r"rolling='sds' needs friction > 0, not friction=0\.0"):
        pair_style_command(GLASS.replace(friction=0.0), law)
    assert "rolling sds rolling_friction 0" in pair_style_command(GLASS, law)


def test_incline_closed_form_threshold():
    """The closed form the incline test reads: 0 up to tan(theta) = mu_r, (5/7) g sin(theta)
    without rolling resistance."""
    assert rolling_sds.incline_acceleration(np.arctan(0.099), 0.1) == 0.0
    assert rolling_sds.incline_acceleration(0.3, 0.0) == pytest.approx(5 / 7 * 9.81 * np.sin(0.3))
    assert rolling_sds.incline_acceleration(np.arctan(0.2), 0.1) == pytest.approx(
        5 / 7 * 9.81 * np.cos(np.arctan(0.2)) * 0.1)


def test_the_commands_refuse_rolling_without_friction_with_exit_2(tmp_path):
    """`powderpack restitution --rolling sds` with a material of mu = 0: exit 2, one line
    naming the switch and the value, before anything runs."""
    import subprocess

    from analysis.paths import GLASS_CSV, REPO_ROOT
    from tests.helpers.yade import POWDERPACK

    text = GLASS_CSV.read_text().replace("Coulomb friction coefficient,mu,0.50,1",
                                         "Coulomb friction coefficient,mu,0,1")
    material = tmp_path / "glass_mu0.csv"
    material.write_text(text)
    done = subprocess.run(POWDERPACK + ["restitution", "--rolling", "sds", "--material", str(material),
                                        "--d", "10", "--v", "0.5"],
                          cwd=REPO_ROOT, capture_output=True, text=True)
    assert done.returncode == 2
    assert "rolling='sds' needs friction > 0, not friction=0.0" in done.stderr
