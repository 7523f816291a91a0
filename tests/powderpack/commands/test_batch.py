"""`powderpack batch`: its table is read, and refused with the file, row, column and value;
rows are selected and launched (MPI ranks, resume); finished rows are skipped; a dry run
prints the cost."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from analysis.errors import ParameterError
from powderpack.commands import batch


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


def test_batch_refuses_to_mix_adhesion_rules(tmp_path):
    """The adhesion scaling sets gamma, A_H, D_min and the quick S: a table is not continued
    in a folder whose rows ran (or are checkpointed) under another rule.  The refusal names
    the rows, both rules and the way out, and exits 2 before any set-up; a row at S = 1 (the
    same law under every rule) and a table that asks for the recorded rule pass."""
    table = tmp_path / "t.csv"
    table.write_text("name,sample,model\nold,i,none\nreal,i,none\nhalf,i,none\n")
    out = tmp_path / "out"
    for name, record in (("old", {"stiffness_scale": 0.005}),     # before the rule was recorded
                         ("real", {"adhesion_scaling": "none", "stiffness_scale": 1.0})):
        (out / name).mkdir(parents=True)
        (out / name / "result.json").write_text(json.dumps(record))
    (out / "half").mkdir()
    (out / "half" / "checkpoint.json").write_text(json.dumps(
        {"config": {"adhesion_scaling": "none", "stiffness_scale": None}}))
    rows = batch.read_table(table)
    with pytest.raises(ParameterError, match=r"2 row\(s\).*old \(none; the table asks for similar\), "
                                             r"half .*--set adhesion-scaling=none"):
        batch.check_rules(rows, out)
    batch.check_rules(batch.read_table(table, ["adhesion-scaling=none"]), out)
    batch.check_rules(rows[1:2], out)
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(table), "--dry-run",
                          "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "another adhesion scaling" in res.stderr, res.stdout + res.stderr
    assert "Traceback" not in res.stderr and res.stdout == ""


@pytest.mark.lammps
@pytest.mark.slow
def test_batch_skips_finished_rows(tmp_path):
    """A rerun of a batch does not redo rows whose result.json exists (and does not touch
    them); results.csv collects every finished row; a row failing as it runs (here: its
    checkpoint.json is cut short) is recorded with its error, which names the file, in
    failed.csv, the other rows still run, and the exit status is 1."""
    table = tmp_path / "t.csv"
    table.write_text("name,sample,psd_file,model,box_factor,bed_depth_factor,time_limit_s\n"
                     "done,i,,none,3.5,5,1e-3\nnew,i,,none,3.5,5,1e-3\n")
    out = tmp_path / "out"
    (out / "done").mkdir(parents=True)
    fake = {"sample": "i", "model": "none", "phi_mean": 0.5, "phi_std": 0.01, "relaxed": True,
            "adhesion_scaling": "similar", "stiffness_scale": 0.001}
    (out / "done" / "result.json").write_text(json.dumps(fake))
    before = (out / "done" / "result.json").stat().st_mtime_ns
    with open(table, "a") as fh:
        fh.write("broken,i,,none,3.5,5,1e-3\n")
    (out / "broken").mkdir()
    (out / "broken" / "checkpoint.json").write_text('{"config": {"sample": "i", "mo')
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(table), "--jobs", "2",
                          "--out", str(out), "--progress-minutes", "0.005"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 1, res.stdout + res.stderr
    import pandas as pd
    failed = pd.read_csv(out / "failed.csv")
    assert list(failed["name"]) == ["broken"]
    assert f"{out / 'broken' / 'checkpoint.json'} is unreadable" in failed["error"][0]
    assert "1 already finished, 2 to run" in res.stdout
    # the progress over the table: rows done, failed, running, left, and a finite ETA
    progress = [ln for ln in res.stdout.splitlines() if ln.startswith("[") and "running:" not in ln]
    assert len(progress) == 2 and all("ETA " in ln and "ETA ?" not in ln for ln in progress)
    assert any(ln.startswith("[2/3 done, ") and "new: ok" in ln for ln in progress)
    assert progress[-1].endswith("ETA 0 min")     # both rows ended: nothing left
    # every 0.3 s the running rows, each with the last line of its run.log
    lines = res.stdout.splitlines()
    assert any("running:" in ln and lines[k + 1].startswith("  new: ") for k, ln in enumerate(lines[:-1]))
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
    assert 100 < n < 1000 and scale == 0.001    # the quick rule's floor for i, adhesion scaled
    # steps = falls x the bed's fall time / dt, with the set-up's own fall time and step
    # (printed to 3 digits, so to 1e-2)
    from powderpack import deposit
    from powderpack.commands.batch import row_config

    s = deposit.prepare(row_config({"name": "small", "sample": "i", "model": "jkr+vdw",
                                    "box-factor": "3.5", "bed-depth-factor": "5"}))
    assert len(s.diameters_m) == n and dt == pytest.approx(s.dt_s, rel=1e-2)
    assert steps == pytest.approx(falls * s.fall_time_s / s.dt_s, rel=1e-2)
    assert particle_steps == pytest.approx(n * steps, rel=1e-2)
    assert 0 < core_h < 1
    assert "bad" in res.stdout and "box_factor=1" in res.stdout
    assert "core-hours expected" in res.stdout


# ------------------------------------------------------------- parameter tables ----

COLUMNS = ["sample", "model", "preset", "seed", "stiffness_scale", "box_factor"]
VALUES = {
    "sample": st.sampled_from(list("abcdefghi")),
    "model": st.sampled_from(["none", "jkr", "jkr+vdw"]),
    "preset": st.sampled_from(["quick", "paper"]),
    "seed": st.integers(0, 10 ** 6).map(str),
    "stiffness_scale": st.floats(1e-4, 1.0).map(repr),
    "box_factor": st.floats(2.0, 20.0).map(repr),
}


@st.composite
def tables(draw):
    n = draw(st.integers(1, 6))
    rows = []
    for k in range(n):
        row = {c: draw(VALUES[c]) for c in COLUMNS}
        row["seed"] = str(k)    # unique run names
        rows.append(row)
    return rows


def _write(path, rows, columns=COLUMNS):
    path.write_text(",".join(columns) + "\n" + "".join(
        ",".join(r[c] for c in columns) + "\n" for r in rows))


@settings(max_examples=40, deadline=None)
@given(rows=tables())
def test_valid_tables_parse(tmp_path_factory, rows):
    path = tmp_path_factory.mktemp("t") / "t.csv"
    _write(path, rows)
    parsed = batch.read_table(path)
    assert [p["sample"] for p in parsed] == [r["sample"] for r in rows]
    assert all(isinstance(p["seed"], int) and isinstance(p["stiffness-scale"], float) for p in parsed)


@settings(max_examples=40, deadline=None)
@given(rows=tables(), data=st.data())
def test_corrupted_tables_name_row_column_and_value(tmp_path_factory, rows, data):
    k = data.draw(st.integers(0, len(rows) - 1))
    col = data.draw(st.sampled_from(COLUMNS))
    bad = data.draw(st.sampled_from({"sample": ["z", "A1"], "model": ["lj", "hertz"],
                                     "preset": ["fast"], "seed": ["x", "1.5"],
                                     "stiffness_scale": ["-1", "0", "nan", "abc"],
                                     "box_factor": ["-3", "inf", "?"]}[col]))
    rows[k][col] = bad
    path = tmp_path_factory.mktemp("t") / "t.csv"
    _write(path, rows)
    with pytest.raises(ParameterError) as err:
        batch.read_table(path)
    msg = str(err.value)
    assert str(path) in msg and f"row {k + 1}" in msg and col in msg and repr(bad) in msg


def test_unknown_column_and_cli_exit_status(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("sample,model,speed\na,none,3\n")
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "batch", str(path), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert "speed" in res.stderr and str(path) in res.stderr


def test_last_progress_line_of_a_run_log(tmp_path):
    """The batch shows a running row's last progress line, not the command or a warning
    written after it; nothing before the first one or for a missing log."""
    from powderpack.commands.batch import last_progress_line

    log = tmp_path / "run.log"
    assert last_progress_line(log) is None
    log.write_text("# 2026-01-01 12:00:00 python -m powderpack.cli run\n")
    assert last_progress_line(log) is None
    log.write_text(log.read_text() + "x" * 5000 + "\n[i none quick] t = 1.0 ms  KE = 1e-13 J\n"
                   "[i none quick] t = 2.0 ms  KE = 5e-14 J  ETA ~3 min   \nwarning: something\n")
    assert last_progress_line(log) == "[i none quick] t = 2.0 ms  KE = 5e-14 J  ETA ~3 min"


def test_batch_progress_books_only_this_batch_of_a_resumed_row(tmp_path):
    """A row resumed from a checkpoint that had cost 1 core-hour, expected to need 0.5 more,
    finishes with core_s = 1.5 h in its result.json: the batch books 0.5 measured against
    0.5 expected: the ratio that corrects the ETA is 1, not 3, and the ETA is the two rows'
    1 h less the (here negligible) time elapsed. Once the batch has run past that, a
    running row's own ETA (its last progress line) is the batch's."""
    from powderpack import cost

    row = cost.RowCost(1000, 0.01, 1e-9, 5e-4, 2.0, 6.0, 1e6, 1e9, 1.0, 3.0,
                       steps_done=5e5, spent_core_hours=1.0, left_core_hours=0.5)
    progress = batch.BatchProgress([{"name": "r"}, {"name": "s"}], {"r": row, "s": row}, 0, 2,
                                   jobs=1, ranks=1)
    # its CPU time counts, not the 2 h of wall time it waited beside other runs
    (tmp_path / "result.json").write_text(json.dumps({"wall_s": 2 * 3600, "core_s": 1.5 * 3600}))
    progress.start("r", tmp_path / "run.log")
    assert progress.end("r", tmp_path, 0, stopping=False) == "ok"
    assert progress.measured_core_h == pytest.approx(0.5) and progress.expected_core_h == 0.5
    assert progress.status("r: ok").endswith("ETA 60 min")
    # the other row runs past its estimate: the batch waits at least what its line expects
    (tmp_path / "s.log").write_text("[s] t = 9.000 ms  wall 3.0 h  ETA ~3.5 h   \n")
    progress.t0 -= 5 * 3600.0
    progress.start("s", tmp_path / "s.log")
    assert progress.status("running:").endswith("ETA 3.5 h")


def test_an_interrupted_batch_ends_with_its_rest(tmp_path, monkeypatch):
    """A batch whose last row was interrupted does not claim "ETA 0 min": its last status
    says it stopped, and the exit message prices the rows still unfinished (here the
    interrupted one's 0.5 core-hours left and a fresh row's 2; the finished row is not
    counted) as --dry-run would: 2.5 core-hours, and on one job a wall time of 2.5 h."""
    from powderpack import cost

    row = cost.RowCost(1000, 0.01, 1e-9, 5e-4, 2.0, 6.0, 1e6, 1e9, 1.0, 3.0,
                       steps_done=5e5, spent_core_hours=1.0, left_core_hours=0.5)
    progress = batch.BatchProgress([{"name": "r"}], {"r": row}, 0, 1, jobs=1, ranks=1)
    progress.start("r", tmp_path / "run.log")
    assert progress.end("r", tmp_path, 3, stopping=True) == "interrupted (checkpoint kept)"
    assert progress.status("r: interrupted").endswith("ETA stopped")

    fresh = cost.RowCost(1000, 0.01, 1e-9, 5e-4, 2.0, 6.0, 1e6, 1e9, 2.0, 3.0)
    (tmp_path / "done").mkdir()
    (tmp_path / "done" / "result.json").write_text("{}")
    priced = []
    monkeypatch.setattr(batch, "estimate_rows", lambda rows, out: (
        priced.extend(r["name"] for r in rows) or {"r": row, "new": fresh}))
    rest = batch.rest_of_batch([{"name": "done"}, {"name": "r"}, {"name": "new"}], tmp_path, 1, 1)
    assert priced == ["r", "new"]
    assert rest == "left: 2 rows, 2.5 core-hours expected; wall time about 2.5 h with 1 job x 1 rank"
