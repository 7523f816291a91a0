"""The initial random placement (analysis.sample.placement): valid, at the asked fraction,
reproducible, refused when impossible; the overlap check against brute force."""
from __future__ import annotations

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.sample.packing import sphere_slab_volume
from analysis.sample.placement import check_no_overlaps, random_placement
from analysis.sample.psd import reconstruct, sample_diameters


def bed_diameters(sample, n_d_lateral, n_d_height, seed=3):
    psd = reconstruct(sample)
    md = psd.published["mean_d_m"]
    L = n_d_lateral * md
    V = 0.5 * L * L * n_d_height * md
    return sample_diameters(psd, total_solid_volume_m3=V, rng=seed), L


@pytest.mark.parametrize("sample", ["c", "f"])
def test_random_placement_valid(sample):
    d, L = bed_diameters(sample, 5, 6)
    pos, H = random_placement(d, L, L, phi0=0.2, rng=11)
    R = d / 2
    assert check_no_overlaps(pos, R, L, L) >= 0.0
    assert np.all(pos[:, 2] - R >= 0.0) and np.all(pos[:, 2] + R <= H * (1 + 1e-12))
    assert np.all((pos[:, :2] >= 0) & (pos[:, :2] < L))
    # solid fraction of the filled slab (0, H): every sphere is inside it
    phi = np.sum(sphere_slab_volume(pos[:, 2], R, 0.0, H)) / (L * L * H)
    assert abs(phi - 0.2) < 0.02
    assert phi == pytest.approx(0.2, rel=1e-9)


def test_random_placement_reproducible_and_floor():
    d, L = bed_diameters("i", 5, 5)
    p1, h1 = random_placement(d, L, L, rng=5)
    p2, h2 = random_placement(d, L, L, rng=5)
    p3, _ = random_placement(d, L, L, rng=6)
    np.testing.assert_array_equal(p1, p2)
    assert h1 == h2 and not np.array_equal(p1, p3)
    p4, _ = random_placement(d, L, L, rng=5, z_floor_m=1e-3)
    np.testing.assert_allclose(p4[:, 2] - 1e-3, p1[:, 2], atol=1e-15)


def test_random_placement_impossible():
    d = np.full(400, 1e-5)
    L = 10e-5
    with pytest.raises(ParameterError, match="phi0"):
        random_placement(d, L, L, phi0=0.6, rng=0)
    # equal spheres jam near 0.38 (less between walls): 0.42 must fail, by attempts
    with pytest.raises(ParameterError, match="phi0"):
        random_placement(d, L, L, phi0=0.42, rng=0, max_attempts=100)
    with pytest.raises(ParameterError, match="lx_m"):
        random_placement(d, 0.5e-5, L, rng=0)


def test_check_no_overlaps_against_brute_force():
    rng = np.random.default_rng(4)
    n, L = 150, 1.0
    pos = rng.random((n, 3)) * [L, L, 0.5]
    rad = np.exp(rng.uniform(np.log(0.005), np.log(0.05), n))
    diff = pos[:, None, :] - pos[None, :, :]
    diff[..., :2] -= L * np.round(diff[..., :2] / L)  # minimum image in x, y
    gap = np.linalg.norm(diff, axis=-1) - rad[:, None] - rad[None, :]
    np.fill_diagonal(gap, np.inf)
    assert check_no_overlaps(pos, rad, L, L) == pytest.approx(gap.min(), rel=1e-12)
    # a pair touching across the periodic x face: gap 0
    two = np.array([[0.01, 0.5, 0.5], [0.97, 0.5, 0.5]])
    assert check_no_overlaps(two, np.array([0.01, 0.03]), L, L) == pytest.approx(0, abs=1e-12)
