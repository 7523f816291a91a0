"""The files a deposition leaves of its particles: the snapshots of the fall (OVITO),
final.dump with 17 digits, final.vtk (ParaView) and, after a failure, the failed state."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from powderpack.deposit.instance import write_dump

SNAPSHOT_FALLS = 2.0    # the snapshots cover the first two fall times


class Snapshots:
    """``count`` snapshots snapshots/snap_000.dump ... evenly over SNAPSHOT_FALLS fall times
    (their schedule is kept in the driver's state: snap_k, next_snap)."""

    def __init__(self, out_dir: Path, count: int, fall_time_s: float):
        self.folder, self.count = out_dir / "snapshots", count
        self.every_s = fall_time_s * SNAPSHOT_FALLS / max(1, count - 1)
        self.folder.mkdir(exist_ok=True)

    def maybe_write(self, lmp, t: float, state: dict):
        """Write the next snapshot if it is due at simulated time t (s)."""
        if t >= state["next_snap"] and state["snap_k"] < self.count:
            write_dump(lmp, self.folder / ("snap_%03d.dump" % state["snap_k"]))
            state["snap_k"] += 1
            state["next_snap"] += self.every_s

    def write_final(self, lmp, out_dir: Path):
        """final.dump (positions and velocities, all digits) and snapshots/snap_final.dump."""
        write_dump(lmp, out_dir / "final.dump", "id type radius x y z vx vy vz", exact=True)
        write_dump(lmp, self.folder / "snap_final.dump")


def write_failure_dump(lmp, out_dir: Path, steps: int):
    """The state that failed (velocities and spins too), for a post-mortem; an earlier
    failure's dump (before a resume) is kept."""
    failed = out_dir / "failure.dump"
    if failed.exists():
        failed = out_dir / f"failure_step{steps}.dump"
    try:
        write_dump(lmp, failed, "id type radius x y z vx vy vz omegax omegay omegaz", exact=True)
    except Exception:    # pragma: no cover - LAMMPS may be past writing anything
        pass


def write_vtk(path: Path, positions: np.ndarray, radii: np.ndarray):
    """Legacy VTK polydata (points + radius) that ParaView opens (use a Glyph filter)."""
    n = len(radii)
    with open(path, "w") as fh:
        fh.write("# vtk DataFile Version 3.0\npowderpack deposition\nASCII\nDATASET POLYDATA\n")
        fh.write(f"POINTS {n} double\n")
        np.savetxt(fh, positions, fmt="%.10g")
        fh.write(f"VERTICES {n} {2 * n}\n")
        np.savetxt(fh, np.column_stack([np.ones(n, int), np.arange(n)]), fmt="%d")
        fh.write(f"POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default\n")
        np.savetxt(fh, radii, fmt="%.10g")
