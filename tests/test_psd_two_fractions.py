"""Sample f as a blend of two fractions (analysis.sample.psd.fit_two_fractions)."""
import math

import numpy as np
import pytest

from analysis.sample import psd

UM = 1e-6
F = {"d1": 2.87, "d50": 24.47, "d99": 44.94, "mean": 27.21}    # data/samples.csv, um


def test_sample_f_meets_all_four_published_numbers():
    """The reconstruction of f meets d1, d50, d99 and <d> within 1e-6 (the inverse is
    tabulated on a 20001-node log grid); a single log-S_B misses d50 by 5.6 % and <d> by
    7 %, so reconstruct() takes the blend."""
    f = psd.reconstruct("f", d_cut_m=0.0)
    assert f.family.startswith("two fractions")
    got = np.append(f.quantile([0.01, 0.5, 0.99]), f.mean_d_m) / UM
    np.testing.assert_allclose(got, [F["d1"], F["d50"], F["d99"], F["mean"]], rtol=1e-6)
    single = psd.fit_psd(*(F[k] * UM for k in ("d1", "d50", "d99", "mean")))
    assert abs(single.mean_d_m / (F["mean"] * UM) - 1) > 0.05


def test_the_blend_is_two_fractions_with_a_gap():
    """2.0 % fines centred on d1 (so Q3(d1) = 1 %: half of them lie below it), a coarse
    fraction from about 20 um, and no mass between the two (6.1-20.3 um); the coarse q3 is
    U-shaped in ln d (delta < 1/sqrt(2)), as the single fits of the other samples are."""
    f = psd.reconstruct("f", d_cut_m=0.0)
    p = f.params
    assert p["fines_weight"] == pytest.approx(0.02, rel=1e-6)
    assert p["fines_d_max_m"] < p["coarse_d_min_m"]
    assert 19e-6 < p["coarse_d_min_m"] < 22e-6 and p["coarse_d_max_m"] < 1.05 * F["d99"] * UM
    assert p["coarse_delta"] < 1 / math.sqrt(2)
    gap = np.geomspace(1.01 * p["fines_d_max_m"], 0.99 * p["coarse_d_min_m"], 5)
    assert np.all(f.q3(gap) == 0)
    assert f.Q3(F["d1"] * UM) == pytest.approx(0.01, abs=1e-9)


def test_drawn_particles_of_f_follow_the_blend():
    """Mass fraction of 40,000 drawn particles (truncated at d1) below d50: (0.5 - 0.01) /
    0.99 = 0.4949 within 0.01 (a few sampling standard errors of the coarse masses)."""
    f = psd.reconstruct("f")
    d = psd.sample_diameters(f, n_particles=40000, rng=1)
    mass = d ** 3
    assert mass[d < F["d50"] * UM].sum() / mass.sum() == pytest.approx(0.49 / 0.99, abs=0.01)
    assert d.min() >= F["d1"] * UM * (1 - 1e-12)


def test_the_other_samples_keep_their_single_fit():
    """Only f needs the blend: a-e and g-i are met by one log-S_B (machine precision)."""
    for sample in "abcdeghi":
        assert psd.reconstruct(sample).family == "log-Johnson-SB", sample
