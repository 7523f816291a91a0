"""Files written whole or not at all: the content goes to a temporary file of a name of its
own beside the target (``<name>.<pid>-<random><suffix>``), which ``os.replace`` then puts
in its place (atomic on one file system), so a reader, a killed writer or a second writer
never sees half a file, and a failed write (a full disk) leaves the target as it was.

Standard library only: the YADE scripts, under YADE's own Python, use it too.
"""
from __future__ import annotations

import contextlib
import csv
import json
import os
import secrets
from pathlib import Path

TMP_SUFFIX = ".tmp"


def temporary_name(path: Path, suffix: str = TMP_SUFFIX) -> Path:
    """A name beside ``path`` that no other writer uses: this process's id and a random
    part (two writers with one fixed name would mix their contents)."""
    return path.with_name(f"{path.name}.{os.getpid()}-{secrets.token_hex(4)}{suffix}")


@contextlib.contextmanager
def replacing(path, suffix: str = TMP_SUFFIX, commit: bool = True):
    """Yield a temporary path (:func:`temporary_name`) to write; on leaving without an
    error, move it onto ``path`` (when ``commit``: under MPI every rank writes collectively,
    one renames).  A failed write removes the temporary and leaves the target as it was."""
    path = Path(path)
    tmp = temporary_name(path, suffix)
    try:
        yield tmp
        if commit:
            os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


@contextlib.contextmanager
def atomic_open(path, mode: str = "w", **open_kw):
    """``open`` of a temporary beside ``path``, flushed to disk and moved onto ``path`` when
    closed without an error."""
    with replacing(path) as tmp:
        with open(tmp, mode.replace("w", "x"), **open_kw) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())


def write_text_atomic(path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_open(path, encoding=encoding) as fh:
        fh.write(text)
    return Path(path)


def write_json_atomic(path, data) -> Path:
    """``json.dumps(data, indent=1)`` to ``path`` atomically (no newline at the end)."""
    return write_text_atomic(path, json.dumps(data, indent=1))


def union_of_keys(rows) -> list:
    """The keys of all ``rows`` (dicts), in the order they first appear."""
    keys = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    return keys


def write_csv_atomic(path, rows, fieldnames=None) -> Path:
    """A CSV table of ``rows`` (dicts) with a header row, written atomically; the columns
    are ``fieldnames``, by default :func:`union_of_keys` (a missing value is empty)."""
    rows = list(rows)
    with atomic_open(path, newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(fieldnames) if fieldnames else union_of_keys(rows))
        writer.writeheader()
        writer.writerows(rows)
    return Path(path)
