"""yade_scripts/deposit.py: a YADE deposition of the small particles against LAMMPS's, a run
resumed from its checkpoint, and a yade-batch table (skipped when YADE is not installed)."""
from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from analysis.model.material import GLASS, scaled_material
from analysis.paths import REPO_ROOT
from analysis.sample import packing
from tests.helpers.yade import POWDERPACK, SCRIPTS, SMALL, YADE_BATCH, needs_yade, yade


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
    # the DMT row takes the gamma of the softened LAMMPS run of the same particles
    # (params.json: Y x 1e-4, the adhesion scaled by the default rule)
    gamma = json.loads((src / "params.json").read_text())["surface_energy_j_m2"]
    assert gamma == pytest.approx(scaled_material(GLASS, 1e-4).surface_energy_j_m2, rel=1e-12)
    assert float([r for r in rows if r["law"] == "hm+dmt"][0]["gamma_j_m2"]) == pytest.approx(gamma, rel=1e-12)
    subprocess.run(cmd, check=True, cwd=REPO_ROOT, capture_output=True, timeout=600)
    assert "nothing to do" in (tmp_path / "a_hm.log").read_text()
