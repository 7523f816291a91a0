"""The contact-adhesion sub-models of the plugin (laws/adhesion_jkr.h, adhesion_dmt.h) in
LAMMPS, two particles carried along a prescribed approach and retraction: against
LAMMPS's own GRANULAR package (pair_style granular jkr / dmt, the same E, nu, gamma, no
damping, no tangential force) and against the NumPy twins."""
from __future__ import annotations

import numpy as np
import pytest

from analysis.model import adhesion_jkr
from analysis.model import forces as F
from analysis.model.material import GLASS
from powderpack import two_body as tb
from powderpack.lammps_input import LawSettings, pair_style_command
from tests.helpers.laws import PAIRS

pytestmark = [pytest.mark.usefixtures("plugin"), pytest.mark.lammps]

E_STAR = GLASS.youngs_pa / (2 * (1 - GLASS.poisson ** 2))


def _native(style: str) -> str:
    return (f"pair_style granular\npair_coeff * * {style} {GLASS.youngs_pa:.17g} 0.0 {GLASS.poisson:.17g} "
            f"{GLASS.surface_energy_j_m2:.17g} tangential linear_nohistory 0.0 0.0 damping viscoelastic")


def _ours(adhesion: str) -> str:
    law = LawSettings(model="none", adhesion=adhesion, damping_time_s=0.0)
    return pair_style_command(GLASS, law) + "\npair_coeff * *"


def _lammps_pulloff_distance(r_eff):
    """LAMMPS's break-off distance of a jkr contact, (3 pi^2 gamma^2 R/(16 E*^2))^(1/3)
    (src/GRANULAR/gran_sub_mod_normal: it lies inside the end of the stable branch)."""
    return (3 * np.pi ** 2 * GLASS.surface_energy_j_m2 ** 2 * r_eff / (16 * E_STAR ** 2)) ** (1 / 3)


@pytest.mark.parametrize("d1,d2", PAIRS)
def test_classic_jkr_equals_native_lammps_jkr_on_approach_and_retraction(d1, d2):
    """Approach from a gap to an overlap of 2 a0^2/R, then retraction into tension to
    0.95 of the distance at which LAMMPS lets go: the two implementations agree to 1e-9
    relative at every point, tension included (the hysteresis: on the way in, no force
    at h > 0; on the way out, the contact holds there)."""
    r_eff = d1 * d2 / 4 / (d1 / 2 + d2 / 2)
    a0 = float(F.jkr_touch_radius(r_eff, GLASS))
    deepest = 2 * a0 ** 2 / r_eff
    stop = 0.95 * _lammps_pulloff_distance(r_eff)
    path = np.concatenate([np.linspace(stop, -deepest, 60), np.linspace(-deepest, stop, 61)[1:]])
    skin = 0.1 * min(d1, d2)
    h, ours = tb.prescribed_path_forces(d1, d2, path, GLASS, _ours("jkr"), skin)
    _, native = tb.prescribed_path_forces(d1, d2, path, GLASS, _native("jkr"), skin)
    np.testing.assert_allclose(ours, native, rtol=1e-9, atol=1e-9 * np.abs(native).max())
    approach = np.arange(len(path)) < 60
    assert np.all(ours[approach & (h > 0)] == 0)                          # no force before touch
    assert np.all(ours[~approach & (h > 0)] < 0)                          # held in tension
    # and both are the NumPy twin's branches
    twin = F.normal_force(h, d1 / 2, d2 / 2, "none", GLASS, adhesion="jkr", touching=~approach)
    np.testing.assert_allclose(ours, twin, rtol=1e-9, atol=1e-9 * np.abs(native).max())


@pytest.mark.parametrize("d1,d2", PAIRS)
def test_classic_jkr_lets_go_at_the_end_of_the_stable_branch(d1, d2):
    """Retracting on past LAMMPS's distance: our contact holds down to
    xi_c = -(3/4)(pi^2 w^2 R/E*^2)^(1/3), w = 2 gamma, where the force is -(5/3) pi gamma R,
    and not a step beyond."""
    r_eff = d1 * d2 / 4 / (d1 / 2 + d2 / 2)
    w = 2 * GLASS.surface_energy_j_m2
    xi_c = -0.75 * (np.pi ** 2 * w ** 2 * r_eff / E_STAR ** 2) ** (1 / 3)
    path = np.concatenate([[-1e-3 * r_eff], np.linspace(0, -xi_c * (1 - 1e-10), 40), [-xi_c * (1 + 1e-9)]])
    _, fn = tb.prescribed_path_forces(d1, d2, path, GLASS, _ours("jkr"), 0.1 * min(d1, d2))
    assert np.all(fn[1:-1] < 0)
    # a(xi) has a square-root end there: 1e-10 short of it, a is 1e-5 short of a_c
    assert fn[-2] == pytest.approx(-5 / 3 * np.pi * GLASS.surface_energy_j_m2 * r_eff, rel=1e-4)
    assert fn[-1] == 0


@pytest.mark.parametrize("d1,d2", PAIRS)
def test_dmt_equals_native_lammps_dmt(d1, d2):
    """DMT along an approach and retraction: LAMMPS's native dmt and ours agree to 1e-9;
    no hysteresis (the same force both ways) and the jump of 4 pi gamma R at touch."""
    r_eff = d1 * d2 / 4 / (d1 / 2 + d2 / 2)
    path = np.concatenate([np.geomspace(1e-9, 1e-12, 10), -np.geomspace(1e-13, 1e-3 * r_eff, 40)])
    path = np.concatenate([path, path[::-1]])
    skin = 0.1 * min(d1, d2)
    h, ours = tb.prescribed_path_forces(d1, d2, path, GLASS, _ours("dmt"), skin)
    _, native = tb.prescribed_path_forces(d1, d2, path, GLASS, _native("dmt"), skin)
    np.testing.assert_allclose(ours, native, rtol=1e-9, atol=1e-9 * np.abs(native).max())
    np.testing.assert_array_equal(ours, ours[::-1])
    fpo = 4 * np.pi * GLASS.surface_energy_j_m2 * r_eff
    assert np.all(ours[h > 0] == 0)
    assert ours[np.argmin(np.where(h < 0, -h, np.inf))] == pytest.approx(-fpo, rel=1e-3)


def test_pulloff_scale_of_the_cap_equals_numpy():
    """F_po/(pi gamma R) that the cap `pulloff` uses: the C++ golden section on the paper's
    JKR curve and the NumPy bounded minimisation agree to 1e-9; classic 3, DMT 4, none 0."""
    import ctypes

    from analysis.model import friction_cap
    from analysis.model.parameters import abi_vector
    from powderpack.engine import LAW_CAPI_PATH

    lib = ctypes.CDLL(str(LAW_CAPI_PATH))
    lib.pp_pulloff_scale.argtypes = [np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")]
    lib.pp_pulloff_scale.restype = ctypes.c_double
    for adhesion in ("jkr-paper", "jkr", "dmt", "none"):
        params = np.array(abi_vector(GLASS, LawSettings(adhesion=adhesion)), dtype=float)
        assert lib.pp_pulloff_scale(params) == pytest.approx(friction_cap.pulloff_scale(adhesion),
                                                             rel=1e-9, abs=0)


def test_classic_jkr_touching_flag_survives_a_restart(tmp_path):
    """A classic JKR contact held in tension (h > 0) goes through write_restart/read_restart
    with its touching flag (the fourth history slot): after the restart the pair still pulls,
    with the same force to 1e-12; a pair put there afresh feels nothing."""
    d = 4e-6
    r_eff = d / 4
    h_tension = 0.5 * _lammps_pulloff_distance(r_eff)
    restart = tmp_path / "held.restart"
    path = np.array([-1e-3 * r_eff, h_tension])
    _, before = tb.prescribed_path_forces(d, d, path, GLASS, _ours("jkr"), 0.1 * d)
    assert before[-1] < 0
    from powderpack.engine import new_lammps
    from powderpack.lammps_input import header

    def held_force(setup: str) -> float:
        lmp = new_lammps()
        try:
            lmp.commands_string(setup + "\ncomm_modify vel yes\nneighbor 4e-7 bin\ntimestep 1e-12\n"
                                "run 1\n")
            ids, f = lmp.numpy.extract_atom("id"), lmp.numpy.extract_atom("f")
            return -f[list(ids[:2]).index(1), 0]
        finally:
            lmp.close()

    half = 4 * d
    box = f"""{header("f f f", atom_modify="map array sort 0 0")}
region box block {-half} {half} {-half} {half} {-half} {half}
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {d + h_tension:.17g} 0 0 units box
set type 1 diameter {d:.17g}
set type 1 density {GLASS.density_kg_m3:.17g}
{_ours("jkr")}
"""
    lmp = new_lammps()
    try:
        lmp.commands_string(box + "comm_modify vel yes\nneighbor 4e-7 bin\ntimestep 1e-12\n"
                            f"set atom 2 x {d - 1e-3 * r_eff:.17g}\nrun 1\n"
                            f"set atom 2 x {d + h_tension:.17g}\nrun 1\nwrite_restart {restart}\n")
    finally:
        lmp.close()
    after = held_force(f"{header('f f f', atom_modify='map array sort 0 0')}\nread_restart {restart}\n"
                       f"{_ours('jkr')}")
    assert after == pytest.approx(before[-1], rel=1e-12)
    assert held_force(box) == 0


def _extract_range(lmp) -> float:
    import ctypes

    lib = lmp.lib
    lib.lammps_extract_pair.restype = ctypes.c_void_p
    lib.lammps_extract_pair.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    return ctypes.cast(lib.lammps_extract_pair(lmp.lmp, b"interaction_range"),
                       ctypes.POINTER(ctypes.c_double))[0]


@pytest.mark.parametrize("mat_changes,law", [
    ({}, dict(model="jkr+vdw")), ({}, dict(model="none")), ({}, dict(model="jkr")),
    ({}, dict(model="none", adhesion="jkr")), ({}, dict(model="jkr+vdw", adhesion="jkr")),
    ({"youngs_pa": 6.3e7, "d_max_m": 1e-9}, dict(model="jkr+vdw", adhesion="jkr")),
    ({}, dict(model="jkr+vdw", adhesion="dmt"))])
def test_interaction_range_rule_is_one_in_cpp_and_python(mat_changes, law):
    """The range the pair style uses (its extract "interaction_range", from the largest
    particle of the box) is powderpack.lammps_input.interaction_range_m's, to round-off:
    D_max with the Hamaker force, classic JKR's reach into tension where that is longer."""
    from powderpack.engine import new_lammps
    from powderpack.lammps_input import header, interaction_range_m

    mat = GLASS.replace(**mat_changes)
    settings = LawSettings(**law)
    d_large = 2e-5
    lmp = new_lammps()
    try:
        lmp.commands_string(f"""{header("f f f")}
region box block -1e-4 1e-4 -1e-4 1e-4 -1e-4 1e-4
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single 3e-5 0 0 units box
set atom 1 diameter 4e-6
set atom 2 diameter {d_large}
set type 1 density 2500
{pair_style_command(mat, settings)}
pair_coeff * *
comm_modify vel yes
neighbor 2e-6 bin
run 0
""")
        assert _extract_range(lmp) == pytest.approx(interaction_range_m(mat, settings, d_large),
                                                    rel=1e-12, abs=0)
    finally:
        lmp.close()


def _sliding_force(d, overlap, law: LawSettings):
    """(normal, tangential) force on particle 1 (N) of a pair held at ``overlap`` while
    particle 2 slides past at 5 m/s (no integrator: the pair stays where it is), after
    enough steps for the spring to reach the Coulomb cap."""
    from powderpack.engine import new_lammps
    from powderpack.lammps_input import header

    half = 4 * d
    lmp = new_lammps()
    try:
        lmp.commands_string(f"""{header("f f f", atom_modify="map array sort 0 0")}
region box block {-half} {half} {-half} {half} {-half} {half}
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {d - overlap:.17g} 0 0 units box
set type 1 diameter {d:.17g}
set type 1 density {GLASS.density_kg_m3:.17g}
{pair_style_command(GLASS, law)}
pair_coeff * *
comm_modify vel yes
neighbor {0.1 * d} bin
timestep 1e-12
velocity all set 0 0 0
set atom 2 vz 5.0
run 400
""")
        ids, f = lmp.numpy.extract_atom("id"), lmp.numpy.extract_atom("f")
        row = f[list(ids[:2]).index(1)]
        return -row[0], float(np.hypot(row[1], row[2]))
    finally:
        lmp.close()


@pytest.mark.parametrize("adhesion,reading", [("jkr", "pulloff"), ("dmt", "pulloff"),
                                              ("jkr-paper", "pulloff"), ("jkr", "ve"),
                                              ("jkr", "total")])
def test_sliding_contact_is_capped_by_the_chosen_reading(adhesion, reading):
    """A sliding adhered contact carries mu times the cap of analysis.model.friction_cap:
    for `pulloff` |F_ne + 2 F_po| with F_ne the NumPy twin's force without damping, for
    `ve` the elastic part, for `total` the net normal force (to 1e-9)."""
    from analysis.model import adhesion_dmt, friction_cap

    d = 4e-6
    r_eff = d / 4
    a0 = float(F.jkr_touch_radius(r_eff, GLASS))
    overlap = 0.2 * a0 ** 2 / r_eff
    law = LawSettings(model="none", adhesion=adhesion, friction_normal=reading)
    normal, tangential = _sliding_force(d, overlap, law)
    if adhesion == "jkr":
        elastic = float(adhesion_jkr.normal_force(overlap, r_eff, GLASS, touching=True))
        a = float(adhesion_jkr.contact_radius(overlap, r_eff, GLASS))
        viscoelastic = 4 * E_STAR * a ** 3 / (3 * r_eff)
    elif adhesion == "dmt":
        elastic = float(adhesion_dmt.normal_force(overlap, r_eff, GLASS))
        viscoelastic = elastic + float(adhesion_dmt.pulloff_force(r_eff, GLASS))
    else:
        elastic = float(F.normal_force(-overlap, d / 2, d / 2, "jkr", GLASS))
        viscoelastic = float(F.viscoelastic_normal_force(overlap, 0.0, r_eff, GLASS, 0.0))
    assert normal == pytest.approx(elastic, rel=1e-9)
    cap = float(friction_cap.cap_force(reading, viscoelastic, elastic, elastic, adhesion, r_eff, GLASS))
    assert tangential == pytest.approx(GLASS.friction * abs(cap), rel=1e-9)


def test_classic_jkr_without_hysteresis_lets_go_at_touch():
    """jkr_hysteresis off: the same total JKR force while the surfaces overlap (equal to the
    held law's, bit for bit, on the way in), none at h > 0 on the way out; the NumPy twin's
    loading branch (touching False) both ways."""
    d = 4e-6
    r_eff = d / 4
    a0 = float(F.jkr_touch_radius(r_eff, GLASS))
    path = np.concatenate([np.linspace(1e-10, -a0 ** 2 / r_eff, 30), np.linspace(-a0 ** 2 / r_eff, 1e-10, 30)])
    law = LawSettings(model="none", adhesion="jkr", jkr_hysteresis="off", damping_time_s=0.0)
    h, free = tb.prescribed_path_forces(d, d, path, GLASS, pair_style_command(GLASS, law) + "\npair_coeff * *",
                                        0.1 * d)
    _, held = tb.prescribed_path_forces(d, d, path, GLASS, _ours("jkr"), 0.1 * d)
    np.testing.assert_array_equal(free[:30], held[:30])
    assert np.all(free[h > 0] == 0) and np.any(held[30:][h[30:] > 0] < 0)
    twin = F.normal_force(h, d / 2, d / 2, "none", GLASS, adhesion="jkr", touching=False)
    np.testing.assert_allclose(free, twin, rtol=1e-9, atol=1e-9 * np.abs(free).max())
