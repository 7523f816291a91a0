"""The set-up of a deposition (powderpack.deposit.setup, and prepare with the capture check
off): sizes, box and placement, the softening, the time step and its guards, the time
limit, the configuration's defaults."""
from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.model import parameters as P
from analysis.sample import placement
from powderpack import deposit
from powderpack.deposit import setup
from tests.helpers.deposition import small_config


def test_setup_protocol():
    """Sizes, box and placement follow the protocol: Lx = Ly = 3.5 <d> here, Phi(0) = 0.2
    +- 0.02 in the filled column, no overlaps, all above the floor, seeded."""
    s = deposit.prepare(small_config(capture_check=False))
    n = len(s.diameters_m)
    assert 50 < n <= 300
    assert s.lx_m == pytest.approx(3.5 * s.mean_d_m)
    phi0 = (np.pi / 6 * s.diameters_m ** 3).sum() / (s.lx_m ** 2 * s.fill_height_m)
    assert abs(phi0 - 0.2) <= 0.02
    assert placement.check_no_overlaps(s.positions_m, s.diameters_m / 2, s.lx_m, s.lx_m) >= 0
    assert (s.positions_m[:, 2] - s.diameters_m / 2 >= 0).all()
    again = deposit.prepare(small_config(capture_check=False))
    np.testing.assert_array_equal(again.positions_m, s.positions_m)
    # quick softens Y by the automatic rule, the adhesion scaled by the default rule: the
    # smallest pair's adhesive overlap at rest stays <= 1 % of its diameter.  For i the
    # rule stops at its floor S = 1/1000; with gamma kept, at S = 1/200, where one step
    # more (1/500) would break the 1 %
    from analysis.model import collision
    from analysis.model.material import scaled_material
    from analysis.model.presets import MAX_OVERLAP_FRACTION, MAX_SOFTENING
    d = float(s.diameters_m.min())
    assert s.config.adhesion_scaling == "similar"
    assert s.material.youngs_pa == pytest.approx(63e9 / MAX_SOFTENING)
    assert s.material == scaled_material(s.config.material, 1 / MAX_SOFTENING, "similar")
    xi = float(collision.equilibrium_overlap(d / 2, d / 2, "jkr+vdw", s.material))
    assert xi <= MAX_OVERLAP_FRACTION * d
    assert deposit.auto_stiffness_scale(d, s.config.material, "none") == 1 / 200
    softer = scaled_material(s.config.material, 1 / 500, "none")
    assert float(collision.equilibrium_overlap(d / 2, d / 2, "jkr+vdw", softer)) > MAX_OVERLAP_FRACTION * d


def test_setup_takes_the_capture_step_it_is_given():
    """setup.prepare starts no LAMMPS: the capture check is the function passed in, called
    once for the smallest pair with jkr+vdw, and its step is used when it is the smaller;
    without one an adhesive configuration that asks for the check is refused."""
    calls = []

    def capture_step(d1_m, d2_m, mat, law, dt_start_s):
        calls.append((d1_m, d2_m, law.model, dt_start_s))
        return 0.5 * dt_start_s, []

    cfg = small_config(model="jkr")
    s = setup.prepare(cfg, capture_step=capture_step)
    d_small = float(s.diameters_m.min())
    assert calls == [(d_small, d_small, "jkr+vdw", min(s.dt_eq13_s, s.dt_damping_s))]
    assert s.dt_s == s.dt_capture_s == 0.5 * calls[0][3]
    with pytest.raises(ParameterError, match="capture_step"):
        setup.prepare(small_config(model="jkr"))
    assert setup.prepare(small_config(model="none")).dt_capture_s is None


def test_box_too_small_for_periodic_images(tmp_path):
    """A box narrower than 2 (d_max + range) would let two particles touch directly and
    through a periodic image (one history record per partner cannot hold both): refused
    before anything is written, naming the value and the smallest allowed box_factor."""
    with pytest.raises(ParameterError, match=r"box_factor=3: .* use box_factor >= 3\.\d\d"):
        deposit.run(small_config(box_factor=3.0), tmp_path / "tiny", progress=False)
    assert not (tmp_path / "tiny").exists()


def test_time_step_guard():
    """A step above T_col/20 of the smallest pair is refused unless forced."""
    s = deposit.prepare(small_config(capture_check=False, model="none"))
    with pytest.raises(ParameterError, match="T_col/20"):
        deposit.prepare(small_config(capture_check=False, model="none", dt_s=3 * s.dt_eq13_s))
    forced = deposit.prepare(small_config(capture_check=False, model="none", dt_s=3 * s.dt_eq13_s,
                                    force_dt=True))
    assert forced.dt_s == pytest.approx(3 * s.dt_eq13_s)


def test_time_limit_in_fall_times():
    """The default limit is the preset's: 5 fall times of the column top for quick, 20 for
    paper; --time-limit-falls F makes it F fall times of the same column, and a limit in
    both seconds and fall times is refused, naming both values."""
    s = deposit.prepare(small_config(capture_check=False, model="none"))
    assert deposit.effective_time_limit_s(s.config, s) == pytest.approx(5.0 * s.fall_time_s, rel=1e-12)
    assert deposit.PRESETS["paper"].time_limit_falls == 20.0
    four = deposit.prepare(small_config(capture_check=False, model="none", time_limit_falls=4.0))
    assert four.fall_time_s == s.fall_time_s
    assert deposit.effective_time_limit_s(four.config, four) == pytest.approx(4.0 * s.fall_time_s, rel=1e-12)
    sec = deposit.prepare(small_config(capture_check=False, model="none", time_limit_s=1e-3))
    assert deposit.effective_time_limit_s(sec.config, sec) == 1e-3
    with pytest.raises(ParameterError, match=r"time_limit_s=0.001 and time_limit_falls=4.0"):
        small_config(time_limit_s=1e-3, time_limit_falls=4.0).validate()
    with pytest.raises(ParameterError, match=r"time_limit_falls=-1"):
        small_config(time_limit_falls=-1.0).validate()


def test_damping_bound_sets_the_step_of_sample_a():
    """The time step is the smallest of Eq. 13, the capture check and the damping bound
    (analysis.model.collision.damping_limited_dt).  For sample a at the quick stiffness (Y/100,
    adhesion scaled, 1.05 um fines) the damping bound is 1.38x below Eq. 13 and sets dt (2.06x
    at Y/20 with gamma kept); for sample i it is 50x above and Eq. 13 sets dt.  A user's
    --dt-s is taken as given."""
    a = deposit.prepare(deposit.RunConfig(sample="a", model="jkr+vdw", preset="quick",
                                          capture_check=False))
    assert a.preset.stiffness_scale == 0.01
    assert a.dt_eq13_s / a.dt_damping_s == pytest.approx(1.38, abs=0.02)
    assert a.dt_s == a.dt_damping_s
    kept = deposit.prepare(deposit.RunConfig(sample="a", model="jkr+vdw", preset="quick",
                                             capture_check=False, adhesion_scaling="none"))
    assert kept.dt_eq13_s / kept.dt_damping_s == pytest.approx(2.06, abs=0.02)
    i = deposit.prepare(small_config(capture_check=False))
    assert i.dt_damping_s / i.dt_eq13_s > 40 and i.dt_s == i.dt_eq13_s
    given = deposit.prepare(deposit.RunConfig(sample="a", model="jkr+vdw", preset="quick",
                                              capture_check=False, dt_s=2e-10))
    assert given.dt_s == 2e-10


def test_run_config_defaults_are_the_table_defaults():
    """powderpack.deposit.RunConfig names the switches again; its defaults are the default
    variant's (the switches a variant sets) or the table's (the model)."""
    from analysis.model.variants import DEFAULT_VARIANT, VARIANTS
    from powderpack.deposit import RunConfig

    cfg, variant = RunConfig(), VARIANTS[DEFAULT_VARIANT].switches()
    for p in P.SWITCHES:
        assert getattr(cfg, p.attribute) == variant.get(p.name, p.default)
