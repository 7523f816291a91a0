"""Checkpoints (powderpack.deposit.checkpoint): the contact network round-trips, and an
interrupted run resumes."""
from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from powderpack.deposit import checkpoint


def test_contact_network_round_trips_through_the_checkpoint():
    """checkpoint.json keeps the last network on one line; both that and the list of pairs
    an earlier checkpoint holds read back as the same (M, 2) array."""
    net = np.array([[0, 5], [0, 7], [3, 1116]])
    line = checkpoint.network_to_state(net)
    assert line == "0 5 0 7 3 1116" and json.dumps({"c": line}, indent=1).count("\n") == 2
    for stored in (line, net.tolist()):
        np.testing.assert_array_equal(checkpoint.network_from_state(stored), net)
    assert checkpoint.network_from_state("").shape == (0, 2)


def test_the_run_clock_counts_cpu_time_not_waits():
    """A segment that sleeps 0.2 s adds 0.2 s of wall time and (next to) no CPU time, on
    each of 2 ranks; the earlier segments' CPU time is carried.  A checkpoint that kept
    none counts its segments at wall time x its own ranks (120 s x 2), one that kept it
    keeps it (and one that kept no code version list gets its code version)."""
    clock = checkpoint.RunClock(dict(checkpoint.new_state(), wall_before_s=100.0, core_before_s=150.0), 2)
    time.sleep(0.2)
    assert clock.total_s() >= 100.2
    assert 150.0 <= clock.core_total_s() < 150.0 + 2 * 0.1
    old = {"state": {"steps": 10, "wall_before_s": 120.0}, "mpi_ranks": 2, "code_version": "v1"}
    state = checkpoint.upgraded_state(old)
    assert state["core_before_s"] == 240.0 and state["code_versions"] == ["v1"]
    assert checkpoint.RunClock(state, 1).core_total_s() == pytest.approx(240.0, abs=0.1)
    kept = checkpoint.upgraded_state({"state": {"wall_before_s": 120.0, "core_before_s": 30.0}})
    assert kept["core_before_s"] == 30.0


SMALL = ["--sample", "i", "--model", "jkr+vdw", "--preset", "quick", "--seed", "3",
         "--box-factor", "3.5", "--bed-depth-factor", "5", "--stiffness-scale", "1e-4"]


def _run(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "powderpack.cli", "run", "--no-progress", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


@pytest.mark.lammps
@pytest.mark.slow
def test_sigterm_checkpoint_and_resume(tmp_path):
    """A small deposition stopped by SIGTERM halfway (about 1.5 of its ~3 fall times) writes
    a checkpoint and exits 3; `run --resume` continues it to relaxation with the same
    particles: its Phi history up to the cut is the uninterrupted run's, to the last bit,
    and it goes on from the cut's step.  The final Phi is within 0.03 of the uninterrupted
    run: after a restart the neighbour lists are rebuilt in another order, and that
    round-off grows chaotically while the bed settles (four such realisations of this
    bed, differing only in summation order, gave Phi = 0.451-0.477)."""
    ref = _run([*SMALL, "--out", str(tmp_path / "ref")])
    cut = _run([*SMALL, "--out", str(tmp_path / "cut")])
    # stop halfway: the ninth snapshot is written at 16/11 fall times
    snap = tmp_path / "cut" / "snapshots" / "snap_008.dump"
    for _ in range(6000):
        if snap.exists() or cut.poll() is not None:
            break
        time.sleep(0.05)
    cut.send_signal(signal.SIGTERM)
    out, _ = cut.communicate(timeout=300)
    assert cut.returncode == 3, out
    ck = json.loads((tmp_path / "cut" / "checkpoint.json").read_text())
    assert ck["state"]["steps"] > 0
    assert not (tmp_path / "cut" / "result.json").exists()
    # a fresh run into the same folder is refused: it would throw the checkpoint away
    again = _run([*SMALL, "--out", str(tmp_path / "cut")])
    again.communicate(timeout=120)
    assert again.returncode == 2
    # a copy resumed with a time limit it has already passed ends at once, as not relaxed
    # by the time limit, with the change of limit on record
    shutil.copytree(tmp_path / "cut", tmp_path / "short")
    short = _run(["--resume", str(tmp_path / "short"), "--time-limit-s", "1e-6"])
    out, _ = short.communicate(timeout=300)
    assert short.returncode == 0, out
    c = json.loads((tmp_path / "short" / "result.json").read_text())
    assert c["relaxed"] is False and c["relaxed_by"] == "time limit" and c["time_limit_s"] == 1e-6
    assert c["steps"] == ck["state"]["steps"]
    # the checkpoint records what the dry-run prices the rest of the run by
    assert ck["n_particles"] == c["n_particles"] and ck["box_factor"] == c["box_factor"]
    assert ck["bed_depth_factor"] == c["bed_depth_factor"]
    change, = json.loads(c["time_limit_changes"])
    # from the quick preset's 5 fall times of the column top, which the run had until then
    assert change["from_s"] == pytest.approx(5.0 * c["fall_time_s"], rel=1e-12) and change["to_s"] == 1e-6
    assert change["at_sim_time_s"] == pytest.approx(ck["state"]["steps"] * ck["dt_s"], rel=1e-12)
    res = _run(["--resume", str(tmp_path / "cut")])
    out, _ = res.communicate(timeout=600)
    assert res.returncode == 0, out
    ref.communicate(timeout=600)
    assert ref.returncode == 0
    a = json.loads((tmp_path / "ref" / "result.json").read_text())
    b = json.loads((tmp_path / "cut" / "result.json").read_text())
    assert b["resumed"] and b["relaxed"] and a["relaxed"]
    # provenance: the code version(s) that advanced the run, here one for both halves
    assert b["code_versions"] == b["code_version"] == a["code_versions"]
    assert b["n_particles"] == a["n_particles"]
    hist_a, hist_b = json.loads(a["phi_history"]), json.loads(b["phi_history"])
    n_cut = len(ck["state"]["phi_history"])
    assert n_cut >= 2 and hist_b[:n_cut] == hist_a[:n_cut] == ck["state"]["phi_history"]
    assert b["steps"] > ck["state"]["steps"]
    # the CPU time of the first segment is carried into the resumed run's
    assert 0 < ck["state"]["core_before_s"] <= c["core_s"] < b["core_s"]
    assert abs(b["phi_mean"] - a["phi_mean"]) < 0.03
