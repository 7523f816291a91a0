"""Starting LAMMPS with the powderpack plugin loaded.

The lammps wheel links against the MPI runtime of the mpich wheel, which must be
loaded with RTLD_GLOBAL before ``import lammps``; the plugin is built by
``make plugin`` (CMake) into ``build/laws/powderpack.so``.
"""
from __future__ import annotations

import ctypes
import os
import subprocess
import sys
from pathlib import Path

from analysis.errors import ParameterError
from analysis.paths import REPO_ROOT

PLUGIN_PATH = Path(os.environ.get("POWDERPACK_PLUGIN", REPO_ROOT / "build" / "laws" / "powderpack.so"))
LAW_CAPI_PATH = PLUGIN_PATH.parent / "libpowderlaw.so"
LAMMPS_VERSION = "22 Jul 2025"

_mpi_loaded = False


def _venv_prefix() -> Path:
    return Path(sys.prefix)


def load_mpi_runtime() -> None:
    """dlopen libmpi.so.12 of the mpich wheel globally (needed before ``import lammps``)."""
    global _mpi_loaded
    if _mpi_loaded:
        return
    candidates = [_venv_prefix() / "lib" / "libmpi.so.12"]
    for path in candidates:
        if path.exists():
            ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
            _mpi_loaded = True
            return
    raise RuntimeError(
        "libmpi.so.12 not found in %s/lib: install the mpich wheel (make venv)" % _venv_prefix()
    )


def lammps_site() -> Path:
    """The wheel's site-packages/lammps folder (headers, liblammps.so.0)."""
    import importlib.util

    spec = importlib.util.find_spec("lammps")
    if spec is None or spec.origin is None:
        raise RuntimeError("the lammps Python module is not installed (make venv)")
    return Path(spec.origin).parent


def ensure_plugin() -> Path:
    """Return the plugin path, building it with CMake if it is missing or stale."""
    sources = list((REPO_ROOT / "laws").rglob("*.h")) + list((REPO_ROOT / "laws").rglob("*.cpp"))
    sources.append(REPO_ROOT / "laws" / "CMakeLists.txt")
    newest = max(p.stat().st_mtime for p in sources)
    if PLUGIN_PATH.exists() and LAW_CAPI_PATH.exists() and PLUGIN_PATH.stat().st_mtime >= newest:
        return PLUGIN_PATH
    if "POWDERPACK_PLUGIN" in os.environ:
        if not PLUGIN_PATH.exists():
            raise RuntimeError(f"POWDERPACK_PLUGIN={PLUGIN_PATH} does not exist")
        return PLUGIN_PATH
    build = REPO_ROOT / "build" / "laws"
    subprocess.run(
        [
            "cmake", "-S", str(REPO_ROOT / "laws"), "-B", str(build),
            f"-DLAMMPS_SITE={lammps_site()}", f"-DMPI_INCLUDE={_venv_prefix() / 'include'}",
        ],
        check=True, stdout=subprocess.DEVNULL,
    )
    subprocess.run(["cmake", "--build", str(build), "-j2"], check=True, stdout=subprocess.DEVNULL)
    return PLUGIN_PATH


UNQUOTABLE = '"\n\r*%'    # end a LAMMPS quote or line, or name several files (*: step, %: rank)


def lammps_path(path) -> str:
    """``path`` (absolute) as one LAMMPS argument: in triple quotes, so that a space, '$',
    '#' or '&' stays part of the name; a character no quote protects is refused."""
    text = str(Path(path).absolute())
    bad = sorted({c for c in text if c in UNQUOTABLE})
    if bad:
        raise ParameterError(f"path {text!r} holds {', '.join(map(repr, bad))}, which LAMMPS "
                             f"cannot take in a file name: choose another folder")
    return f'"""{text}"""'


def new_lammps(log: str | None = "none", screen: bool = False, comm=None):
    """A LAMMPS instance (SI units, sphere atoms) with the powderpack plugin loaded."""
    load_mpi_runtime()
    import lammps  # noqa: E402  (needs the MPI runtime first)

    plugin = ensure_plugin()
    args = ["-log", log or "none"]
    if not screen:
        args += ["-screen", "none"]
    lmp = lammps.lammps(cmdargs=args, comm=comm) if comm is not None else lammps.lammps(cmdargs=args)
    lmp.command(f"plugin load {lammps_path(plugin)}")
    return lmp


def engine_version() -> str:
    """LAMMPS version string of the loaded library, e.g. '22 Jul 2025'."""
    lmp = new_lammps()
    try:
        v = lmp.version()
    finally:
        lmp.close()
    return str(v)


class ChunkRunner:
    """Advance a LAMMPS instance in chunks, skipping the setup between chunks (``run N pre no
    post no``) where that is safe.

    ``write_restart`` is not a passive command: before writing, LAMMPS wraps atoms back into
    the box and rebuilds the ghost atoms (``domain->pbc``, ``comm->exchange``,
    ``comm->borders``), but not the neighbour lists.  A ``run pre no`` after it computes pairs
    from the old list, whose ghost indices may now name other atoms: contacts vanish or
    appear for the steps until the next rebuild, and energy comes from nowhere (the bursts
    of sliding of docs/notes/2026-12-17-checkpoint-bursts.md).  The LAMMPS manual for ``run`` asks for the setup
    whenever commands between runs change the system, and this one does; so the chunk
    after a :meth:`write_restart` (and the first chunk) runs with it.
    """

    def __init__(self, lmp):
        self.lmp = lmp
        self.setup_due = True

    def run(self, steps: int) -> None:
        self.lmp.command(f"run {int(steps)}" + ("" if self.setup_due else " pre no post no"))
        self.setup_due = False

    def write_restart(self, path) -> None:
        self.lmp.command(f"write_restart {lammps_path(path)}")
        self.setup_due = True
