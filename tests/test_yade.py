"""YADE as an independent engine (issue 7): yade_scripts/ against our physics.

The tests that start YADE are skipped when `yade` is not on PATH (CI does not install
it; `make yade` does).  The pure pieces of yade_scripts/ppyade.py (data-file reader,
dump writer, restitution <-> damping ratio) need only NumPy and always run.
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

from analysis import packing
from analysis.material import GLASS, REPO_ROOT
from powderpack import deposit

sys.path.insert(0, str(REPO_ROOT / "yade_scripts"))
import ppyade  # noqa: E402

YADE = shutil.which("yade")
YADE_BATCH = shutil.which("yade-batch")
needs_yade = pytest.mark.skipif(
    YADE is None, reason="yade is not installed: `make yade` installs Debian's yade 2023.02a "
                         "(CI does not, so the checks that run YADE are skipped)")
POWDERPACK = [sys.executable, "-m", "powderpack.cli"]
SCRIPTS = REPO_ROOT / "yade_scripts"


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

def test_damping_ratio_matches_thornton_fit():
    """beta_n from our solution of YADE's damped-Hertz ODE agrees with the fit of
    Thornton et al. (2013, Eqs. B6-B7) that YADE itself uses for `en`, to 0.2 % over
    e = 0.3-0.9, where that fit is accurate; and e(beta_n) returns e to 1e-5."""
    h = [-6.918798, -16.41105, 146.8049, -796.4559, 2928.711, -7206.864, 11494.29,
         -11342.18, 6276.757, -1489.915]
    for e in (0.3, 0.5, 0.7, 0.9):
        alpha = sum(c * e ** (k + 1) for k, c in enumerate(h))
        thornton = math.sqrt(1.0 / (1.0 - (1.0 + e) ** 2 * math.exp(alpha)) - 1.0)
        beta = ppyade.beta_for_restitution(e)
        assert beta == pytest.approx(thornton, rel=2e-3)
        assert ppyade.restitution_of_beta([beta], h=2.5e-4)[0] == pytest.approx(e, abs=1e-5)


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


def _is_number(word):
    try:
        float(word)
    except ValueError:
        return False
    return True


def test_particles_are_those_of_the_lammps_run(tmp_path):
    """`powderpack particles` writes the same particles.data as `powderpack run` did for
    sample i, seed 1, quick (committed), and ppyade reads back its sizes and positions.

    Same particles, same order, same layout; the numbers agree to 1e-13 relative, not
    bit for bit: the committed file was written on another CPU, and the PSD's special
    functions and NumPy's vectorised sums differ there in the last one or two digits
    (seen in session 8: 5.4656025279184297e-05 against ...183809e-05)."""
    out = tmp_path / "i"
    subprocess.run(POWDERPACK + ["particles", "--sample", "i", "--seed", "1", "--out", str(out)],
                   check=True, cwd=REPO_ROOT, capture_output=True)
    ours = (out / "particles.data").read_text().splitlines()[1:]
    committed = (REPO_ROOT / "results/quick/i_none_quick_s1/particles.data").read_text().splitlines()[1:]
    assert len(ours) == len(committed)
    for a, b in zip(ours, committed):
        wa, wb = a.split(), b.split()
        assert [w for w in wa if not _is_number(w)] == [w for w in wb if not _is_number(w)], (a, b)
        na = [float(w) for w in wa if _is_number(w)]
        nb = [float(w) for w in wb if _is_number(w)]
        assert na == pytest.approx(nb, rel=1e-13, abs=0.0), (a, b)
    params = json.loads((out / "params.json").read_text())
    lammps = json.loads((REPO_ROOT / "results/quick/i_none_quick_s1/result.json").read_text())
    for key in ("dt_s", "youngs_pa", "fall_time_s", "box_lx_m", "n_particles", "restitution"):
        assert params[key] == pytest.approx(lammps[key], rel=1e-13), key
    data = ppyade.read_data_file(out / "particles.data")
    s = deposit.prepare(deposit.RunConfig(sample="i", model="none", seed=1))
    np.testing.assert_array_equal(data["diameters"], s.diameters_m)
    np.testing.assert_array_equal(data["positions"], s.positions_m)
    assert data["lx"] == s.lx_m


def test_dump_is_measured_as_a_lammps_dump(tmp_path):
    """ppyade.write_dump is read by analysis.packing like a LAMMPS dump: same particles,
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


@needs_yade
def test_yade_floor_restitution_and_static_overlap():
    """The floor box: a 10 um sphere hitting it at 1 m/s rebounds with e within 1 % of
    0.9, and a 50 um sphere at rest on it overlaps by our floor's Hertz overlap
    (m g / rho_el(R))^(2/3) to 1 % -- i.e. the floor's raised E compensates YADE's R/2."""
    r = result_line(yade(SCRIPTS / "collision.py", "floor", 10, 1.0))
    assert r["e"] == pytest.approx(0.9, rel=0.01)
    r = result_line(yade(SCRIPTS / "collision.py", "rest", 50))
    assert r["overlap_m"] == pytest.approx(r["overlap_ours_m"], rel=0.01)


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


def _small_particles(tmp_path):
    """189 particles of sample i (seed 3) in a 4 <d> box (YADE's periodic cell must be
    more than twice the largest sphere, 1.6 <d> here), bed 2.5 <d>, at Y/10^4 so that dt
    is 63 ns and the YADE run takes < 1 min."""
    out = tmp_path / "particles"
    subprocess.run(POWDERPACK + ["particles", "--sample", "i", "--seed", "3", "--box-factor", "4",
                                 "--bed-depth-factor", "2.5", "--stiffness-scale", "1e-4", "--out", str(out)],
                   check=True, cwd=REPO_ROOT, capture_output=True)
    return out


def _table(path, rows):
    lines = ["description particles law out time_limit_s stop_at_s"]
    lines += [f"{name} '{p}' '{law}' '{o}' {t} {w}" for name, p, law, o, t, w in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


@needs_yade
def test_yade_small_deposition_is_sane_and_near_lammps(tmp_path):
    """A 189-particle YADE deposition (law hm) relaxes before the time limit; nothing is
    below the floor or overlaps by more than 1 % of the smaller diameter; its result row
    is Eq. 11 of its final.dump (as `powderpack phi` measures it).  Against LAMMPS (set I,
    same particles, same dt): the exact-slab Phi within 0.03 and z_max within 5 % -- one
    small bed 2.5 <d> deep, where one sphere more or less in the window is ~0.02 of Phi."""
    src = _small_particles(tmp_path)
    table = _table(tmp_path / "t.table", [("small", src, "hm", tmp_path / "yade" / "small", 0, 0)])
    proc = yade(SCRIPTS / "deposit.py", env={"YADE_BATCH": f"{table}:2"})
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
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

    lmp = tmp_path / "lammps"
    subprocess.run(POWDERPACK + ["run", "--sample", "i", "--seed", "3", "--box-factor", "4",
                                 "--bed-depth-factor", "2.5", "--stiffness-scale", "1e-4", "--model", "none",
                                 "--out", str(lmp), "--no-progress"],
                   check=True, cwd=REPO_ROOT, capture_output=True, timeout=600)
    ref = json.loads((lmp / "result.json").read_text())
    assert res["dt_s"] == ref["dt_s"] and res["n_particles"] == ref["n_particles"]
    assert res["phi_exact_mean"] == pytest.approx(ref["phi_exact_mean"], abs=0.03)
    assert res["z_max_m"] == pytest.approx(ref["z_max_m"], rel=0.05)


@needs_yade
def test_yade_resume_continues_the_same_run(tmp_path):
    """A row stopped at 6 ms (stop_at_s; as by a signal or the wall limit: a checkpoint,
    exit status 3) and rerun continues from its checkpoint: O.save keeps positions,
    velocities and every contact's shear history bit for bit (16 contacts at the cut).
    0.3 ms later (4800 steps) the final positions equal the uninterrupted run's to 1e-9
    of d (measured: 8e-14 d).  They do not stay equal for ever: after the resume the
    collider re-sorts, new contacts are summed in another order, and the rounding
    difference grows as in any granular flow (3e-11 d after 0.6 ms, 0.15 d after 4 ms);
    the continuation is then another realisation of the same deposition."""
    src = _small_particles(tmp_path)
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


@needs_yade
@pytest.mark.skipif(YADE_BATCH is None, reason="yade-batch is not installed (`make yade`)")
def test_yade_batch_runs_a_table_and_skips_finished_rows(tmp_path):
    """yade-batch over a two-row table (both laws, 1 ms each): two result rows in
    results.csv beside the outputs; a second yade-batch finds them finished."""
    src = _small_particles(tmp_path)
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
