"""The lines of a CSV table a user gives (a material file, a parameter table): blank lines
and '#' comments left out, a UTF-8 byte-order mark dropped; a path that is missing, a
folder or not UTF-8 text is refused naming it."""
from __future__ import annotations

from pathlib import Path

from analysis.errors import ParameterError


def table_lines(path: Path, what: str) -> list[str]:
    """The lines of the table ``path`` (``what``: how messages call it, e.g. 'material file')."""
    path = Path(path)
    if not path.exists():
        raise ParameterError(f"{what} {path} does not exist")
    if path.is_dir():
        raise ParameterError(f"{what} {path} is a folder, not a table")
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            return [line for line in fh if line.strip() and not line.lstrip().startswith("#")]
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{what} {path} is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
