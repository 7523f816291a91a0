"""`powderpack structure`: structure.json of a run (tests/data/run_small), and bad or
truncated dumps refused naming the file."""
from __future__ import annotations

import json
import shutil

from powderpack.cli import main as cli_main
from tests.helpers.data import RUN_SMALL


def test_command_writes_structure_json(tmp_path, capsys):
    """``powderpack structure DIR --json`` prints one object per run with the two headline
    numbers and writes structure.json beside the dump: tests/data/run_small (30 spheres,
    no result.json, so D_max is the material's and the labels are empty), every sphere
    counted once."""
    run = tmp_path / "small"
    shutil.copytree(RUN_SMALL, run)
    assert cli_main(["structure", str(run), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out) == 1 and {"mean_coordination", "voronoi_phi_mean"} <= set(out[0])
    assert out[0]["n_particles"] == 30 and out[0]["sample"] is None
    saved = json.loads((run / "structure.json").read_text())
    assert saved["mean_coordination"] == out[0]["mean_coordination"]


def test_bad_or_truncated_dump_exit_2_naming_the_file(tmp_path, capsys):
    """A dump cut inside its first frame, a file that is not a dump, a folder without
    final.dump and a bad window: exit status 2 and a message naming the file or value."""
    lines = (RUN_SMALL / "final.dump").read_text().splitlines()    # 9 header lines, 30 atoms
    cases = {"truncated": "\n".join(lines[:20]) + "\n", "garbage": "not a dump\n"}
    for name, text in cases.items():
        run = tmp_path / name
        run.mkdir()
        (run / "final.dump").write_text(text)
        assert cli_main(["structure", str(run), "--no-write"]) == 2
        err = capsys.readouterr().err
        assert err.startswith("powderpack structure: error:") and str(run / "final.dump") in err
        assert not (run / "structure.json").exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert cli_main(["structure", str(empty)]) == 2
    assert f"{empty}: no final.dump" in capsys.readouterr().err
    assert cli_main(["structure", str(empty), "--window", "0.7", "0.3"]) == 2
    assert "--window 0.7 0.3" in capsys.readouterr().err
