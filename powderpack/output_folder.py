"""The folders powderpack writes into: each holds the marker file MARKER, and a folder
that is neither empty nor marked (someone else's files) is not written into unless forced.

A folder written before the marker existed is recognised by a file only powderpack writes
there (``signs``, e.g. a batch row's run.log)."""
from __future__ import annotations

from pathlib import Path

from analysis.errors import ParameterError

MARKER = ".powderpack"


def is_ours(folder: Path, signs=()) -> bool:
    """Whether ``folder`` is empty, marked, or holds one of ``signs`` (paths inside it)."""
    entries = {p.name for p in folder.iterdir()}
    return not entries or MARKER in entries or any((folder / sign).exists() for sign in signs)


def check(folder, force: bool | None = False, signs=(), option: str = "--out") -> Path:
    """Refuse ``folder`` if it is a file, or (without ``force``) a non-empty folder that is
    not powderpack's (:func:`is_ours`), naming it; writes nothing.  ``force`` None: the
    command has no --force."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ParameterError(f"{option} {folder} is a file, not a folder")
    if folder.is_dir() and not force and not is_ours(folder, signs):
        raise ParameterError(f"{option} {folder} is not empty and holds no powderpack output "
                             f"({MARKER}): choose another folder"
                             + ("" if force is None else ", or pass --force to write into it"))
    return folder


def mark(folder) -> Path:
    """Create ``folder`` (if needed) with its marker; a folder that cannot be written is
    refused naming it."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / MARKER).touch()
    except OSError as exc:
        raise ParameterError(f"{folder}: cannot write there ({exc.strerror})") from None
    return folder


def claim(folder, force: bool | None = False, signs=(), option: str = "--out") -> Path:
    """:func:`check`, then :func:`mark`."""
    return mark(check(folder, force, signs, option))
