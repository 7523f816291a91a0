"""Interrupted runs resume; bad tables are refused with the file, row and value."""
from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time

import pytest
from hypothesis import given, settings, strategies as st

from analysis.errors import ParameterError
from powderpack.commands import batch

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
    assert abs(b["phi_mean"] - a["phi_mean"]) < 0.03


# ------------------------------------------------------- parameter tables ----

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


def test_every_subcommand_prints_its_help(capsys):
    """`powderpack CMD --help` exits 0 and names the command for every subcommand: argparse
    %-formats each help string, so a bare '%' in one crashes `run --help` and
    `particles --help`."""
    from powderpack.cli import build_parser, main
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    assert len(sub.choices) >= 12
    for name in sub.choices:
        with pytest.raises(SystemExit) as exc:
            main([name, "--help"])
        assert exc.value.code == 0, name
        assert f"powderpack {name}" in capsys.readouterr().out, name
