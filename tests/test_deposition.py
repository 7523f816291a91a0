"""Depositions and the batch runner."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.errors import ParameterError
from analysis.sample import packing
from analysis.sample import placement
from powderpack import deposit
from powderpack.deposit import checkpoint, setup
from powderpack.commands import batch


def _small(**over):
    """<= 300 particles of sample i, quick settings in a 3.5 <d> box (the smallest that
    keeps every pair from touching through two periodic images), bed > 5 <d>."""
    kw = dict(sample="i", model="jkr+vdw", preset="quick", seed=3, box_factor=3.5,
              bed_depth_factor=5.0)
    kw.update(over)
    return deposit.RunConfig(**kw)


def test_setup_protocol():
    """Sizes, box and placement follow the protocol: Lx = Ly = 3.5 <d> here, Phi(0) = 0.2
    +- 0.02 in the filled column, no overlaps, all above the floor, seeded."""
    s = deposit.prepare(_small(capture_check=False))
    n = len(s.diameters_m)
    assert 50 < n <= 300
    assert s.lx_m == pytest.approx(3.5 * s.mean_d_m)
    phi0 = (np.pi / 6 * s.diameters_m ** 3).sum() / (s.lx_m ** 2 * s.fill_height_m)
    assert abs(phi0 - 0.2) <= 0.02
    assert placement.check_no_overlaps(s.positions_m, s.diameters_m / 2, s.lx_m, s.lx_m) >= 0
    assert (s.positions_m[:, 2] - s.diameters_m / 2 >= 0).all()
    again = deposit.prepare(_small(capture_check=False))
    np.testing.assert_array_equal(again.positions_m, s.positions_m)
    # quick softens Y by the automatic rule: the smallest pair's adhesive overlap at
    # rest stays <= 1 % of its diameter, and one softening step more would break that
    from analysis.model import collision
    d = float(s.diameters_m.min())
    assert s.material.youngs_pa == pytest.approx(63e9 * deposit.auto_stiffness_scale(d, s.config.material))
    xi = float(collision.equilibrium_overlap(d / 2, d / 2, "jkr+vdw", s.material))
    assert xi <= 0.01 * d
    softer = s.material.replace(youngs_pa=s.material.youngs_pa / 2.5)    # S = 200 -> 500
    assert float(collision.equilibrium_overlap(d / 2, d / 2, "jkr+vdw", softer)) > 0.01 * d


@pytest.mark.lammps
@pytest.mark.slow
def test_small_deposition_relaxes(tmp_path):
    """A <= 300-particle jkr+vdw deposition (Y/10^4 to keep it short) relaxes within its
    time limit and packs in a physically sane range (between the loosest cohesive packings
    and random close packing: 0.25 < Phi < 0.66); every particle stays in the box."""
    r = deposit.run(_small(stiffness_scale=1e-4), tmp_path / "run", progress=False)
    assert r["relaxed"] is True
    assert r["n_particles"] <= 300
    assert 0.25 < r["phi_mean"] < 0.66
    assert abs(r["phi_exact_mean"] - r["phi_mean"]) < 0.1
    assert r["relaxed_by"] in ("kinetic energy", "frozen packing")
    if r["relaxed_by"] == "kinetic energy":
        assert r["ke_bulk_final_j"] < r["ke_target_j"]
    else:    # Phi and z_max did not move over the last fall time
        hist = json.loads(r["phi_history"])
        assert np.ptp([h[1] for h in hist[-3:]]) < 1e-3
    for f in ("result.json", "final.dump", "final.vtk", "log.lammps", "particles.data"):
        assert (tmp_path / "run" / f).exists()
    # the Mindlin springs' ledger is recorded at every half fall time (rows t, gained by
    # pair and floor contacts, held now, removed by sliding); the springs of a bed at rest
    # hold k_t zeta^2/2 > 0, sliding only removes energy, and the net work is the balance
    springs = np.array(json.loads(r["spring_energy_history"]))
    assert springs.shape == (len(json.loads(r["phi_history"])), 5)
    assert springs[-1, 3] > 0 and r["spring_slide_loss_j"] >= 0 and np.all(np.isfinite(springs))
    assert r["spring_net_work_j"] == pytest.approx(
        r["spring_stiffening_energy_j"] + r["spring_stiffening_energy_floor_j"]
        - r["spring_energy_held_j"] - r["spring_slide_loss_j"], rel=1e-12)
    if r["relaxed_by"] != "kinetic energy":    # it ended right after that row
        assert r["spring_stiffening_energy_j"] == springs[-1, 1]
    # Eq. 11 re-measured from the dump (the bed: particles in flight left out) equals the
    # run's own number; an adhesive bed at rest has none in flight
    again = packing.phi_of_dump(tmp_path / "run" / "final.dump")
    assert again["eq11"]["phi_mean"] == pytest.approx(r["phi_mean"], rel=1e-9)
    assert r["n_airborne"] == again["n_airborne"] == 0
    # a finished run is never overwritten
    with pytest.raises(ParameterError, match="exists"):
        deposit.run(_small(stiffness_scale=1e-4), tmp_path / "run", progress=False)


def test_setup_takes_the_capture_step_it_is_given():
    """setup.prepare starts no LAMMPS: the capture check is the function passed in, called
    once for the smallest pair with jkr+vdw, and its step is used when it is the smaller;
    without one an adhesive configuration that asks for the check is refused."""
    calls = []

    def capture_step(d1_m, d2_m, mat, law, dt_start_s):
        calls.append((d1_m, d2_m, law.model, dt_start_s))
        return 0.5 * dt_start_s, []

    cfg = _small(model="jkr")
    s = setup.prepare(cfg, capture_step=capture_step)
    d_small = float(s.diameters_m.min())
    assert calls == [(d_small, d_small, "jkr+vdw", min(s.dt_eq13_s, s.dt_damping_s))]
    assert s.dt_s == s.dt_capture_s == 0.5 * calls[0][3]
    with pytest.raises(ParameterError, match="capture_step"):
        setup.prepare(_small(model="jkr"))
    assert setup.prepare(_small(model="none")).dt_capture_s is None


def test_box_too_small_for_periodic_images(tmp_path):
    """A box narrower than 2 (d_max + range) would let two particles touch directly and
    through a periodic image (one history record per partner cannot hold both): refused
    before anything is written, naming the value and the smallest allowed box_factor."""
    with pytest.raises(ParameterError, match=r"box_factor=3: .* use box_factor >= 3\.\d\d"):
        deposit.run(_small(box_factor=3.0), tmp_path / "tiny", progress=False)
    assert not (tmp_path / "tiny").exists()


@pytest.mark.lammps
def test_blow_up_stops_and_keeps_the_failed_state(tmp_path):
    """A forced step 40x above Eq. 13 makes contacts explode: the run stops with an error
    (runaway kinetic energy or lost atoms), writes no result.json, and leaves
    failure.dump with positions, velocities and spins of the failed state."""
    s = deposit.prepare(_small(capture_check=False, model="none", stiffness_scale=1e-4))
    cfg = _small(capture_check=False, model="none", stiffness_scale=1e-4,
                 dt_s=40 * s.dt_eq13_s, force_dt=True)
    with pytest.raises(Exception, match="(?i)kinetic energy|lost atoms|nan"):
        deposit.run(cfg, tmp_path / "boom", progress=False)
    assert not (tmp_path / "boom" / "result.json").exists()
    dump = (tmp_path / "boom" / "failure.dump").read_text().splitlines()
    assert dump[8].split()[2:] == ["id", "type", "radius", "x", "y", "z", "vx", "vy", "vz",
                                   "omegax", "omegay", "omegaz"]
    # a second failure in the same folder (a resumed run) keeps the first dump
    first = (tmp_path / "boom" / "failure.dump").read_bytes()
    with pytest.raises(Exception, match="(?i)kinetic energy|lost atoms|nan"):
        deposit.run(cfg, tmp_path / "boom", progress=False)
    assert (tmp_path / "boom" / "failure.dump").read_bytes() == first
    assert len(list((tmp_path / "boom").glob("failure_step*.dump"))) == 1


def test_contact_network_round_trips_through_the_checkpoint():
    """checkpoint.json keeps the last network on one line; both that and the list of pairs
    an earlier checkpoint holds read back as the same (M, 2) array."""
    net = np.array([[0, 5], [0, 7], [3, 1116]])
    line = checkpoint.network_to_state(net)
    assert line == "0 5 0 7 3 1116" and json.dumps({"c": line}, indent=1).count("\n") == 2
    for stored in (line, net.tolist()):
        np.testing.assert_array_equal(checkpoint.network_from_state(stored), net)
    assert checkpoint.network_from_state("").shape == (0, 2)


def _thrown_up(lid: bool):
    """One 10 um glass sphere thrown up at 0.2 m/s from z = 0.9 mm in a 1 mm tall box
    (it would rise 2.04 mm), with the deposition's floor, gravity and integrator, and the
    lid or not; returns [(z, vz)] every 100 steps of 1 us, until it is back below its
    start (before it reaches the floor, where this step would be far too long), and the
    atom counts."""
    from analysis.model.material import GLASS
    from powderpack.engine import new_lammps
    from powderpack.lammps_input import HEADER, LID, LawSettings, pair_style_command

    lmp = new_lammps()
    lmp.commands_string(HEADER + f"""
region box block 0 1e-4 0 1e-4 0 1e-3
create_box 1 box
create_atoms 1 single 5e-5 5e-5 9e-4
set atom 1 diameter 1e-5 density 2500
velocity all set 0 0 0.2
{pair_style_command(GLASS, LawSettings(model="none"))}
pair_coeff * *
comm_modify vel yes
fix floor all powder/floor zplane 0.0
{LID if lid else ""}
fix gravity all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
thermo_modify lost error
timestep 1e-6
""")
    track, counts = [], []
    for _ in range(12):    # 1.2 ms: up to the lid (0.51 ms), and back down past 0.9 mm
        lmp.command("run 100")
        counts.append(lmp.get_natoms())
        x, v = lmp.numpy.extract_atom("x"), lmp.numpy.extract_atom("v")
        track.append((float(x[0, 2]), float(v[0, 2])))
    lmp.close()
    return np.array(track), counts


@pytest.mark.lammps
def test_the_lid_keeps_a_particle_thrown_out_of_the_column():
    """Without the lid a particle thrown above the box top is lost and the run dies
    ("Lost atoms").  With it the particle stays in the box,
    below the lid, and comes back down with its energy v^2/2 + g z (per unit mass): exact
    to 1e-9 in free flight (velocity Verlet is exact under constant gravity), and changed
    by at most g dt |v| (2e-6 J/kg here, 7e-5 relative; 1e-8 at a deposition's ns step)
    by the reflection, which flips the half-step velocity."""
    with pytest.raises(Exception, match="Lost atoms"):
        _thrown_up(lid=False)
    track, counts = _thrown_up(lid=True)
    assert set(counts) == {1}
    z, vz = track[:, 0], track[:, 1]
    assert z.max() <= 1e-3 and np.any(vz < 0) and z[-1] < 9e-4
    energy = 0.5 * vz ** 2 + 9.81 * z    # the sphere moves along z only
    e0, up = 0.5 * 0.2 ** 2 + 9.81 * 9e-4, vz > 0
    assert energy[up] == pytest.approx(e0, rel=1e-9)
    assert np.all(np.abs(energy[~up] - e0) <= 9.81 * 1e-6 * 0.2)


def test_time_step_guard():
    """A step above T_col/20 of the smallest pair is refused unless forced."""
    s = deposit.prepare(_small(capture_check=False, model="none"))
    with pytest.raises(ParameterError, match="T_col/20"):
        deposit.prepare(_small(capture_check=False, model="none", dt_s=3 * s.dt_eq13_s))
    forced = deposit.prepare(_small(capture_check=False, model="none", dt_s=3 * s.dt_eq13_s,
                                    force_dt=True))
    assert forced.dt_s == pytest.approx(3 * s.dt_eq13_s)


def test_time_limit_in_fall_times():
    """The default limit is the preset's: 5 fall times of the column top for quick, 20 for
    paper; --time-limit-falls F makes it F fall times of the same column, and a limit in
    both seconds and fall times is refused, naming both values."""
    s = deposit.prepare(_small(capture_check=False, model="none"))
    assert deposit.effective_time_limit_s(s.config, s) == pytest.approx(5.0 * s.fall_time_s, rel=1e-12)
    assert deposit.PRESETS["paper"].time_limit_falls == 20.0
    four = deposit.prepare(_small(capture_check=False, model="none", time_limit_falls=4.0))
    assert four.fall_time_s == s.fall_time_s
    assert deposit.effective_time_limit_s(four.config, four) == pytest.approx(4.0 * s.fall_time_s, rel=1e-12)
    sec = deposit.prepare(_small(capture_check=False, model="none", time_limit_s=1e-3))
    assert deposit.effective_time_limit_s(sec.config, sec) == 1e-3
    with pytest.raises(ParameterError, match=r"time_limit_s=0.001 and time_limit_falls=4.0"):
        _small(time_limit_s=1e-3, time_limit_falls=4.0).validate()
    with pytest.raises(ParameterError, match=r"time_limit_falls=-1"):
        _small(time_limit_falls=-1.0).validate()


def test_damping_bound_sets_the_step_of_sample_a():
    """The time step is the smallest of Eq. 13, the capture check and the damping bound
    (analysis.model.collision.damping_limited_dt).  For sample a at the quick stiffness (Y 0.05,
    1.05 um fines) the damping bound is 2.06x below Eq. 13 and sets dt; for sample i it is
    25x above and Eq. 13 sets dt.  A user's --dt-s is taken as given."""
    a = deposit.prepare(deposit.RunConfig(sample="a", model="jkr+vdw", preset="quick",
                                          capture_check=False))
    assert a.dt_eq13_s / a.dt_damping_s == pytest.approx(2.06, abs=0.02)
    assert a.dt_s == a.dt_damping_s
    i = deposit.prepare(_small(capture_check=False))
    assert i.dt_damping_s / i.dt_eq13_s > 20 and i.dt_s == i.dt_eq13_s
    given = deposit.prepare(deposit.RunConfig(sample="a", model="jkr+vdw", preset="quick",
                                              capture_check=False, dt_s=2e-10))
    assert given.dt_s == 2e-10


def test_batch_table_validation(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("sample,model,colour\na,none,red\n")
    with pytest.raises(ParameterError, match="colour"):
        batch.read_table(bad)
    bad.write_text("sample,model,seed\na,none,x\n")
    with pytest.raises(ParameterError, match="row 1.*seed"):
        batch.read_table(bad)
    bad.write_text("sample,model\nq,none\n")
    with pytest.raises(ParameterError, match="'q'"):
        batch.read_table(bad)
    good = tmp_path / "good.csv"
    good.write_text("# comment\nsample,model,preset,seed,stiffness_scale\na,none,quick,2,0.01\n")
    (row,) = batch.read_table(good)
    assert row == {"sample": "a", "model": "none", "preset": "quick", "seed": 2,
                   "stiffness-scale": 0.01, "name": "a_none_quick_s2_stiffness0.01"}


def test_batch_row_selection():
    """--rows runs a subset of a table by glob patterns on the row names, in table order;
    a pattern that matches nothing is refused, naming it."""
    rows = [{"name": n} for n in ("a_none_quick_s1", "d_none_quick_s1", "d_jkr_quick_s1", "h_jkr_quick_s1")]
    assert batch.select_rows(rows, None) == rows
    picked = batch.select_rows(rows, "h_*, d_*")
    assert [r["name"] for r in picked] == ["d_none_quick_s1", "d_jkr_quick_s1", "h_jkr_quick_s1"]
    with pytest.raises(ParameterError, match="'z_\\*' matches no row"):
        batch.select_rows(rows, "d_*,z_*")


def test_batch_row_command_with_mpi_ranks(tmp_path):
    """--ranks N runs each row as `mpiexec -n N python -m powderpack.cli run ...` (the
    wheel's mpiexec), a fresh row with its options and an interrupted one with --resume;
    --ranks 1 adds no launcher, and --ranks 0 is refused."""
    row = {"name": "r", "sample": "i", "model": "none", "seed": 2}
    one = batch.row_argv(row, tmp_path / "r")
    assert one[:4] == [sys.executable, "-m", "powderpack.cli", "run"] and one[-2:] == ["--seed", "2"]
    two = batch.row_argv(row, tmp_path / "r", ranks=2)
    assert Path(two[0]).name == "mpiexec" and two[1:3] == ["-n", "2"] and two[3:] == one
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "checkpoint.json").write_text("{}")
    assert batch.row_argv(row, tmp_path / "r", ranks=2)[-2:] == ["--resume", str(tmp_path / "r")]
    # the table's time limit goes with the resume (it may have been set after the start)
    limited = batch.row_argv({**row, "time-limit-s": 0.0143}, tmp_path / "r")
    assert limited[-4:] == ["--resume", str(tmp_path / "r"), "--time-limit-s", "0.0143"]
    falls = batch.row_argv({**row, "time-limit-falls": 4.0}, tmp_path / "r")
    assert falls[-4:] == ["--resume", str(tmp_path / "r"), "--time-limit-falls", "4.0"]
    table = tmp_path / "t.csv"
    table.write_text("sample,model\ni,none\n")
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(table), "--ranks", "0",
                          "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert res.returncode != 0 and "--ranks=0" in res.stderr and not (tmp_path / "out").exists()


@pytest.mark.lammps
@pytest.mark.slow
def test_batch_skips_finished_rows(tmp_path):
    """A rerun of a batch does not redo rows whose result.json exists (and does not touch
    them); results.csv collects every finished row; a failing row is recorded with its
    error in failed.csv, the other rows still run, and the exit status is 1."""
    table = tmp_path / "t.csv"
    table.write_text("name,sample,psd_file,model,box_factor,bed_depth_factor,time_limit_s\n"
                     "done,i,,none,3.5,5,1e-3\nnew,i,,none,3.5,5,1e-3\n")
    out = tmp_path / "out"
    (out / "done").mkdir(parents=True)
    fake = {"sample": "i", "model": "none", "phi_mean": 0.5, "phi_std": 0.01, "relaxed": True}
    (out / "done" / "result.json").write_text(json.dumps(fake))
    before = (out / "done" / "result.json").stat().st_mtime_ns
    with open(table, "a") as fh:
        fh.write(f"broken,,{tmp_path / 'missing_psd.csv'},none,3,5,1e-3\n")
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(table), "--jobs", "2",
                          "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 1, res.stdout + res.stderr
    import pandas as pd
    failed = pd.read_csv(out / "failed.csv")
    assert list(failed["name"]) == ["broken"] and "missing_psd.csv" in failed["error"][0]
    assert "1 already finished, 2 to run" in res.stdout
    assert (out / "done" / "result.json").stat().st_mtime_ns == before
    assert not (out / "done" / "run.log").exists()
    assert (out / "new" / "result.json").exists()
    table_out = pd.read_csv(out / "results.csv")
    assert sorted(table_out["name"]) == ["done", "new"]
    # and a rerun runs only the broken row again
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(table), "--out", str(out)],
                         capture_output=True, text=True, timeout=120)
    assert "2 already finished, 1 to run" in res.stdout


@pytest.mark.lammps
def test_batch_dry_run_prints_the_cost_and_runs_nothing(tmp_path):
    """--dry-run prints, per row, the particles, time step, steps and core-hours, and the
    total; it starts no run and writes nothing. The steps are the expected relaxation time
    over dt, and the core-hours the measured cost per particle-step times N x steps."""
    table = tmp_path / "t.csv"
    table.write_text("name,sample,model,box_factor,bed_depth_factor\n"
                     "small,i,jkr+vdw,3.5,5\nbad,i,jkr+vdw,1.0,5\n")
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(table), "--dry-run",
                          "--jobs", "2", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, res.stdout + res.stderr    # the bad row is named, exit 2
    assert not out.exists()
    small = next(line for line in res.stdout.splitlines() if line.startswith("small"))
    n, scale, dt, falls, steps, particle_steps, core_h = (float(x) for x in small.split()[1:8])
    assert 100 < n < 1000 and scale == 0.005
    assert steps == pytest.approx(falls * 0.5 * 0.0184 / dt, rel=0.5)    # fall time of i's bed
    assert particle_steps == pytest.approx(n * steps, rel=1e-2)
    assert 0 < core_h < 1
    assert "bad" in res.stdout and "box_factor=1" in res.stdout
    assert "core-hours expected" in res.stdout


def test_cost_of_a_table_in_table_order():
    """Rows start on the first free slot in table order: 4 rows of 1 h on 2 jobs take 2 h,
    on 2 jobs of 2 ranks 1 h; an empty table takes nothing."""
    from powderpack import cost

    assert cost.makespan_hours([1, 1, 1, 1], jobs=2, ranks=1) == 2
    assert cost.makespan_hours([1, 1, 1, 1], jobs=2, ranks=2) == 1
    assert cost.makespan_hours([3, 1, 1, 1], jobs=2, ranks=1) == 3
    assert cost.makespan_hours([], jobs=2, ranks=1) == 0
