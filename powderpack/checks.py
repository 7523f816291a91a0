"""Engine-level checks of the plugin's contact history, runnable serially or under MPI.

``python -m powderpack.checks oblique --out F.json [--neigh-every N] [--restart-at STEP]``
runs an oblique, adhesive two-particle impact whose contact survives and drifts through
the processor boundary at x = 0 (so both atoms migrate between ranks while touching,
carrying their tangential displacement), and writes the final state (positions,
velocities, angular velocities, by atom ID) as JSON from rank 0.  Under
``mpiexec -n 2`` the box is split at x = 0.  With ``--restart-at`` the run writes a
restart file at that step, and a second LAMMPS instance reads it and finishes the run:
the result must equal the uninterrupted one.
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from analysis.model import collision
from analysis.model.material import GLASS
from powderpack.engine import lammps_path, new_lammps
from powderpack.lammps_input import LawSettings, header, neighbor_skin_m, pair_style_command

D_M = 10e-6
DT_S = 2e-10
STEPS = 30000
CHUNK = 1000


def _setup_commands(law: LawSettings, neigh_every: int, periodic: bool = False,
                    ghost_pairs: str = "once") -> str:
    mat = GLASS
    half = 8 * D_M
    skin = neighbor_skin_m(mat, law, D_M)
    check = "yes" if neigh_every == 1 else "no"
    # centres D + 20 nm apart, line of centres 25 degrees off the approach direction y;
    # the pair drifts at 1 m/s in +x through the rank boundary x = 0 while in contact
    # (periodic: the same pair next to x = +half, so that it straddles the periodic
    # boundary from 0.5 us to 4.7 us: a ghost pair on one rank, atom 2 first)
    dist, angle = D_M + 20e-9, np.radians(25.0)
    centre = half - 0.5e-6 - 0.5 * dist * np.sin(angle) if periodic else -0.5e-6
    x1, y1 = centre - 0.5 * dist * np.sin(angle), -0.5 * dist * np.cos(angle)
    x2, y2 = centre + 0.5 * dist * np.sin(angle), 0.5 * dist * np.cos(angle)
    return f"""
{header("p p p")}
processors * 1 1
comm_modify vel yes
region box block {-half} {half} {-half} {half} {-half} {half}
create_box 1 box
create_atoms 1 single {x1:.17g} {y1:.17g} 0 units box
create_atoms 1 single {x2:.17g} {y2:.17g} 0 units box
set type 1 diameter {D_M:.17g}
set type 1 density {mat.density_kg_m3:.17g}
velocity all set 1.0 0 0 units box
set atom 1 vy 0.004
set atom 2 vy -0.004
{pair_style_command(mat, law)} ghost_pairs {ghost_pairs}
pair_coeff * *
neighbor {skin:.17g} bin
neigh_modify every {neigh_every} delay 0 check {check}
fix integrate all nve/sphere
timestep {DT_S:.17g}
"""


def _state(lmp) -> dict:
    out = {"zeta_sum_m": float(lmp.extract_fix("POWDER_HISTORY", 0, 0)),
           # the springs' ledger [gained, held, removed by sliding] (J), summed over ranks
           "springs_j": [float(lmp.extract_fix("POWDER_HISTORY", 0, 1, k)) for k in range(3)]}
    for name in ("x", "v", "omega"):
        data = lmp.gather_atoms(name, 1, 3)
        out[name] = [float(data[k]) for k in range(6)]
    return out


def oblique(neigh_every: int = 1, restart_at: int | None = None, restart_file: str = "oblique.restart",
            periodic: bool = False, ghost_pairs: str = "once"):
    law = LawSettings(model="jkr+vdw", damping_time_s=float(collision.default_damping_time(GLASS)))
    lmp = new_lammps()
    lmp.commands_string(_setup_commands(law, neigh_every, periodic, ghost_pairs))
    if restart_at is None:
        # the contact's history, sampled while the atoms cross the rank boundary
        series = []
        for _ in range(STEPS // CHUNK):
            lmp.command(f"run {CHUNK} pre no post no")
            series.append(_state(lmp))
        state = _state(lmp)
        state["zeta_series_m"] = [s["zeta_sum_m"] for s in series]
        state["x1_series_m"] = [s["x"][0] for s in series]
        state["x2_series_m"] = [s["x"][3] for s in series]
        state["rank"] = lmp.extract_setting("world_rank")
        state["nprocs"] = lmp.extract_setting("world_size")
        lmp.close()
        return state
    lmp.command(f"run {restart_at}")
    lmp.command(f"write_restart {lammps_path(restart_file)}")
    zeta_written = float(lmp.extract_fix("POWDER_HISTORY", 0, 0))
    lmp.close()
    # a fresh instance: read the restart, redefine what restart files do not hold
    lmp = new_lammps()
    check = "yes" if neigh_every == 1 else "no"
    lmp.commands_string(f"""
read_restart {lammps_path(restart_file)}
comm_modify vel yes
{pair_style_command(GLASS, law)}
pair_coeff * *
neighbor {neighbor_skin_m(GLASS, law, D_M):.17g} bin
neigh_modify every {neigh_every} delay 0 check {check}
fix integrate all nve/sphere
timestep {DT_S:.17g}
run 0 post no
""")
    zeta_read = float(lmp.extract_fix("POWDER_HISTORY", 0, 0))
    lmp.command(f"run {STEPS - restart_at}")
    state = _state(lmp)
    state["zeta_sum_written_m"] = zeta_written
    state["zeta_sum_read_m"] = zeta_read
    state["rank"] = lmp.extract_setting("world_rank")
    state["nprocs"] = lmp.extract_setting("world_size")
    lmp.close()
    return state


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m powderpack.checks")
    p.add_argument("scenario", choices=["oblique"])
    p.add_argument("--out", required=True)
    p.add_argument("--neigh-every", type=int, default=1)
    p.add_argument("--restart-at", type=int, default=None)
    p.add_argument("--restart-file", default="oblique.restart")
    p.add_argument("--periodic", action="store_true",
                   help="the pair straddles the periodic boundary x = +-L/2 instead of x = 0")
    p.add_argument("--ghost-pairs", choices=("once", "twice"), default="once")
    args = p.parse_args(argv)
    state = oblique(args.neigh_every, args.restart_at, args.restart_file, args.periodic,
                    args.ghost_pairs)
    if state["rank"] == 0:
        with open(args.out, "w") as fh:
            json.dump(state, fh)
    return 0


if __name__ == "__main__":
    sys.exit(main())
