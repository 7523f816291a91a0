"""analysis.atomic_write: a file is replaced whole or left as it was."""
from __future__ import annotations

import json

import pytest

from analysis.atomic_write import replacing, write_csv_atomic, write_json_atomic, write_text_atomic


def test_writes_replace_the_target_and_leave_no_temporary(tmp_path):
    f = tmp_path / "r.json"
    write_json_atomic(f, {"a": 1, "b": [1, 2]})
    assert f.read_text() == json.dumps({"a": 1, "b": [1, 2]}, indent=1)
    table = write_csv_atomic(tmp_path / "t.csv", [{"a": 1}, {"b": 2, "a": 3}])
    assert table.read_text().splitlines() == ["a,b", "1,", "3,2"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json", "t.csv"]


def test_a_failed_write_leaves_the_old_file(tmp_path):
    f = write_text_atomic(tmp_path / "x.txt", "old")
    with pytest.raises(RuntimeError):
        with replacing(f) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert f.read_text() == "old"
    with replacing(f, commit=False) as tmp:    # another MPI rank: writes, does not rename
        tmp.write_text("new")
    assert f.read_text() == "old" and tmp.read_text() == "new"
