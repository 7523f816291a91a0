"""`powderpack contacts`: the contact network of a run's dumps, followed by atom ID."""
from __future__ import annotations

import numpy as np
import pytest

from tests.helpers.beds import bed_with_visitors, write_dump
from tests.helpers.cli import run_cli


def test_contacts_of_dumps_follow_atom_ids(tmp_path):
    """`powderpack contacts` on three dumps of the bed with visitors (44 contacts): the
    second is the bed slid by (0.3 R, 7.1 R - L, 0.5 R) and written in reverse ID order,
    so no contact changes and the mean shift is that slide; in the third A is lifted by
    1 % of R, which breaks its 4 contacts.  Dumps with other IDs are refused (exit 2)."""
    from analysis.sample.packing import contacts_of_dumps

    R = 1e-5
    pos, rad, L, hollow = bed_with_visitors(R)
    box = [(0.0, L), (0.0, L), (0.0, 1e-3)]
    n = len(rad)
    write_dump(tmp_path / "a.dump", pos, rad, 0, box)
    shift = np.array([0.3 * R, 7.1 * R - L, 0.5 * R])
    rev = np.arange(n)[::-1]
    write_dump(tmp_path / "b.dump", (pos + shift)[rev], rad[rev], 10, box, ids=rev + 1)
    lifted = pos + shift
    lifted[16, 2] += 0.01 * R
    write_dump(tmp_path / "c.dump", lifted, rad, 20, box)
    rows = contacts_of_dumps([tmp_path / f"{k}.dump" for k in "abc"])
    assert [r["n_contacts"] for r in rows] == [44, 44, 40]
    assert rows[0]["made"] is None and (rows[1]["made"], rows[1]["broken"]) == (0, 0)
    assert (rows[2]["made"], rows[2]["broken"]) == (0, 4)
    # the slide across the periodic boundary, as a minimum image: 7.1 R - L = -0.9 R
    assert rows[1]["mean_shift_m"] == pytest.approx([0.3 * R, 7.1 * R - L, 0.5 * R], rel=1e-9)
    assert run_cli(["contacts", str(tmp_path / "a.dump"), str(tmp_path / "c.dump")]) == 0
    write_dump(tmp_path / "d.dump", pos, rad, 30, box, ids=np.arange(n) + 100)
    assert run_cli(["contacts", str(tmp_path / "a.dump"), str(tmp_path / "d.dump")]) == 2
