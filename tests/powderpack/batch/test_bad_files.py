"""Bad files and full disks: a corrupt record is named and costs only its row, output
errors are one line, material files and parameter tables are read strictly, and the
small refusals (invalid rows, empty results, absurd inputs)."""
from __future__ import annotations

import errno
import json
import math
import types

import pytest

from analysis.atomic_write import write_json_atomic
from analysis.errors import ParameterError
from analysis.model.material import GLASS, load_material
from analysis.paths import GLASS_CSV
from powderpack import cost
from powderpack.batch import plan, progress, table
from powderpack.cli import main
from powderpack.deposit import checkpoint, record

# ------------------------------------------------------------- corrupt records ----


def _truncated(path, record_=None):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record_ or {"phi_mean": 0.5, "state": {"steps": 1}})[:17])
    return path


def test_a_truncated_checkpoint_is_named_and_resume_exits_2(tmp_path, capsys):
    """`run --resume` of a folder whose checkpoint.json is cut short: exit 2, one line that
    names the file (not a JSONDecodeError traceback); nothing starts."""
    ck = _truncated(tmp_path / "r" / "checkpoint.json")
    (tmp_path / "r" / ".powderpack").touch()
    with pytest.raises(ParameterError, match=f"{ck} is unreadable"):
        checkpoint.read_checkpoint(tmp_path / "r")
    assert main(["run", "--resume", str(tmp_path / "r"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(ck) in err[0] and "Traceback" not in err[0]


def test_an_unreadable_result_is_set_aside_and_its_row_runs_again(tmp_path):
    """A batch moves an unreadable result.json to result.json.unreadable (the row runs
    again from scratch, a line says so); collecting, the rule check and the cost skip it,
    and the readable rows are collected as they are."""
    rows = [{"name": "bad"}, {"name": "good"}]
    _truncated(tmp_path / "bad" / "result.json")
    (tmp_path / "good").mkdir()
    write_json_atomic(tmp_path / "good" / "result.json", {"phi_mean": 0.5})
    assert plan.collect(tmp_path, rows) == [{"phi_mean": 0.5, "name": "good"}]
    assert plan.recorded_rule(tmp_path / "bad") is None
    lines = plan.set_aside_unreadable(rows, tmp_path)
    assert len(lines) == 1 and lines[0].startswith("row bad: ") and "result.json" in lines[0]
    assert not (tmp_path / "bad" / "result.json").exists()
    assert (tmp_path / "bad" / "result.json.unreadable").exists()
    assert plan.set_aside_unreadable(rows, tmp_path) == []


def test_a_failed_row_reports_what_it_said_not_its_command(tmp_path):
    """failed.csv's error is the last line the row wrote after its command line; a row
    that wrote nothing is described by how it ended."""
    log = tmp_path / "run.log"
    log.write_text("# 2026-01-01 00:00:00 python -m powderpack.cli run --out x\nold error\n"
                   "# 2026-01-02 00:00:00 python -m powderpack.cli run --resume x\n")
    assert progress.last_error(log, -9) == "killed by SIGKILL, with no output"
    assert progress.last_error(log, 1) == "exit status 1, with no output"
    with open(log, "a") as fh:
        fh.write("powderpack run: error: x/checkpoint.json is unreadable\n\n")
    assert progress.last_error(log, 2) == "powderpack run: error: x/checkpoint.json is unreadable"

# ----------------------------------------------------------- output errors ----


def test_a_full_disk_keeps_the_finished_result(tmp_path, monkeypatch, capsys):
    """On a full disk the finished result waits in memory and is written when space
    returns; if it never does, a copy goes to the temporary folder and the error names
    it. No empty result.json, no temporary is left."""
    fails = {"left": 2}
    real = record.write_json_atomic

    def full(path, data):
        if fails["left"] > 0 and path.name == "result.json":
            fails["left"] -= 1
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, data)

    monkeypatch.setattr(record, "write_json_atomic", full)
    monkeypatch.setattr(record, "FULL_DISK_RETRY_S", 0.0)
    record.write_result(tmp_path, {"phi_mean": 0.42})
    assert json.loads((tmp_path / "result.json").read_text()) == {"phi_mean": 0.42}
    assert "disk full" in capsys.readouterr().err
    fails["left"] = 10 ** 6
    monkeypatch.setattr(record, "FULL_DISK_WAIT_S", 0.0)
    (tmp_path / "result.json").unlink()
    with pytest.raises(OSError) as exc:
        record.write_result(tmp_path, {"phi_mean": 0.43})
    assert exc.value.errno == errno.ENOSPC and not (tmp_path / "result.json").exists()
    spare = exc.value.strerror.rsplit(" ", 1)[-1]
    assert json.loads(open(spare).read()) == {"phi_mean": 0.43}
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_write_that_fails_midway_leaves_the_good_file(tmp_path, monkeypatch):
    """A write that runs out of space after some bytes: the old file stays whole and no
    temporary is left beside it."""
    from analysis import atomic_write

    good = atomic_write.write_text_atomic(tmp_path / "results.csv", "name\nr\n")

    class Full:
        def __init__(self, fh):
            self.fh = fh

        def write(self, text):
            self.fh.write(text[:3])
            raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError):
        with atomic_write.atomic_open(good) as fh:
            Full(fh).write("name\nr\ns\n")
    assert good.read_text() == "name\nr\n"
    assert [p.name for p in tmp_path.iterdir()] == ["results.csv"]


@pytest.mark.parametrize("code,status,says", [(errno.ENOSPC, 3, "the disk is full"),
                                              (errno.EACCES, 2, "Permission denied"),
                                              (errno.EROFS, 2, "Read-only file system")])
def test_output_errors_are_one_line(monkeypatch, capsys, code, status, says):
    """A command that cannot write: one line naming the file, exit 2 (3 for a full disk,
    where work may have been done)."""
    from powderpack.commands import table as table_cmd

    def cannot(args):
        raise OSError(code, {errno.ENOSPC: "No space left on device", errno.EACCES: "Permission denied",
                             errno.EROFS: "Read-only file system"}[code], "out/results.csv")

    monkeypatch.setattr(table_cmd, "run", cannot)
    assert main(["table", "x.csv"]) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot write out/results.csv" in err[0] and says in err[0]

# --------------------------------------------------------------- materials ----


GLASS_ROWS = [line for line in GLASS_CSV.read_text().splitlines() if not line.startswith("#")]


def _material(tmp_path, lines, encoding="utf-8"):
    path = tmp_path / "m.csv"
    path.write_bytes("\n".join(lines).encode(encoding) + b"\n")
    return path


def test_material_units_are_converted(tmp_path):
    """63,GPa is 63e9 Pa; 2.5 g/cm^3 is 2500 kg/m^3; 0.165 nm is 1.65e-10 m."""
    rows = [r.replace("63e9,Pa", "63,GPa").replace("2500,kg/m^3", "2.5,g/cm^3")
            .replace("1.65e-10,m", "0.165,nm") for r in GLASS_ROWS]
    mat = load_material(_material(tmp_path, rows))
    assert mat.youngs_pa == pytest.approx(63e9, rel=1e-15) and mat.density_kg_m3 == pytest.approx(2500.0)
    assert mat.d_min_m == pytest.approx(1.65e-10, rel=1e-15)
    assert mat.replace(youngs_pa=GLASS.youngs_pa, density_kg_m3=GLASS.density_kg_m3,
                       d_min_m=GLASS.d_min_m) == GLASS


@pytest.mark.parametrize("edit,says", [
    (lambda rows: [rows[0].replace("symbol", "sym")] + rows[1:], "no column symbol"),
    (lambda rows: [r.replace("0.24", "point two") for r in rows], r"row 3 \(nu\): value 'point two' is not a number"),
    (lambda rows: [r.replace(",0.24,1", ",0.24") for r in rows], "row 3: 4 fields expected"),
    (lambda rows: [r.replace("63e9,Pa", "63,psi") for r in rows], r"row 2 \(Y\): unit 'psi' is not one of Pa"),
    (lambda rows: rows[:4], "no value for mu, gamma, A_H, D_min, D_max, g"),
    (lambda rows: rows[:1], "no value for rho_p"),
    (lambda rows: [], "no column symbol, value, unit"),
    (lambda rows: rows + [rows[2]], "row 10: Y given twice"),
])
def test_a_bad_material_file_is_refused_naming_it(tmp_path, edit, says):
    """A missing column, a non-numeric value, a short row, a unit that is not the
    parameter's, a partial or empty file: refused naming the file and row, never read as
    glass."""
    path = _material(tmp_path, edit(list(GLASS_ROWS)))
    with pytest.raises(ParameterError, match=f"material file {path}.*{says}"):
        load_material(path)


def test_a_material_path_that_is_not_a_utf8_table(tmp_path):
    with pytest.raises(ParameterError, match="is not UTF-8 text"):
        load_material(_material(tmp_path, [GLASS_ROWS[0], "Young's modulus \u00e9,Y,63e9,Pa"], "latin-1"))
    with pytest.raises(ParameterError, match="is a folder, not a table"):
        load_material(tmp_path)

# ------------------------------------------------------------------ tables ----


def _table(tmp_path, text, encoding="utf-8"):
    path = tmp_path / "t.csv"
    path.write_bytes(text.encode(encoding))
    return path


@pytest.mark.parametrize("text,says", [
    ("name,sample\nr,i,extra\n", "row 1 has 3 fields, the header 2"),
    ("name,sample,seed\nr,i\n", "row 1 has 2 fields, the header 3"),
    ("sample,sample\ni,h\n", "columns 'sample' and 'sample' are one option"),
    ("sample,box_factor,box-factor\ni,3,4\n", "columns 'box_factor' and 'box-factor' are one option"),
    ("sample,box_factor\ni,3_5\n", "'3_5' is not a float"),
    ("sample,seed\ni,1e20\n", "'1e20' is not a whole number below 2\\^53"),
    ("sample,seed\ni,0x10\n", "'0x10' is not a int"),
])
def test_a_table_is_read_strictly(tmp_path, text, says):
    """An extra or missing field, two columns of one option, '3_5' (Python's float reads
    35), a seed a float would round, hexadecimal: refused naming the row or columns."""
    with pytest.raises(ParameterError, match=says):
        table.read_table(_table(tmp_path, text))


def test_a_bed_of_one_size_released_with_drag(tmp_path):
    """A row of one size (diameter-um, no sample) is a row; its default folder name says
    the size, the release speed and the drag law; a drag law the fix does not know and a
    row with no size source at all are refused naming the row."""
    rows = table.read_table(_table(tmp_path, "diameter-um,model,release-velocity,air-drag\n"
                                             "20,jkr,1,stokes\n5,jkr+vdw,,off\n"))
    assert [r["name"] for r in rows] == ["d20um_jkr_quick_s1_u1_stokes", "d5um_jkrvdw_quick_s1"]
    assert rows[0]["diameter-um"] == 20.0 and rows[0]["release-velocity"] == "1"
    with pytest.raises(ParameterError, match="row 1, column 'air-drag': unknown value 'epstein'"):
        table.read_table(_table(tmp_path, "sample,air-drag\ni,epstein\n"))
    with pytest.raises(ParameterError, match="row 1 names no sample, psd-file, diameter-um"):
        table.read_table(_table(tmp_path, "model,seed\njkr,1\n"))


def test_exact_seeds_and_a_byte_order_mark(tmp_path):
    """A seed past 2^53 written in digits is kept exactly; a UTF-8 byte-order mark (as
    spreadsheets write) is accepted; a non-UTF-8 table is refused naming it."""
    (row,) = table.read_table(_table(tmp_path, "\ufeffname,sample,seed\nr,i,9007199254740993\n"))
    assert row["seed"] == 2 ** 53 + 1 and row["name"] == "r"
    with pytest.raises(ParameterError, match="is not UTF-8 text"):
        table.read_table(_table(tmp_path, "name,sample\nr\u00e9,i\n", "latin-1"))


def test_checkpoint_minutes_nan_is_refused(tmp_path):
    """nan > 0 is False and nan <= 0 too: --checkpoint-minutes nan would never checkpoint."""
    from powderpack import deposit

    for minutes in (math.nan, math.inf, 0.0):
        with pytest.raises(ParameterError, match="--checkpoint-minutes=.* must be a positive number"):
            deposit.run(None, tmp_path / "r", checkpoint_minutes=minutes)
    assert not (tmp_path / "r").exists()

# ------------------------------------------------------------ small ones ----


def test_rows_known_invalid_stop_the_batch_before_any_row(tmp_path, monkeypatch, capsys):
    """A row the cost table cannot price (an invalid set-up or a price past reason): exit
    2 naming it, and no row folder is made."""
    from powderpack.commands import batch

    ok = types.SimpleNamespace(core_hours_left=1.0, spent_core_hours=0.0)
    monkeypatch.setattr(batch, "estimate_rows", lambda rows, out: {"a": ok, "b": "box_factor=1 too small"})
    monkeypatch.setattr(batch, "print_cost_table", lambda *a: None)
    path = _table(tmp_path, "name,sample\na,i\nb,i\n")
    assert main(["batch", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "1 row cannot run (b, see above)" in err[0]
    assert not (tmp_path / "out" / "a").exists()


def test_a_row_priced_past_reason_is_refused():
    """A row expected at 80,000 core-hours (a PSD file in the wrong unit) is not run: the
    limit is five times the paper preset's largest row."""
    row = cost.RowCost(n_particles=10 ** 6, stiffness_scale=1.0, dt_s=1e-10, fall_time_s=0.01,
                       expected_falls=2.0, limit_falls=5.0, steps=2e8, particle_steps=2e14,
                       core_hours=8e4, core_hours_limit=2e5)
    assert "expected 80,000 core-hours" in cost.refusal(row)
    assert cost.refusal(row.__class__(**{**row.__dict__, "core_hours": 1800.0})) is None


def test_table_of_an_interrupted_batch_is_one_line(tmp_path, capsys):
    """An interrupted batch's results.csv has no row yet: `table` says so, exit 2."""
    from analysis.atomic_write import write_csv_atomic

    empty = write_csv_atomic(tmp_path / "results.csv", [])
    assert main(["table", str(empty)]) == 2
    assert capsys.readouterr().err.strip() == f"powderpack table: error: results table {empty} holds no finished run yet"


@pytest.mark.parametrize("argv,says", [
    (["restitution", "--d", "4", "--v", "1e300"], "v=1e+300 m/s is above 100 m/s"),
    (["capture", "--d1", "4", "--d2", "4", "--gap-nm", "1e9"], "gap-nm=1e+09 must be below the van der Waals cut-off"),
])
def test_absurd_two_particle_inputs_exit_2(capsys, argv, says):
    """Before LAMMPS starts: one line naming the value and the range."""
    assert main(argv) == 2
    assert says in capsys.readouterr().err


def test_restitution_has_no_target_where_adhesion_matters():
    """The target e is Eq. 2's alone; it holds where the snap-in energy is a small part of
    the impact's (1/2 m/2 v^2). At 1e-6 m/s, 4 um, jkr+vdw, it is 1e11 times it: no
    target. Without adhesion the share is 0."""
    from powderpack.commands.restitution import ADHESION_NEGLIGIBLE, adhesion_share
    from analysis.model import collision

    d, v = 4e-6, 1e-6
    m_eff = GLASS.density_kg_m3 * math.pi / 6 * d ** 3 / 2
    share = adhesion_share(d, v, "jkr+vdw", GLASS)
    assert share == pytest.approx(collision.snap_in_energy(d / 2, d / 2, "jkr+vdw", GLASS)
                                  / (0.5 * m_eff * v * v), rel=1e-12)
    assert share > 1e10 * ADHESION_NEGLIGIBLE
    assert adhesion_share(d, v, "none", GLASS) == 0.0


@pytest.mark.lammps
def test_capture_says_time_cap_not_fail(capsys):
    """Two 1000 um spheres are still moving when the check stops following them (1 ms):
    the verdict is "no verdict" at the time cap, not FAIL."""
    status = main(["capture", "--d1", "1000", "--d2", "1000", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert status == 1 and out["at_rest"] is False and out["verdict"].startswith("NO VERDICT: still moving")


def test_progress_minutes_nan_is_refused(tmp_path, capsys):
    """--progress-minutes nan would print never or always: exit 2 before anything runs."""
    path = _table(tmp_path, "name,sample\nr,i\n")
    assert main(["batch", str(path), "--progress-minutes", "nan", "--out", str(tmp_path / "o")]) == 2
    assert "--progress-minutes=nan must be a number >= 0" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
