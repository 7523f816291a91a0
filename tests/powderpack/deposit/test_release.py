"""How the column is released (docs/protocol.md, "Release speed"): the release speed U0
and the initial filling phi0, the reference impact speed of Eq. 13, the clock of the
relaxation criteria, a bed of one size, and their bad values."""
from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.model import fall
from analysis.sample import relaxation
from powderpack import deposit
from powderpack.deposit import checkpoint, instance, setup
from powderpack.two_body import reference_impact_speed
from tests.helpers.deposition import small_config

G = 9.81


def _prepared(**over):
    return deposit.prepare(small_config(capture_check=False, **over))


def test_release_from_rest_writes_the_protocol_of_rest(tmp_path):
    """U0 = 0 (the default, or given) writes a data file without a Velocities section, the
    same file as a release at U0 > 0 without it, and the same LAMMPS input: the speed is in
    the data file alone.  Its clock is sqrt(2 H / g) exactly and Eq. 13 takes 1 m/s."""
    rest, given, fast = _prepared(), _prepared(release_velocity_m_s=0.0), _prepared(release_velocity_m_s=0.5)
    files = {}
    for name, s in (("rest", rest), ("given", given), ("fast", fast)):
        setup.write_data_file(tmp_path / name, s)
        files[name] = (tmp_path / name).read_text()
    assert files["rest"] == files["given"] and "Velocities" not in files["rest"]
    atoms, velocities = files["fast"].split("\nVelocities\n\n")
    assert atoms == files["rest"]
    rows = [line.split() for line in velocities.splitlines()]
    assert len(rows) == len(fast.diameters_m)
    assert all(r[1:] == ["0", "0", "-0.5", "0", "0", "0"] for r in rows)
    assert [int(r[0]) for r in rows] == list(range(1, len(rows) + 1))
    skin = 1e-6
    assert instance.lammps_setup(rest, "read_data x", skin) == instance.lammps_setup(fast, "read_data x", skin)
    assert rest.fall_time_s == rest.rest_fall_time_s == math.sqrt(2 * rest.fill_height_m / G)
    assert rest.reference_impact_m_s == 1.0


def test_reference_impact_speed_of_eq13():
    """max(1 m/s, U0 + sqrt(2 g H)); Eq. 13's T_col is Hertzian, T_col ~ v^(-1/5), so the
    step of a release at U0 is (U0 + sqrt(2 g H))^(-1/5) times the step at 1 m/s."""
    assert reference_impact_speed(0.0, 1e-3, G) == 1.0
    assert reference_impact_speed(0.3, 1e-3, G) == 1.0    # 0.3 + 0.140 < 1
    assert reference_impact_speed(1.0, 1e-3, G) == pytest.approx(1.0 + math.sqrt(2 * G * 1e-3), rel=1e-15)
    assert reference_impact_speed(0.0, 0.1, G) == pytest.approx(math.sqrt(2 * G * 0.1), rel=1e-15)
    rest, fast = _prepared(), _prepared(release_velocity_m_s=3.0)
    v = 3.0 + math.sqrt(2 * G * fast.fill_height_m)
    assert fast.reference_impact_m_s == pytest.approx(v, rel=1e-15)
    assert fast.dt_eq13_s / rest.dt_eq13_s == pytest.approx(v ** -0.2, rel=1e-12)


@pytest.mark.parametrize("u0", [0.0, 0.03, 1.0, 30.0])
def test_fall_time_is_the_arrival_of_the_column_top(u0):
    """The clock T_fall solves H = U0 t + g t^2 / 2 (to round-off, also where U0 t >> g t^2);
    from rest it is sqrt(2 H / g)."""
    h = 1.2e-3
    t = fall.fall_time_s(h, G, u0)
    assert u0 * t + 0.5 * G * t * t == pytest.approx(h, rel=1e-13)
    assert fall.fall_time_s(h, G) == math.sqrt(2 * h / G)


def test_time_limit_counts_falls_from_rest():
    """The time limit stays F fall times from rest whatever U0 (a flight under the lid
    lasts at most about two of them), on a new run and on a resumed one; the clock of the
    criteria too: a bed settles on the free fall from rest, sqrt(2 H / g), though the
    column arrives in a tenth of it."""
    rest, fast = _prepared(), _prepared(release_velocity_m_s=1.0)
    assert fall.fall_time_s(fast.fill_height_m, G, 1.0) < rest.fall_time_s / 10
    assert fast.fall_time_s == fast.rest_fall_time_s == rest.fall_time_s
    assert rest.fall_time_s == math.sqrt(2 * rest.fill_height_m / G)
    limit = setup.effective_time_limit_s(fast.config, fast)
    assert limit == pytest.approx(5.0 * rest.fall_time_s, rel=1e-15)
    cfg = dataclasses.replace(fast.config)
    state = checkpoint.new_state()
    checkpoint.resume_setup(cfg, fast, state, {"dt_s": fast.dt_s}, time_limit_falls=8.0)
    assert cfg.time_limit_s == pytest.approx(8.0 * rest.fall_time_s, rel=1e-15)


def test_particles_in_flight_block_a_released_run_only():
    """With U0 > 0 no criterion holds while a particle is in flight; from rest the
    criteria are those of the protocol of rest (flights end within their windows)."""
    assert relaxation.flight_blocks(1.0, 1)
    assert not relaxation.flight_blocks(1.0, 0)
    assert not relaxation.flight_blocks(0.0, 5)
    assert relaxation.flight_blocks(0.0, 1, air_drag=True)    # with drag the fines fall slowly
    assert not relaxation.flights_matter(0.0) and relaxation.flights_matter(0.0, air_drag=True)


@pytest.mark.parametrize("phi0", [0.05, 0.1, 0.25])
def test_phi0_sets_the_fill_height(phi0):
    """The same particles fill a column of height H = sum(pi d^3 / 6) / (phi0 Lx^2), so
    H ~ 1 / phi0 against the preset's 0.2."""
    rest, other = _prepared(), _prepared(phi0=phi0)
    np.testing.assert_array_equal(other.diameters_m, rest.diameters_m)
    solid = float((math.pi / 6 * other.diameters_m ** 3).sum())
    assert other.fill_height_m == pytest.approx(solid / (phi0 * other.lx_m ** 2), rel=1e-12)
    assert other.fill_height_m / rest.fill_height_m == pytest.approx(0.2 / phi0, rel=1e-12)
    assert other.preset.phi0 == phi0


def test_one_size():
    """--diameter-um D: every particle of diameter D, as many as fill the solid volume
    0.64 x bed x <d> x Lx^2 nearest, <d> = D sets the box."""
    s = _prepared(sample=None, diameter_um=50.0)
    d = s.mean_d_m
    assert d == pytest.approx(50e-6, rel=1e-15) and (s.diameters_m == d).all()
    assert s.lx_m == pytest.approx(3.5 * d)
    volume = 0.64 * 5.0 * d * s.lx_m ** 2
    assert len(s.diameters_m) == round(volume / (math.pi / 6 * d ** 3))
    assert setup.source_name(s.config) == "d50um"


def test_choices_survive_a_checkpoint():
    """The release speed, phi0 and the size are restored from a checkpoint's configuration."""
    cfg = small_config(sample=None, diameter_um=20.0, release_velocity_m_s=0.3, phi0=0.1)
    back = checkpoint.config_from_json(checkpoint.config_to_json(cfg))
    assert (back.release_velocity_m_s, back.phi0, back.diameter_um, back.sample) == (0.3, 0.1, 20.0, None)


@pytest.mark.parametrize("over,message", [
    (dict(release_velocity_m_s=-1.0), "release_velocity=-1"),
    (dict(release_velocity_m_s=math.nan), "release_velocity=nan"),
    (dict(release_velocity_m_s=math.inf), "release_velocity=inf"),
    (dict(phi0=0.0), r"phi0=0(\.0)? must lie in \(0, 0.45\]"),
    (dict(phi0=0.46), r"phi0=0.46 must lie"),
    (dict(phi0=-0.2), r"phi0=-0.2 must lie"),
    (dict(diameter_um=10.0), "exactly one of --sample, --psd-file or --diameter-um"),
    (dict(sample=None, diameter_um=-5.0), "diameter_um=-5"),
    (dict(sample=None, diameter_um=10.0, d_cut_um=2.0), "d_cut_um=2"),
    (dict(sample=None, diameter_um=10.0, psd_shape="unimodal"), "psd_shape='unimodal'"),
])
def test_bad_release_refused(over, message):
    with pytest.raises(ParameterError, match=message):
        small_config(**over).validate()


@pytest.mark.parametrize("argv,pattern", [
    (["--release-velocity", "-0.5"], r"release_velocity=-0\.5(?![\d.])"),
    (["--release-velocity", "nan"], r"release_velocity=nan"),
    (["--phi0", "0.5"], r"phi0=0\.5(?![\d.])"),
    (["--release-velocity", "terminal"], r"release_velocity='terminal' needs an air drag"),
])
def test_cli_refuses_bad_release(tmp_path, monkeypatch, capsys, argv, pattern):
    """Exit 2, one line naming the value, nothing written."""
    from powderpack.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["run", "--sample", "i", *argv]) == 2
    assert re.search(pattern, capsys.readouterr().err.strip().splitlines()[-1])
    assert not (tmp_path / "runs").exists()


@pytest.mark.lammps
def test_one_particle_falls_at_release_speed_plus_gravity(tmp_path, plugin):
    """A single sphere released at U0 = 0.5 m/s, touching nothing, in the deposition's own
    LAMMPS input: v_z = -U0 - g t and z = z0 - U0 t - g t^2 / 2 (velocity Verlet is exact
    for a constant force, to round-off)."""
    s = _prepared(release_velocity_m_s=0.5)
    z0 = s.fill_height_m - s.diameters_m[0]
    one = dataclasses.replace(s, diameters_m=s.diameters_m[:1], release_speeds_m_s=s.release_speeds_m_s[:1],
                              positions_m=np.array([[s.lx_m / 2, s.lx_m / 2, z0]]))
    setup.write_data_file(tmp_path / "particles.data", one)
    lmp = instance.open_instance(one, tmp_path, resume=False, steps=0)
    steps = 5000
    lmp.command(f"run {steps}")
    t = steps * one.dt_s
    v = instance.gather(lmp, "v", 3)[0]
    z = float(instance.gather(lmp, "x", 3)[0, 2])
    lmp.close()
    assert z - one.diameters_m[0] / 2 > 0    # still in flight
    assert v[2] == pytest.approx(-0.5 - G * t, rel=1e-9)
    assert v[0] == v[1] == 0.0
    assert z == pytest.approx(z0 - 0.5 * t - 0.5 * G * t * t, rel=1e-9)


def test_result_records_the_adhesion_number():
    """result.json's adhesion numbers take the run's material (softened, gamma scaled),
    the radius of <d> and the column top's arrival speed sqrt(U0^2 + 2 g H): for set II
    Ad = 2 gamma / (2 rho U^2 <d>/2)."""
    from powderpack.deposit import record

    s = _prepared(model="jkr", release_velocity_m_s=0.3)
    keys = record.adhesion_keys(s)
    u = math.sqrt(0.09 + 2 * G * s.fill_height_m)
    assert keys["impact_speed_m_s"] == pytest.approx(u, rel=1e-14)
    gamma = s.material.surface_energy_j_m2
    assert gamma < s.config.material.surface_energy_j_m2    # quick softens it
    assert keys["adhesion_number"] == pytest.approx(
        2 * gamma / (2 * s.material.density_kg_m3 * u * u * s.mean_d_m / 2), rel=1e-12)


def test_drag_slows_the_clock_and_the_arrival():
    """With Stokes drag the clock and the time limit's unit are the fall of a <d> sphere
    through air (slower than free fall), and so is the arrival speed of the adhesion
    number; without drag, free fall."""
    from analysis.model import drag

    rest, slowed = _prepared(), _prepared(air_drag="stokes", release_velocity_m_s=0.3)
    air = drag.load_air()
    t, v = drag.arrival(slowed.fill_height_m, slowed.mean_d_m, 2500.0, G, air, "stokes", 0.3)
    assert (slowed.fall_time_s, slowed.impact_speed_m_s) == (max(t, rest.fall_time_s), v)
    assert slowed.rest_fall_time_s > rest.rest_fall_time_s
    assert v < math.sqrt(0.09 + 2 * G * slowed.fill_height_m)
    assert rest.impact_speed_m_s == math.sqrt(2 * G * rest.fill_height_m)


def test_release_at_terminal_speeds(tmp_path):
    """--release-velocity terminal: each particle starts at its own terminal speed in the
    air (Stokes: ~ d^2), the clock is the column top's fall at the <d> sphere's, H / v_t
    (at least the free fall from rest),
    and Eq. 13 takes the largest speed; it needs a drag and no speed besides."""
    from analysis.model import drag

    s = _prepared(air_drag="stokes", release_terminal=True)
    air = drag.load_air()
    v_t = (2500.0 - air.density_kg_m3) * G * s.diameters_m ** 2 / (18 * air.viscosity_pa_s)
    np.testing.assert_allclose(s.release_speeds_m_s, v_t, rtol=1e-14)
    v_mean = (2500.0 - air.density_kg_m3) * G * s.mean_d_m ** 2 / (18 * air.viscosity_pa_s)
    # the arrival at v_t, or the free fall from rest where that is longer (the clock's floor)
    assert s.fall_time_s == pytest.approx(max(s.fill_height_m / v_mean, math.sqrt(2 * s.fill_height_m / G)),
                                          rel=1e-6)
    assert s.reference_impact_m_s == max(1.0, v_t.max() + math.sqrt(2 * G * s.fill_height_m))
    setup.write_data_file(tmp_path / "p.data", s)
    rows = (tmp_path / "p.data").read_text().split("\nVelocities\n\n")[1].splitlines()
    np.testing.assert_allclose([-float(r.split()[3]) for r in rows], v_t, rtol=1e-15)
    for over in (dict(release_terminal=True), dict(release_terminal=True, air_drag="stokes",
                                                   release_velocity_m_s=0.3)):
        with pytest.raises(ParameterError, match="release_velocity='terminal' needs an air drag"):
            small_config(**over).validate()
