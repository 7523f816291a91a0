"""No user string reaches the LAMMPS command parser unquoted, every row writes inside
--out in a folder of its own, and a folder that is not powderpack's is not written into."""
from __future__ import annotations

import csv

import pytest

from analysis.errors import ParameterError
from powderpack import output_folder
from powderpack.batch import plan, table
from powderpack.cli import main


def _table(path, names, extra=""):
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["name", "sample"])
        writer.writerows([n, "i"] for n in names)
    return path


HOSTILE = ["p/particles.data\nshell touch /tmp/i47_owned\nprint done", "shell touch x", "a b",
           "a$x", "a'b", 'a"b', "..", "../escape", "/abs/path", ".", "./x", ".hidden",
           "results.csv", ".powderpack.lock", "a;b", "a#b", "a*b"]


@pytest.mark.parametrize("name", HOSTILE)
def test_a_row_name_outside_the_safe_pattern_is_refused(tmp_path, name):
    """A newline, 'shell', a space, '$', a quote, '..', a '/', a leading dot or the name of
    a batch file: the table is refused naming the row, before anything runs."""
    with pytest.raises(ParameterError, match=r"row 1: run name .* is not a folder name"):
        table.read_table(_table(tmp_path / "t.csv", [name]))


def test_a_hostile_row_exits_2_and_runs_nothing(tmp_path, capsys):
    """The row of the issue (a newline and `shell touch`) gives exit 2 and one error line;
    the file the shell would touch is not created and --out is not made."""
    victim = tmp_path / "owned"
    path = _table(tmp_path / "t.csv", [f"p\nshell touch {victim}\nprint done"])
    assert main(["batch", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a folder name" in err[0]
    assert not victim.exists() and not (tmp_path / "out").exists()


def test_safe_names_and_their_aliases():
    """The documented pattern takes the names the study uses; two names that differ only in
    case would share a folder on a case-blind file system and are refused."""
    for name in ("i_jkrvdw_quick_s1", "d+h-2.5", "A_1", "-x"):
        assert table.check_row_name(name, "t") == name


def test_names_equal_but_for_case_are_one_folder(tmp_path):
    with pytest.raises(ParameterError, match="row 2: duplicate run name 'X'"):
        table.read_table(_table(tmp_path / "t.csv", ["x", "X"]))


def test_a_default_name_from_a_psd_file_is_checked(tmp_path):
    """A row without a name takes its PSD file's stem: 'my psd' holds a space."""
    psd = tmp_path / "my psd.csv"
    psd.write_text("d_um,q3\n1,1\n")
    path = tmp_path / "t.csv"
    path.write_text(f"psd_file\n{psd}\n")
    with pytest.raises(ParameterError, match="run name 'my psd_"):
        table.read_table(path)


def test_a_row_folder_must_lie_inside_out(tmp_path):
    """A link in --out that points elsewhere is not the row's folder; rows that resolve to
    one folder are refused naming both."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "r").symlink_to(tmp_path)
    with pytest.raises(ParameterError, match="row 'r': its folder .* is not inside --out"):
        plan.check_row_folders([{"name": "r"}], out)
    (out / "s").symlink_to(out / "t")
    with pytest.raises(ParameterError, match="rows 't' and 's' share the folder"):
        plan.check_row_folders([{"name": "t"}, {"name": "s"}], out)
    plan.check_row_folders([{"name": "a"}, {"name": "b"}], out)


def test_lammps_paths_are_quoted_or_refused(tmp_path):
    """A path goes to LAMMPS in triple quotes; a character no quote protects (a newline, a
    double quote, '*' or '%', which LAMMPS reads as the step or the rank) is refused."""
    from powderpack.engine import lammps_path

    assert lammps_path(tmp_path / "a b$x#'&") == f'"""{tmp_path}/a b$x#\'&"""'
    for bad in ("a\nshell touch x", 'a"b', "a*b", "a%b"):
        with pytest.raises(ParameterError, match="LAMMPS cannot take in a file name"):
            lammps_path(tmp_path / bad)


@pytest.mark.lammps
def test_lammps_writes_and_reads_a_path_with_a_space_dollar_and_quote(tmp_path):
    """LAMMPS itself writes and reads back files in a folder named "a b$x'c" (no variable
    substitution, one argument), through the same commands a deposition uses."""
    from powderpack.deposit.instance import write_dump
    from powderpack.engine import lammps_path, new_lammps

    folder = tmp_path / "a b$x'c #d"
    folder.mkdir()
    lmp = new_lammps()
    lmp.commands_string("units si\natom_style sphere\nregion box block 0 1 0 1 0 1\n"
                        "create_box 1 box\ncreate_atoms 1 single 0.5 0.5 0.5\n")
    write_dump(lmp, folder / "x.dump", "id x y z")
    lmp.command(f"write_data {lammps_path(folder / 'p.data')}")
    lmp.command("clear")
    lmp.commands_string(f"units si\natom_style sphere\nread_data {lammps_path(folder / 'p.data')}")
    assert lmp.get_natoms() == 1
    lmp.close()
    assert sorted(p.name for p in folder.iterdir()) == ["p.data", "x.dump"]


def test_an_unrelated_out_folder_is_refused_unless_forced(tmp_path, capsys):
    """A non-empty folder without the marker: exit 2 naming it, nothing written there;
    --force lets the check pass."""
    out = tmp_path / "mine"
    out.mkdir()
    (out / "results.csv").write_text("precious\n")
    (out / "notes.txt").write_text("mine\n")
    path = _table(tmp_path / "t.csv", ["r"])
    assert main(["batch", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds no powderpack output" in err[0] and str(out) in err[0]
    assert (out / "results.csv").read_text() == "precious\n"
    assert not (out / output_folder.MARKER).exists()
    assert output_folder.check(out, force=True) == out


def test_a_batch_folder_from_before_the_marker_is_recognised(tmp_path):
    """A folder with a row's run.log (only a batch writes one) is a batch's, whatever else
    it holds (a summary.csv, a log); a results.csv alone is not. Marking a folder makes it
    powderpack's."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.csv").write_text("name\n")
    with pytest.raises(ParameterError, match="holds no powderpack output"):
        output_folder.check(out, signs=["r/run.log"])
    (out / "r").mkdir()
    (out / "r" / "run.log").write_text("# 2026-01-01 00:00:00 run\n")
    (out / "summary.csv").write_text("x\n")
    output_folder.check(out, signs=["r/run.log"])
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine\n")
    output_folder.mark(other)
    output_folder.check(other)
    assert (other / ".powderpack").exists()


def test_out_at_a_file_is_one_line(tmp_path, capsys):
    """--out naming a file: exit 2, one line that says so."""
    target = tmp_path / "afile"
    target.write_text("x")
    assert main(["batch", str(_table(tmp_path / "t.csv", ["r"])), "--out", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"powderpack batch: error: --out {target} is a file, not a folder"]


@pytest.mark.lammps
def test_a_run_into_an_unrelated_folder_is_refused(tmp_path):
    """`run --out` at someone's non-empty folder: refused naming it, before LAMMPS writes
    log.lammps or particles.data there."""
    from powderpack import deposit
    from tests.helpers.deposition import small_config

    out = tmp_path / "theirs"
    out.mkdir()
    (out / "final.dump").write_text("theirs\n")
    with pytest.raises(ParameterError, match=f"--out {out} is not empty and holds no powderpack output"):
        deposit.run(small_config(), out, progress=False)
    assert sorted(p.name for p in out.iterdir()) == ["final.dump"]


@pytest.mark.lammps
@pytest.mark.slow
def test_a_deposition_runs_in_a_folder_named_with_space_dollar_and_quote(tmp_path):
    """A whole (tiny) run, checkpoints included, in a folder named "a b$x'c": the
    particles.data it reads, the restarts and dumps it writes keep that name."""
    import subprocess
    import sys

    out = tmp_path / "a b$x'c" / "r"
    res = subprocess.run([sys.executable, "-m", "powderpack.cli", "run", "--sample", "i", "--model", "none",
                          "--box-factor", "3.5", "--bed-depth-factor", "5", "--time-limit-s", "2e-4",
                          "--checkpoint-minutes", "0.001", "--no-progress", "--out", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
    names = {p.name for p in out.iterdir()}
    assert {"result.json", "final.dump", "particles.data", "log.lammps", ".powderpack"} <= names
    assert any(n.startswith("checkpoint.") and n.endswith(".restart.done") for n in names)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a b$x'c"]


def test_a_run_folder_lammps_cannot_name_is_refused_first(tmp_path):
    """`run --out` at a folder with '*' (LAMMPS's step wildcard): refused before the
    set-up, nothing written."""
    from powderpack import deposit

    with pytest.raises(ParameterError, match="LAMMPS cannot take in a file name"):
        deposit.run(None, tmp_path / "a*b", progress=False, resume=True)
    assert list(tmp_path.iterdir()) == []
