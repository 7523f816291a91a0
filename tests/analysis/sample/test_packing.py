"""Tests of the packing-fraction estimators (Eq. 11 and exact slab), LAMMPS dump reading,
and a bed's particles in flight, contact network, floor contacts and lift
(analysis.sample.packing).

Every physical assertion states its reference value and why the tolerance is what it is.
"""
from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.errors import ParameterError
from analysis.sample.packing import (packing_fraction, packing_fraction_exact, phi_of_dump,
                                     read_lammps_dump, sphere_slab_volume)
from tests.helpers.beds import PI6, bed_with_visitors, sc_lattice, write_dump


# ---------------------------------------------------------------------------
# Eq. 11 and the exact slab on a simple cubic lattice
# ---------------------------------------------------------------------------
def test_eq11_simple_cubic_whole_layers():
    # 10 layers, z_max = 10 a; window (0.3, 0.7) -> (3a, 7a) holds the layers with
    # centres 3.5a ... 6.5a: 4 layers of 16 spheres, solid fraction exactly pi/6.
    pos, rad, L = sc_lattice()
    a = 2 * rad[0]
    r = packing_fraction(pos, rad, L, L)
    assert r["z_max_m"] == pytest.approx(10 * a, rel=1e-12)
    assert (r["h_lower_m"], r["h_upper_m"]) == pytest.approx((3 * a, 7 * a), rel=1e-12)
    assert r["n_in_window"] == 4 * 16
    assert abs(r["phi_mean"] - PI6) < 1e-3
    assert r["phi_total"] == pytest.approx(PI6, rel=1e-12)
    # 2 x 2 sub-boxes of 2 x 2 columns each: identical -> std 0
    assert r["phi_boxes"].shape == (2, 2)
    np.testing.assert_allclose(r["phi_boxes"], PI6, rtol=1e-12)
    assert r["phi_std"] == pytest.approx(0.0, abs=1e-12)


def test_eq11_single_layer_and_empty_window():
    pos, rad, L = sc_lattice()
    a = 2 * rad[0]
    # window (3.2a, 3.8a) holds only the layer at 3.5a: areal solid volume (pi/6) a per
    # unit area divided by the window height 0.6 a -> phi = (pi/6)/0.6 = 0.8727
    one = packing_fraction(pos, rad, L, L, window=(0.32, 0.38))
    assert one["n_in_window"] == 16
    assert one["phi_mean"] == pytest.approx(PI6 / 0.6, rel=1e-9)
    # window (3.1a, 3.4a) holds no centre -> 0
    none = packing_fraction(pos, rad, L, L, window=(0.31, 0.34))
    assert none["n_in_window"] == 0 and none["phi_mean"] == 0.0
    # the exact slab version of the single-layer window: spherical segment |t| < 0.3a of
    # a sphere of radius 0.5a per a^2 column, divided by 0.6 a
    ex = packing_fraction_exact(pos, rad, L, L, window=(0.32, 0.38))
    R, h = a / 2, 0.3 * a
    expected = math.pi * (R**2 * 2 * h - 2 * h**3 / 3) / (a * a * 0.6 * a)
    assert ex["phi_mean"] == pytest.approx(expected, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(start=st.floats(0.0, 0.5), k=st.integers(1, 5))
def test_exact_slab_simple_cubic_any_offset(start, k):
    # the z-profile of a stack of whole touching layers is periodic with the lattice
    # spacing a, so any slab inside the stack whose height is k a holds exactly pi/6,
    # wherever it starts (z_max = 10 a, so window heights k/10 are multiples of a)
    pos, rad, L = sc_lattice()
    r = packing_fraction_exact(pos, rad, L, L, window=(start, start + k / 10))
    assert r["phi_total"] == pytest.approx(PI6, rel=1e-9)
    assert r["phi_mean"] == pytest.approx(PI6, rel=1e-9)


def test_periodic_wrap_floor_shift_and_box_std():
    pos, rad, L = sc_lattice()
    a = 2 * rad[0]
    ref = packing_fraction(pos, rad, L, L)
    # lateral shift by whole lattice spacings, partly to negative x: same sub-box contents
    shifted = pos + np.array([-3 * a, 5 * a, 0.0])
    np.testing.assert_allclose(packing_fraction(shifted, rad, L, L)["phi_boxes"],
                               ref["phi_boxes"], rtol=1e-12)
    # raising bed and floor together changes nothing
    z0 = 7e-5
    up = packing_fraction(pos + [0, 0, z0], rad, L, L, z_floor_m=z0)
    assert up["phi_mean"] == pytest.approx(ref["phi_mean"], rel=1e-12)
    assert up["h_lower_m"] == pytest.approx(ref["h_lower_m"] + z0, rel=1e-12)
    # empty sub-box (0, 0) in the window: boxes (0, p, p, p), p = pi/6 -> mean 3p/4,
    # sample std (ddof=1) p * std([0, 1, 1, 1], ddof=1) = p / 2
    keep = ~((pos[:, 0] < L / 2) & (pos[:, 1] < L / 2) & (pos[:, 2] > 3 * a)
             & (pos[:, 2] < 7 * a))
    r = packing_fraction(pos[keep], rad[keep], L, L)
    assert r["phi_boxes"][0, 0] == 0.0
    assert r["phi_mean"] == pytest.approx(0.75 * PI6, rel=1e-12)
    assert r["phi_std"] == pytest.approx(0.5 * PI6, rel=1e-12)


def test_sphere_slab_volume_limits():
    R = 1.0
    assert sphere_slab_volume([0.0], [R], -2, 2)[0] == pytest.approx(4 / 3 * math.pi)
    assert sphere_slab_volume([0.0], [R], 0, 2)[0] == pytest.approx(2 / 3 * math.pi)
    assert sphere_slab_volume([5.0], [R], 0, 2)[0] == 0.0


def test_bad_packing_input():
    pos, rad, L = sc_lattice(m=2, layers=2)
    for kw in ({"window": (0.7, 0.3)}, {"n_sub": 0}):
        with pytest.raises(ParameterError):
            packing_fraction(pos, rad, L, L, **kw)
    with pytest.raises(ParameterError):
        packing_fraction(np.zeros((0, 3)), np.zeros(0), L, L)


# ---------------------------------------------------------------------------
# LAMMPS dump
# ---------------------------------------------------------------------------
def test_read_dump_last_complete_frame_any_column_order(tmp_path):
    pos, rad, L = sc_lattice()
    rng = np.random.default_rng(0)
    perm = rng.permutation(len(rad))
    ids = np.arange(1, len(rad) + 1)
    box = [(0.0, L), (0.0, L), (0.0, 1e-3)]
    f = tmp_path / "bed.dump"
    write_dump(f, pos + 1e-6, rad, 100, box)  # older frame, shifted
    # final frame written in shuffled atom order
    write_dump(f, pos[perm], rad[perm], 2000, box, mode="a", ids=ids[perm])
    # a third frame still being written (5 of 160 atom lines): must be skipped
    write_dump(f, pos, rad, 3000, box, mode="a", n_write=5)
    fr = read_lammps_dump(f)
    assert fr["step"] == 2000
    np.testing.assert_array_equal(fr["ids"], ids)
    np.testing.assert_allclose(fr["positions"], pos, rtol=1e-15)
    assert fr["box"]["lx"] == pytest.approx(L)
    res = phi_of_dump(f)
    assert res["eq11"]["phi_mean"] == pytest.approx(PI6, rel=1e-12)
    assert res["exact"]["phi_mean"] == pytest.approx(PI6, rel=1e-9)


def test_read_dump_errors(tmp_path):
    bad = tmp_path / "x.dump"
    bad.write_text("hello\n")
    with pytest.raises(ParameterError, match="x.dump"):
        read_lammps_dump(bad)
    pos, rad, L = sc_lattice(m=2, layers=1)
    write_dump(bad, pos, rad, 0, [(0, L)] * 3, cols=("id", "x", "y", "z"))
    with pytest.raises(ParameterError, match="radius"):
        read_lammps_dump(bad)


# ---------------------------------------------------------------------------
# the bed: particles in flight, contacts, the floor, the lift
# ---------------------------------------------------------------------------
def test_airborne_only_the_particle_in_flight(monkeypatch):
    from analysis.sample import packing
    from analysis.sample.packing import airborne_mask

    pos, rad, L, hollow = bed_with_visitors()
    mask = airborne_mask(pos, rad, L, L)
    # indices: layer 0-15, then A 16, B 17, C 18, D 19, E 20.  Only B flies: A, D, E rest on the layer (E through the periodic
    # corner), C is a rattler caged under D, the layer touches the floor and itself
    assert np.flatnonzero(mask).tolist() == [17]
    # lifted by 1 % of R, the resting sphere A touches nothing and has nothing above it
    lifted = pos.copy()
    lifted[16, 2] += 0.01 * 1e-5
    assert np.flatnonzero(airborne_mask(lifted, rad, L, L)).tolist() == [16, 17]
    # a shift of the whole bed by a period changes nothing (minimum image in x, y)
    assert np.array_equal(airborne_mask(pos + np.array([L, -3 * L, 0.0]), rad, L, L), mask)
    # without SciPy (YADE's Python) the all-pairs searches give the same mask, in chunks
    # of 4 rows (the bed's 21 spheres span several chunks) and of the default size
    monkeypatch.setitem(sys.modules, "scipy.spatial", None)
    for chunk in (4, 512):
        monkeypatch.setattr(packing, "_FALLBACK_CHUNK", chunk)
        assert np.array_equal(airborne_mask(pos, rad, L, L), mask)
        assert np.array_equal(airborne_mask(lifted, rad, L, L), np.isin(np.arange(rad.size), [16, 17]))


def test_airborne_a_cluster_in_flight(monkeypatch):
    """A doublet that formed in flight (two adhered spheres touching each other, nothing
    else) is airborne: touching each other does not make them part of the bed, so they do
    not set z_max.  Resting on the bed it is part of the bed's cluster, and the caged
    rattler C stays in the bed."""
    from analysis.sample import packing
    from analysis.sample.packing import airborne_mask

    R = 1e-5
    pos, rad, L, hollow = bed_with_visitors(R)
    doublet = np.array([[2 * R, 6 * R, 14 * R], [2 * R, 6 * R, 16 * R]])    # centres 2 R apart
    flying = np.vstack([pos, doublet])
    both = np.concatenate([rad, [R, R]])
    assert np.flatnonzero(airborne_mask(flying, both, L, L)).tolist() == [17, 21, 22]
    # lowered onto A (A at (2R, 2R, hollow); the doublet's lower sphere straight above it)
    landed = np.vstack([pos, np.array([[2 * R, 2 * R, hollow + 2 * R], [2 * R, 2 * R, hollow + 4 * R]])])
    assert np.flatnonzero(airborne_mask(landed, both, L, L)).tolist() == [17]
    monkeypatch.setitem(sys.modules, "scipy.spatial", None)
    assert np.flatnonzero(airborne_mask(flying, both, L, L)).tolist() == [17, 21, 22]


def test_contact_network_and_its_changes(monkeypatch):
    """The contact network of the bed with visitors: the periodic 4 x 4 layer has 32
    side-by-side contacts, A, D and E rest on 4 spheres each, C and B touch nothing: 44.
    A rigid motion of the whole bed (a hop and a slide across the periodic boundary)
    changes no contact; lifting A by 1 % of R breaks its 4."""
    from analysis.sample.packing import bed_packing, contact_changes, contact_pairs

    R = 1e-5
    pos, rad, L, hollow = bed_with_visitors(R)
    net = contact_pairs(pos, rad, L, L)
    assert net.shape == (44, 2) and np.all(net[:, 0] < net[:, 1])
    assert np.array_equal(net, np.unique(net, axis=0))    # lexicographic rows, no repeats
    # A, at (2R, 2R), rests on the four layer spheres at x, y in {R, 3R}
    assert sorted(net[net[:, 1] == 16, 0].tolist()) == [0, 1, 4, 5]
    bed = bed_packing(pos, rad, L, L, with_contacts=True)
    assert bed["n_contacts"] == 44 and np.array_equal(bed["contact_pairs"], net)
    assert "contact_pairs" not in bed_packing(pos, rad, L, L)
    moved = pos + np.array([0.3 * R, 7.1 * R - L, 0.5 * R])
    assert contact_changes(net, contact_pairs(moved, rad, L, L)) == 0
    lifted = pos.copy()
    lifted[16, 2] += 0.01 * R
    assert contact_changes(net, contact_pairs(lifted, rad, L, L)) == 4
    assert contact_changes(net, net[:0]) == 44
    # without SciPy (YADE's Python) the same network, all pairs
    monkeypatch.setitem(sys.modules, "scipy.spatial", None)
    assert np.array_equal(contact_pairs(moved, rad, L, L), net)


def test_bed_packing_leaves_out_particles_in_flight(tmp_path):
    from analysis.sample.packing import bed_packing

    R = 1e-5
    pos, rad, L, hollow = bed_with_visitors(R)
    bed = bed_packing(pos, rad, L, L)
    every = bed_packing(pos, rad, L, L, exclude_airborne=False)
    assert bed["n_airborne"] == 1 and every["n_airborne"] == 0
    # z_max: the top of the highest resting sphere, not of B at 10 R (Eq. 11's window)
    assert bed["eq11"]["z_max_m"] == pytest.approx(hollow + R, rel=1e-12)
    assert every["eq11"]["z_max_m"] == pytest.approx(11 * R, rel=1e-12)
    assert bed["z_top_all_m"] == pytest.approx(11 * R, rel=1e-12)
    f = tmp_path / "bed.dump"
    write_dump(f, pos, rad, 5, [(0.0, L), (0.0, L), (0.0, 1e-3)])
    assert phi_of_dump(f)["eq11"]["z_max_m"] == pytest.approx(hollow + R, rel=1e-12)
    assert phi_of_dump(f, exclude_airborne=False)["n_airborne"] == 0


def test_floor_contacts_count_the_layer_on_the_floor():
    from analysis.sample.packing import bed_packing, floor_contacts

    R = 1e-5
    pos, rad, L, hollow = bed_with_visitors(R)
    # the 16 layer spheres touch the floor; C (r = 0.2 R at z = R) floats 0.8 R above it,
    # A, B, D, E are a layer higher
    assert np.flatnonzero(floor_contacts(pos, rad)).tolist() == list(range(16))
    assert bed_packing(pos, rad, L, L)["n_floor_contacts"] == 16
    # the tolerance is 1e-3 R: a gap of 0.5e-3 R still touches, 2e-3 R does not
    for lift, n in ((0.5e-3, 16), (2e-3, 0)):
        up = pos + np.array([0.0, 0.0, lift * R])
        assert floor_contacts(up, rad).sum() == n
    # a floor raised to z_floor is the same bed shifted
    assert floor_contacts(pos + np.array([0, 0, 3e-6]), rad, z_floor_m=3e-6).sum() == 16


def test_bed_lift_measures_a_hopping_cake_from_its_own_bottom(monkeypatch):
    """A rigid cake caught in mid-hop (sample a, docs/notes/2026-12-17-hopping-cake.md) has the packing it has at rest:
    Eq. 11 in the bed's frame must not depend on how high it hovers."""
    from analysis.sample.packing import bed_lift, bed_packing

    R = 1e-5
    pos, rad, L, hollow = bed_with_visitors(R)
    rest = bed_packing(pos, rad, L, L)
    assert bed_lift(pos, rad, L, L) == 0.0 and rest["bed_lift_m"] == 0.0
    # the whole bed 0.3 R up, and a fine (r = 0.05 R) rolling on the floor under it,
    # touching nothing else (its top at 0.1 R, the cake's bottom at 0.3 R)
    up = np.vstack([pos + np.array([0.0, 0.0, 0.3 * R]), [[1.0 * R, 2.0 * R, 0.05 * R]]])
    rad_up = np.concatenate([rad, [0.05 * R]])
    assert bed_lift(up, rad_up, L, L) == pytest.approx(0.3 * R, rel=1e-9)
    hop = bed_packing(up, rad_up, L, L)
    assert hop["bed_lift_m"] == pytest.approx(0.3 * R, rel=1e-9)
    assert hop["n_floor_contacts"] == 1    # the fine; the cake touches nothing
    for key in ("eq11", "exact"):
        assert hop[key]["phi_mean"] == pytest.approx(rest[key]["phi_mean"], rel=1e-12)
        assert hop[key]["z_max_m"] == pytest.approx(rest[key]["z_max_m"], rel=1e-12)
    assert hop["z_top_all_m"] == pytest.approx(rest["z_top_all_m"] + 0.3 * R, rel=1e-12)
    # from the floor, the window of the hovering cake is 0.3 R higher: z_max moves by it
    floor = bed_packing(up, rad_up, L, L, bed_frame=False)
    assert floor["bed_lift_m"] == 0.0
    assert floor["eq11"]["z_max_m"] == pytest.approx(rest["eq11"]["z_max_m"] + 0.3 * R, rel=1e-12)
    # without SciPy (YADE's Python) the same contacts, all pairs
    monkeypatch.setitem(sys.modules, "scipy.spatial", None)
    assert bed_lift(up, rad_up, L, L) == pytest.approx(0.3 * R, rel=1e-9)
