"""YADE as an independent engine: yade_scripts/ against our physics.

The tests that start YADE are skipped when `yade` is not on PATH; `make yade` installs
it, and CI (.ci/run) does so before `make test`, so there none is skipped.  The pure
pieces of yade_scripts/ppyade.py (data-file reader, dump writer, restitution <-> damping
ratio) need only NumPy and always run.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from analysis.model.material import GLASS
from analysis.paths import REPO_ROOT
from analysis.sample import packing
from powderpack import deposit

sys.path.insert(0, str(REPO_ROOT / "yade_scripts"))
import ppyade  # noqa: E402

YADE = shutil.which("yade")
YADE_BATCH = shutil.which("yade-batch")
needs_yade = pytest.mark.skipif(
    YADE is None, reason="yade is not installed: `make yade` installs Debian's yade 2023.02a "
                         "(as .ci/run does)")
POWDERPACK = [sys.executable, "-m", "powderpack.cli"]
SCRIPTS = REPO_ROOT / "yade_scripts"
# the small deposition of the YADE tests: 189 particles of sample i, seed 3, in a 4 <d>
# box (YADE's periodic cell must be more than twice the largest sphere, 1.6 <d> here),
# bed 2.5 <d>, at Y/10^4 so that dt is 63 ns.  Not softer: at Y/10^5 (overlaps 4.6 times
# deeper, dt 2.5 times longer) one of three YADE depositions of these particles stops on a
# floor contact that is not along z, a sphere on a seam of the floor boxes.
SMALL = ["--sample", "i", "--seed", "3", "--box-factor", "4", "--bed-depth-factor", "2.5",
         "--stiffness-scale", "1e-4"]
SMALL_CONFIG = {"sample": "i", "seed": 3, "box_factor": 4.0, "bed_depth_factor": 2.5,
                "stiffness_scale": 1e-4}


def yade(*args, env=None, timeout=600):
    """Run a YADE script (one thread, nice 10); returns the completed process."""
    return subprocess.run(["nice", "-n", "10", YADE, "-j1", "-n", "-x", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, cwd=REPO_ROOT,
                          env=dict(os.environ, **(env or {})))


def result_line(proc) -> dict:
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[len("RESULT "):])
    raise AssertionError(f"no RESULT line:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")


# ----------------------------------------------------- without YADE ----

@pytest.mark.slow
def test_damping_ratio_matches_thornton_fit():
    """beta_n from our solution of YADE's damped-Hertz ODE agrees with the fit of
    Thornton et al. (2013, Eqs. B6-B7) that YADE itself uses for `en`, to 0.2 % over
    e = 0.3-0.9, where that fit is accurate; and e(beta_n) returns e to 1e-5."""
    h = [-6.918798, -16.41105, 146.8049, -796.4559, 2928.711, -7206.864, 11494.29,
         -11342.18, 6276.757, -1489.915]
    es = (0.3, 0.5, 0.7, 0.9)
    betas = [ppyade.beta_for_restitution(e) for e in es]
    for e, beta in zip(es, betas):
        alpha = sum(c * e ** (k + 1) for k, c in enumerate(h))
        thornton = math.sqrt(1.0 / (1.0 - (1.0 + e) ** 2 * math.exp(alpha)) - 1.0)
        assert beta == pytest.approx(thornton, rel=2e-3)
    np.testing.assert_allclose(ppyade.restitution_of_beta(betas, h=2.5e-4), es, rtol=0, atol=1e-5)


def test_damping_ratios_match_our_tangential_damping():
    """Ours: the tangential damping coefficient A_t sqrt(R xi) equals the normal one
    (3/2) A_n rho_el sqrt(xi).  YADE's are 2 beta sqrt(m k); with beta_s / beta_n =
    sqrt(k_n / k_s) they are equal too (k_n = 3/2 kno sqrt(xi), k_s = kso sqrt(xi))."""
    nu = GLASS.poisson
    estar, gstar = GLASS.youngs_pa / (2 * (1 - nu ** 2)), GLASS.youngs_pa / (2 * (1 + nu)) / (2 * (2 - nu))
    kn, ks = 1.5 * 4 / 3 * estar, 8 * gstar
    assert ppyade.shear_beta_factor(nu) == pytest.approx(math.sqrt(kn / ks), rel=1e-12)


def test_floor_youngs_gives_our_floor_stiffness():
    """YADE's box-sphere contact has R_eff = R/2 (refR1 = refR2 = R); with the floor's E
    raised to Y/(sqrt 2 - 1), its E* sqrt(R_eff) equals our floor's E* sqrt(R) (R2 -> oo)."""
    y, nu = 1e9, 0.24
    yf = ppyade.floor_youngs(y)
    estar_yade = y * yf / ((1 - nu ** 2) * yf + (1 - nu ** 2) * y)
    assert estar_yade * math.sqrt(0.5) == pytest.approx(y / (2 * (1 - nu ** 2)), rel=1e-12)


@pytest.fixture(scope="module")
def small_particles(tmp_path_factory):
    """`powderpack particles` of the small deposition (SMALL): particles.data + params.json."""
    out = tmp_path_factory.mktemp("small") / "particles"
    subprocess.run(POWDERPACK + ["particles", *SMALL, "--out", str(out)],
                   check=True, cwd=REPO_ROOT, capture_output=True)
    return out


@pytest.mark.lammps
def test_particles_are_those_of_the_lammps_run(small_particles, tmp_path):
    """`powderpack particles` writes, character for character, the particles.data that
    `powderpack run` starts from with the same options (a run to 10 us, one check
    interval of 735 steps, builds it), and params.json carries that run's dt, Y, fall
    time, box, N and e; ppyade reads back the sizes and positions of deposit.prepare."""
    run = tmp_path / "run"
    subprocess.run(POWDERPACK + ["run", *SMALL, "--model", "none", "--time-limit-s", "1e-5",
                                 "--out", str(run), "--no-progress"],
                   check=True, cwd=REPO_ROOT, capture_output=True, timeout=300)
    assert (small_particles / "particles.data").read_text() == (run / "particles.data").read_text()
    params = json.loads((small_particles / "params.json").read_text())
    lammps = json.loads((run / "result.json").read_text())
    for key in ("dt_s", "youngs_pa", "fall_time_s", "box_lx_m", "n_particles", "restitution"):
        assert params[key] == lammps[key], key
    data = ppyade.read_data_file(small_particles / "particles.data")
    s = deposit.prepare(deposit.RunConfig(model="none", **SMALL_CONFIG))
    np.testing.assert_array_equal(data["diameters"], s.diameters_m)
    np.testing.assert_array_equal(data["positions"], s.positions_m)
    assert data["lx"] == s.lx_m


def test_dump_is_measured_as_a_lammps_dump(tmp_path):
    """ppyade.write_dump is read by analysis.sample.packing like a LAMMPS dump: same particles,
    same Eq. 11 of the bed as measuring the arrays directly."""
    rng = np.random.default_rng(0)
    n, lx = 200, 1e-4
    pos = rng.uniform(0, lx, (n, 3))
    rad = rng.uniform(2e-6, 5e-6, n)
    vel = rng.normal(size=(n, 3))
    f = tmp_path / "final.dump"
    ppyade.write_dump(f, 7, lx, lx, lx, np.arange(1, n + 1), rad, pos, vel)
    frame = packing.read_lammps_dump(f)
    np.testing.assert_array_equal(frame["positions"], pos)
    np.testing.assert_array_equal(frame["radii"], rad)
    direct = packing.bed_packing(pos, rad, lx, lx)["eq11"]    # the same definition (in flight left out)
    via = packing.phi_of_dump(f)["eq11"]
    assert via["phi_mean"] == direct["phi_mean"] and via["phi_std"] == direct["phi_std"]


# -------------------------------------------------------- with YADE ----

@pytest.mark.yade
@pytest.mark.slow
@needs_yade
@pytest.mark.parametrize("d_um,v", [(10.0, 1.0), (50.0, 0.1)])
def test_yade_head_on_restitution_and_stiffness(d_um, v):
    """Two spheres head-on in YADE (our scene, our betan): e within 1 % of our default 0.9
    at the reference impact (10 um, 1 m/s) and, YADE's damping being speed- and
    size-independent, at 50 um, 0.1 m/s too.  kno and kso are our rho_el (Eq. 4) and our
    tangential coefficient 4G/(2 - nu) sqrt(R_eff) (Eq. 5), to rounding."""
    r = result_line(yade(SCRIPTS / "collision.py", "pair", d_um, v))
    assert r["e"] == pytest.approx(0.9, rel=0.01)
    y, nu = r["youngs_pa"], GLASS.poisson
    reff = 0.25 * d_um * 1e-6
    assert r["kno"] == pytest.approx(2 * y / (3 * (1 - nu ** 2)) * math.sqrt(reff), rel=1e-9)
    assert r["kso"] == pytest.approx(4 * y / (2 * (1 + nu)) / (2 - nu) * math.sqrt(reff), rel=1e-9)


@pytest.mark.yade
@pytest.mark.slow
@needs_yade
def test_yade_floor_restitution_and_static_overlap():
    """The floor box: a 10 um sphere hitting it at 1 m/s rebounds with e within 1 % of
    0.9, and a 50 um sphere at rest on it overlaps by our floor's Hertz overlap
    (m g / rho_el(R))^(2/3) to 1 % -- i.e. the floor's raised E compensates YADE's R/2."""
    r = result_line(yade(SCRIPTS / "collision.py", "floor", 10, 1.0))
    assert r["e"] == pytest.approx(0.9, rel=0.01)
    r = result_line(yade(SCRIPTS / "collision.py", "rest", 50))
    assert r["overlap_m"] == pytest.approx(r["overlap_ours_m"], rel=0.01)


@pytest.mark.yade
@pytest.mark.slow
@needs_yade
def test_yade_floor_holds_across_the_period():
    """Spheres sliding (friction 0) across the periodic x and y boundaries and the seams
    of the 3 x 3 floor boxes stay on the floor at z = R minus their weight overlap
    (within 1e-3 R), with contacts along z (see ppyade.build_scene for the floors YADE's
    periodic collider does not handle)."""
    r = result_line(yade(SCRIPTS / "collision.py", "slide", 20, 0.5))
    assert r["periods_travelled"] > 1.0
    assert r["radius_m"] * (1 - 1e-3) < r["z_min_m"] <= r["z_max_m"] < r["radius_m"] * (1 + 1e-3)
    assert r["floor_contacts_along_z"]


def _table(path, rows):
    lines = ["description particles law out time_limit_s stop_at_s"]
    lines += [f"{name} '{p}' '{law}' '{o}' {t} {w}" for name, p, law, o, t, w in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def surface_height(dump) -> float:
    """Height (m) of a bed's surface from its solid-fraction profile: the highest z at
    which the mean solid fraction of a thin horizontal slice (sphere-slab volumes,
    analysis.sample.packing.sphere_slab_volume, slices 1/20 of the smallest radius thick) is
    half the bed's exact-slab Phi (the Eq. 11 window), interpolated between slice
    centres.  Particles in flight are left out, as for Phi (analysis.sample.packing.airborne_mask).

    Unlike z_max, the top of the single highest sphere, it is set by a whole layer: one
    sphere covers at most ~13 % of this box's area (the largest, 85 um, in 208 um), so
    no sphere alone holds the profile at half of Phi ~ 0.66."""
    frame = packing.read_lammps_dump(dump)
    box = frame["box"]
    pos = frame["positions"] - np.array([box["xlo"], box["ylo"], 0.0])
    rad = frame["radii"]
    bed = ~packing.airborne_mask(pos, rad, box["lx"], box["ly"])
    pos, rad = pos[bed], rad[bed]
    half = 0.5 * packing.phi_of_dump(dump)["exact"]["phi_mean"]
    dz = rad.min() / 20.0
    lower = np.arange(0.0, float((pos[:, 2] + rad).max()) + dz, dz)
    profile = np.array([packing.sphere_slab_volume(pos[:, 2], rad, z, z + dz).sum() for z in lower])
    profile /= box["lx"] * box["ly"] * dz
    k = int(np.flatnonzero(profile >= half)[-1])
    return float(lower[k] + 0.5 * dz + (profile[k] - half) / (profile[k] - profile[k + 1]) * dz)


@pytest.mark.yade
@pytest.mark.lammps
@pytest.mark.slow
@needs_yade
def test_yade_small_deposition_is_sane_and_near_lammps(small_particles, tmp_path):
    """A 189-particle YADE deposition (law hm) relaxes before the time limit; nothing is
    below the floor or overlaps by more than 1 % of the smaller diameter; its result row
    is Eq. 11 of its final.dump (as `powderpack phi` measures it).

    Against LAMMPS (set I, same particles, same dt), on two measures of the bed that the
    particles fix, with tolerances from the scatter of this very bed over realisations
    (the same particles at dt x 0.76-1 in LAMMPS, 9 runs, and x 0.85-1 in YADE, 4 runs:
    each dt another chaotic history of the same deposition):
    * the exact-slab Phi within 0.03: it scatters by 0.007 (LAMMPS, mean 0.657) and
      0.004 (YADE, mean 0.661), so one YADE-LAMMPS difference has a standard deviation
      of 0.008, and 0.03 is 3.3 of them beyond the 0.003 between the means;
    * the surface height (surface_height) within 4 %: it scatters by 0.7 % on either
      side (means 128.4 um LAMMPS, 129.5 um YADE), one difference by 1.0 %, and 4 % is 3
      of them beyond the 0.9 % between the means.
    Not z_max, the top of the highest sphere: that is one sphere, often one of the
    largest (d up to 1.6 <d>) resting on the surface -- in one LAMMPS bed the highest
    (d = 65 um) stands 10 um, 6.5 % of z_max, above the next.  Over the same
    realisations z_max spans 155-170 um (LAMMPS) and 154-164 um (YADE), about 3 %
    standard deviation on either side, so one YADE-LAMMPS difference exceeds 5 % by
    chance in about one pair in four (e.g. 0.1556 against 0.1662 mm, -6.4 %)."""
    lmp = tmp_path / "lammps"
    # the LAMMPS run of the same particles, on the other core meanwhile
    lammps = subprocess.Popen(POWDERPACK + ["run", *SMALL, "--model", "none", "--out", str(lmp), "--no-progress"],
                              cwd=REPO_ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    table = _table(tmp_path / "t.table", [("small", small_particles, "hm", tmp_path / "yade" / "small", 0, 0)])
    try:
        proc = yade(SCRIPTS / "deposit.py", env={"YADE_BATCH": f"{table}:2"})
    finally:
        _, lammps_err = lammps.communicate(timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert lammps.returncode == 0, lammps_err[-3000:]
    out = tmp_path / "yade" / "small"
    res = json.loads((out / "result.json").read_text())
    assert res["relaxed"] and res["engine"] == "yade" and res["law"] == "hm"
    frame = packing.read_lammps_dump(out / "final.dump")
    pos, rad = frame["positions"], frame["radii"]
    assert (pos[:, 2] - rad > -0.01 * rad).all()
    lx = res["box_lx_m"]
    d = pos[:, None, :] - pos[None, :, :]
    d[..., :2] -= lx * np.round(d[..., :2] / lx)
    dist = np.sqrt((d ** 2).sum(-1)) + np.eye(len(rad)) * 1.0
    overlap = rad[:, None] + rad[None, :] - dist
    assert (overlap < 0.01 * 2 * np.minimum(rad[:, None], rad[None, :])).all()
    eq11 = packing.phi_of_dump(out / "final.dump")["eq11"]
    assert eq11["phi_mean"] == pytest.approx(res["phi_mean"], abs=1e-12)
    assert 0.5 < res["phi_exact_mean"] < 0.75

    ref = json.loads((lmp / "result.json").read_text())
    assert res["dt_s"] == ref["dt_s"] and res["n_particles"] == ref["n_particles"]
    assert res["phi_exact_mean"] == pytest.approx(ref["phi_exact_mean"], abs=0.03)
    assert surface_height(out / "final.dump") == pytest.approx(surface_height(lmp / "final.dump"), rel=0.04)


@pytest.mark.yade
@pytest.mark.slow
@needs_yade
def test_yade_resume_continues_the_same_run(small_particles, tmp_path):
    """A row stopped at 6 ms (stop_at_s; as by a signal or the wall limit: a checkpoint,
    exit status 3) and rerun continues from its checkpoint: O.save keeps positions,
    velocities and every contact's shear history bit for bit (16 contacts at the cut).
    0.3 ms later (4800 steps) the final positions equal the uninterrupted run's to 1e-9
    of d (measured: 8e-14 d).  They do not stay equal for ever: after the resume the
    collider re-sorts, new contacts are summed in another order, and the rounding
    difference grows as in any granular flow (3e-11 d after 0.6 ms, 0.15 d after 4 ms);
    the continuation is then another realisation of the same deposition."""
    src = small_particles
    t_end, t_cut = 0.0063, 0.006
    table = _table(tmp_path / "t.table", [("whole", src, "hm", tmp_path / "whole", t_end, 0),
                                          ("cut", src, "hm", tmp_path / "cut", t_end, t_cut)])
    assert yade(SCRIPTS / "deposit.py", env={"YADE_BATCH": f"{table}:2"}).returncode == 0
    first = yade(SCRIPTS / "deposit.py", env={"YADE_BATCH": f"{table}:3"})
    assert first.returncode == 3, first.stdout[-2000:] + first.stderr[-2000:]
    assert (tmp_path / "cut" / "checkpoint.yade.gz").exists()
    assert json.loads((tmp_path / "cut" / "checkpoint.json").read_text())["contacts"] >= 10
    table.write_text(table.read_text().replace(f"{t_end} {t_cut}", f"{t_end} 0"))
    again = yade(SCRIPTS / "deposit.py", env={"YADE_BATCH": f"{table}:3"})
    assert again.returncode == 0 and "resumed from" in again.stdout
    a = packing.read_lammps_dump(tmp_path / "whole" / "final.dump")
    b = packing.read_lammps_dump(tmp_path / "cut" / "final.dump")
    assert json.loads((tmp_path / "cut" / "result.json").read_text())["resumed"]
    dev = np.abs(b["positions"] - a["positions"])
    dev[:, :2] = np.minimum(dev[:, :2], a["box"]["lx"] - dev[:, :2])    # periodic images
    assert dev.max() < 1e-9 * 2 * a["radii"].min()


@pytest.mark.yade
@pytest.mark.slow
@needs_yade
@pytest.mark.skipif(YADE_BATCH is None, reason="yade-batch is not installed (`make yade`)")
def test_yade_batch_runs_a_table_and_skips_finished_rows(small_particles, tmp_path):
    """yade-batch over a two-row table (both laws, 1 ms each): two result rows in
    results.csv beside the outputs; a second yade-batch finds them finished."""
    src = small_particles
    runs = tmp_path / "runs"
    table = _table(tmp_path / "t.table", [("a_hm", src, "hm", runs / "a_hm", 0.001, 0),
                                          ("a_dmt", src, "hm+dmt", runs / "a_dmt", 0.001, 0)])
    cmd = ["nice", "-n", "10", YADE_BATCH, "-j1", "--job-threads", "1", "--log", str(tmp_path / "@.log"),
           str(table), str(SCRIPTS / "deposit.py")]
    subprocess.run(cmd, check=True, cwd=REPO_ROOT, capture_output=True, timeout=600)
    import csv
    rows = list(csv.DictReader(open(runs / "results.csv")))
    assert sorted(r["law"] for r in rows) == ["hm", "hm+dmt"]
    assert {r["engine"] for r in rows} == {"yade"}
    assert float([r for r in rows if r["law"] == "hm+dmt"][0]["gamma_j_m2"]) == GLASS.surface_energy_j_m2
    subprocess.run(cmd, check=True, cwd=REPO_ROOT, capture_output=True, timeout=600)
    assert "nothing to do" in (tmp_path / "a_hm.log").read_text()
