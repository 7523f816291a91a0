"""One writer per folder: a batch holds its folder, a run its row folder, a row dies with
its batch, atomic writes never share a temporary, and a checkpoint's restart and json are
one pair."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
import types

import pytest

from analysis.atomic_write import temporary_name, write_csv_atomic
from analysis.errors import ParameterError
from powderpack import folder_lock
from powderpack.batch import runner
from powderpack.cli import main
from powderpack.deposit import checkpoint

HOLD = ("import sys, time\nfrom powderpack import folder_lock\n"
        "with folder_lock.held(sys.argv[1]):\n    print('held', flush=True)\n    time.sleep(60)\n")


@pytest.fixture
def holder(tmp_path):
    """A process (not this one) that holds the lock of a folder until the test ends."""
    procs = []

    def hold(folder):
        folder.mkdir(parents=True, exist_ok=True)
        proc = subprocess.Popen([sys.executable, "-c", HOLD, str(folder)], stdout=subprocess.PIPE,
                                text=True, cwd=os.getcwd())
        assert proc.stdout.readline().strip() == "held"
        procs.append(proc)
        return proc

    yield hold
    for proc in procs:
        proc.kill()
        proc.wait()


def test_a_second_batch_on_a_held_folder_names_the_holder(tmp_path, holder, monkeypatch, capsys):
    """While a batch holds --out, another batch on it exits 2 before any row starts, naming
    the holder's process id; the held folder's files are untouched."""
    from powderpack.commands import batch

    priced = types.SimpleNamespace(core_hours_left=1.0, spent_core_hours=0.0)
    monkeypatch.setattr(batch, "estimate_rows", lambda rows, out: {r["name"]: priced for r in rows})
    monkeypatch.setattr(batch, "print_cost_table", lambda *a: None)
    table = tmp_path / "t.csv"
    table.write_text("name,sample\nr,i\n")
    out = tmp_path / "out"
    proc = holder(out)
    (out / ".powderpack").touch()
    assert main(["batch", str(table), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"is in use by pid {proc.pid} " in err[0], err
    assert not (out / "r").exists() and not (out / "results.csv").exists()


def test_a_run_into_a_held_row_folder_is_refused(tmp_path, holder):
    """A run whose folder another process is running is refused, naming that process,
    before it reads the checkpoint there (no LAMMPS starts)."""
    from powderpack import deposit

    folder = tmp_path / "row"
    proc = holder(folder)
    with pytest.raises(ParameterError, match=f"run folder {folder} is in use by pid {proc.pid} "):
        deposit.run(None, folder, progress=False, resume=True)


def test_a_row_waits_for_the_run_of_an_ended_batch(tmp_path, holder):
    """The runner starts a row only once no process holds its folder (the run of a killed
    batch checkpointing); past its wait it names the holder."""
    folder = tmp_path / "row"
    proc = holder(folder)
    assert f"pid {proc.pid} " in runner.wait_for_lock(folder, timeout_s=0.2)
    proc.kill()
    proc.wait()
    assert runner.wait_for_lock(folder, timeout_s=5.0) is None


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie nobody reaped has ended)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl(PR_SET_PDEATHSIG) is Linux's")
def test_a_row_dies_with_its_batch_even_by_kill_9(tmp_path):
    """A stand-in batch starts a row the way the runner does and is killed with SIGKILL:
    the row gets SIGTERM (its run would checkpoint) and ends within seconds, not 60 s."""
    batch = (f"import os, subprocess, sys, time\nfrom powderpack.batch.runner import die_with\n"
             f"me = os.getpid()\n"
             f"row = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'], "
             f"preexec_fn=lambda: die_with(me))\nprint(row.pid, flush=True)\ntime.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, "-c", batch], stdout=subprocess.PIPE, text=True)
    row_pid = int(proc.stdout.readline())
    assert _alive(row_pid)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    end = time.time() + 10
    while _alive(row_pid) and time.time() < end:
        time.sleep(0.05)
    assert not _alive(row_pid)


def test_atomic_writers_never_share_a_temporary(tmp_path):
    """Two threads rewriting one results.csv 200 times each: every read sees one writer's
    whole table (a fixed temporary name gave empty or mixed files), no temporary is left."""
    target = tmp_path / "results.csv"
    tables = {w: [{"writer": w, "k": k} for k in range(50)] for w in ("a", "b")}
    wholes = {w: "writer,k\n" + "".join(f"{w},{k}\n" for k in range(50)) for w in tables}
    write_csv_atomic(target, tables["a"])
    seen, stop = set(), threading.Event()

    def write(w):
        for _ in range(200):
            write_csv_atomic(target, tables[w])

    def read():
        while not stop.is_set():
            seen.add(target.read_text().replace("\r\n", "\n"))

    reader = threading.Thread(target=read)
    reader.start()
    writers = [threading.Thread(target=write, args=(w,)) for w in tables]
    for t in writers:
        t.start()
    for t in writers:
        t.join()
    stop.set()
    reader.join()
    assert seen <= set(wholes.values()) and seen
    assert [p.name for p in tmp_path.iterdir()] == ["results.csv"]
    assert temporary_name(target) != temporary_name(target)


class FakeRunner:
    def write_restart(self, path):
        path.write_bytes(b"restart")


def _checkpointer(out):
    from powderpack.deposit import RunConfig

    s = types.SimpleNamespace(dt_s=1e-9, dt_eq13_s=1e-9, dt_capture_s=None, diameters_m=[1e-6] * 3,
                              preset=types.SimpleNamespace(box_factor=3.5, bed_depth_factor=5.0))
    return checkpoint.Checkpointer(FakeRunner(), out, RunConfig(sample="i"), s, True, 1, 10.0,
                                   checkpoint.RunClock(checkpoint.new_state(), 1))


def test_a_checkpoint_is_one_generation(tmp_path):
    """Each checkpoint writes checkpoint.<g>.restart, then checkpoint.json naming it, then
    removes the older restart; a new writer on the folder continues the count."""
    cp = _checkpointer(tmp_path)
    cp.write(checkpoint.new_state())
    cp.write(dict(checkpoint.new_state(), steps=100))
    saved = json.loads((tmp_path / "checkpoint.json").read_text())
    assert saved["generation"] == 2 and saved["restart"] == "checkpoint.2.restart"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint.2.restart", "checkpoint.json"]
    assert checkpoint.restart_file(tmp_path) == tmp_path / "checkpoint.2.restart"
    assert _checkpointer(tmp_path).generation == 2


def test_a_run_killed_between_restart_and_json_resumes_the_older_pair(tmp_path):
    """A restart of the next generation without its json (killed in between) is not used:
    the json names its own."""
    cp = _checkpointer(tmp_path)
    cp.write(checkpoint.new_state())
    (tmp_path / "checkpoint.2.restart").write_bytes(b"newer")
    assert checkpoint.restart_file(tmp_path) == tmp_path / "checkpoint.1.restart"


def test_a_mismatched_checkpoint_pair_is_refused_naming_both(tmp_path):
    """A json whose restart is missing, and (checkpoints without generations) a restart
    newer than its json, as a rename between the two left it: refused, naming the files."""
    ck = tmp_path / "checkpoint.json"
    ck.write_text(json.dumps({"generation": 4}))
    with pytest.raises(ParameterError, match=r"checkpoint.json names the restart checkpoint.4.restart, which is not"):
        checkpoint.restart_file(tmp_path)
    ck.write_text(json.dumps({"state": {}}))
    restart = tmp_path / "checkpoint.restart"
    restart.write_bytes(b"newer")
    # a restart of the next checkpoint, ten minutes after the json: refused
    os.utime(ck, ns=(time.time_ns() - 600 * 10 ** 9,) * 2)
    with pytest.raises(ParameterError, match=f"{restart} is newer than {ck}"):
        checkpoint.restart_file(tmp_path)
    os.utime(restart, ns=(time.time_ns() - 602 * 10 ** 9,) * 2)
    assert checkpoint.restart_file(tmp_path) == restart
    # a clone writes the committed pair within a second, in either order: accepted
    os.utime(restart, ns=(time.time_ns() - 599 * 10 ** 9,) * 2)
    assert checkpoint.restart_file(tmp_path) == restart


@pytest.mark.lammps
@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl(PR_SET_PDEATHSIG) is Linux's")
def test_kill_9_of_a_batch_stops_its_row_and_a_rerun_finishes_it(tmp_path):
    """A real batch is killed with SIGKILL while its row runs: the row checkpoints and
    ends (its folder's lock is free within a minute, its checkpoint is there), and the
    rerun of the batch resumes it to a result.json that results.csv agrees with."""
    table = tmp_path / "t.csv"
    table.write_text("name,sample,model,box_factor,bed_depth_factor,time_limit_s\nr,i,none,3.5,5,0.02\n")
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "powderpack.cli", "batch", str(table), "--out", str(out)]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.time() + 120
    while "--no-progress" not in folder_lock.holder(out / "r") and time.time() < end:
        time.sleep(0.1)
    assert "--no-progress" in folder_lock.holder(out / "r")    # the row's run holds its folder
    time.sleep(2.0)    # into its first chunks
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert runner.wait_for_lock(out / "r", timeout_s=120.0) is None
    assert (out / "r" / "checkpoint.json").exists() and not (out / "r" / "result.json").exists()
    table.write_text("name,sample,model,box_factor,bed_depth_factor,time_limit_s\nr,i,none,3.5,5,1e-3\n")
    res = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    import pandas as pd

    result = json.loads((out / "r" / "result.json").read_text())
    row = pd.read_csv(out / "results.csv").iloc[0]
    assert result["resumed"] and row["steps"] == result["steps"] and row["phi_mean"] == result["phi_mean"]
