"""One writer per folder: an exclusive ``flock`` on FOLDER/.powderpack.lock, held as long
as the writer lives (the kernel lets it go when the process ends, even by kill -9), and
the holder's process id, host, start and command written into the file for the next
writer to name."""
from __future__ import annotations

import contextlib
import fcntl
import os
import socket
import sys
import time
from pathlib import Path

from analysis.errors import ParameterError

LOCK_FILE = ".powderpack.lock"


def holder(folder) -> str:
    """Who holds the lock of ``folder``, as its holder wrote it ('' if unknown)."""
    try:
        return (Path(folder) / LOCK_FILE).read_text().strip()
    except OSError:
        return ""


@contextlib.contextmanager
def held(folder, what: str = "folder"):
    """Hold the lock of ``folder`` within the block; ParameterError naming the holder if
    another process has it."""
    path = Path(folder) / LOCK_FILE
    try:
        fh = open(path, "a+")
    except OSError as exc:
        raise ParameterError(f"{path}: cannot open the lock ({exc.strerror})") from None
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ParameterError(f"the {what} {folder} is in use by {holder(folder) or 'another process'}; "
                                 f"wait for it to end or stop it") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} on {socket.gethostname()} since "
                 f"{time.strftime('%Y-%m-%d %H:%M:%S')}: {' '.join(sys.argv)}\n")
        fh.flush()
        yield path
    finally:
        fh.close()
