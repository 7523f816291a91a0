"""`powderpack phi`: Eq. 11 and the exact slab of a dump, and the time series of a run's
snapshots."""
from __future__ import annotations

import json

import numpy as np
import pytest

from tests.helpers.beds import PI6, sc_lattice, write_dump
from tests.helpers.cli import run_cli


def test_phi_command(capsys, tmp_path):
    pos, rad, L = sc_lattice()
    f = tmp_path / "bed.dump"
    write_dump(f, pos, rad, 10, [(0.0, L), (0.0, L), (0.0, 1e-3)])
    assert run_cli(["phi", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["eq11"]["phi_mean"] == pytest.approx(PI6, rel=1e-12)
    assert out["exact"]["phi_mean"] == pytest.approx(PI6, rel=1e-9)
    assert run_cli(["phi", str(f), "--window", "0.32", "0.38"]) == 0
    assert "Eq. 11" in capsys.readouterr().out
    assert run_cli(["phi", str(tmp_path / "none.dump")]) == 2
    assert capsys.readouterr().err.startswith("powderpack phi: error:")


def test_phi_command_time_series(capsys, tmp_path):
    # a run folder's snapshots: one row per dump, t = step x dt_s of its result.json
    pos, rad, L = sc_lattice()
    box = [(0.0, L), (0.0, L), (0.0, 1e-3)]
    snaps = tmp_path / "run" / "snapshots"
    snaps.mkdir(parents=True)
    (tmp_path / "run" / "result.json").write_text(json.dumps({"dt_s": 2e-10}))
    write_dump(snaps / "snap_000.dump", pos, rad, 0, box)
    flight = pos.copy()
    flight[np.argmax(pos[:, 2])] += [0.0, 0.0, 1e-4]   # one sphere in flight, out of the bed
    write_dump(snaps / "snap_001.dump", flight, rad, 5000, box)
    dumps = [str(snaps / "snap_000.dump"), str(snaps / "snap_001.dump")]
    assert run_cli(["phi", *dumps, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["time_s"] for r in rows] == pytest.approx([0.0, 1e-6], rel=1e-12)
    # the bed is the same simple cubic one in both: pi/6, z_max = 10 layers
    assert [r["eq11"]["phi_mean"] for r in rows] == pytest.approx([PI6, PI6], rel=1e-12)
    assert [r["n_airborne"] for r in rows] == [0, 1]
    assert rows[1]["eq11"]["z_max_m"] == pytest.approx(10 * 2e-5, rel=1e-12)
    assert run_cli(["phi", *dumps, "--dt-s", "1e-9"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 3 and out[2].split()[2] == "0.005"    # 5000 steps x 1 ns, in ms
    assert run_cli(["phi", *dumps, "--dt-s", "0"]) == 2
    assert "--dt-s 0.0" in capsys.readouterr().err
    assert run_cli(["phi", dumps[0], str(tmp_path / "none.dump")]) == 2
    assert "none.dump" in capsys.readouterr().err
