"""The LAMMPS instance of a deposition: its input (the column, the law, the floor, the
lid, gravity), what the driver reads back from it each check, and the numerical guards.

Every rank under mpiexec runs the same Python driver (LAMMPS is collective); the gathers
here return whole (N, ...) arrays in atom-ID order on every rank.
"""
from __future__ import annotations

import math
import os

import numpy as np

from analysis.model import drag
from analysis.sample import relaxation
from powderpack.deposit.setup import Setup
from powderpack.lammps_input import HEADER, LID, neighbor_commands, neighbor_skin_m, pair_style_command


def mpi_rank() -> int:
    """This process's rank under mpiexec (MPICH/Hydra or Open MPI), 0 when serial.  Every
    rank runs the same Python driver (LAMMPS is collective); only rank 0 writes files."""
    for var in ("PMI_RANK", "OMPI_COMM_WORLD_RANK"):
        if var in os.environ:
            return int(os.environ[var])
    return 0


def lammps_setup(s: Setup, source: str, skin: float) -> str:
    """The input of a deposition after ``source`` (``read_data`` or ``read_restart``): pair
    style, neighbour settings, floor, lid, gravity, integrator and the kinetic energy
    variable ``ekin`` (J, translation + rotation); with an air drag, ``fix drag``."""
    mat, law = s.material, s.law
    return f"""
{HEADER}
{source}
{pair_style_command(mat, law)}
pair_coeff * *
{neighbor_commands(skin, s.diameters_m)}
fix floor all powder/floor zplane 0.0
{LID}
{air_commands(s)}fix integrate all nve/sphere
compute ke all ke
compute rot all erotate/sphere
variable ekin equal c_ke+c_rot
thermo_style custom step time v_ekin
thermo_modify norm no lost error
thermo 100000
timestep {s.dt_s:.17g}
"""


def air_commands(s: Setup) -> str:
    """Gravity and, with an air drag, the drag of still air (fix powder/drag) with its
    buoyancy in the gravity, g (1 - rho_a / rho_p) (analysis.model.drag)."""
    mat, air = s.material, s.air
    if air is None:
        return f"fix gravity all gravity {mat.gravity_m_s2:.17g} vector 0 0 -1\n"
    g = drag.buoyant_gravity(mat.gravity_m_s2, mat.density_kg_m3, air)
    return (f"fix gravity all gravity {g:.17g} vector 0 0 -1\n"
            f"fix drag all powder/drag {s.config.air_drag} viscosity {air.viscosity_pa_s:.17g} "
            f"density {air.density_kg_m3:.17g}\n")


def open_instance(s: Setup, out_dir, resume: bool, steps: int):
    """A LAMMPS instance (log in out_dir/log.lammps) holding the column: from
    particles.data, or from the checkpoint's restart at ``steps`` when resuming."""
    from powderpack.deposit.checkpoint import restart_file
    from powderpack.engine import lammps_path, new_lammps

    # quoted first: a path LAMMPS cannot take is refused before LAMMPS starts
    source = (f"read_restart {lammps_path(restart_file(out_dir))}" if resume
              else f"read_data {lammps_path(out_dir / 'particles.data')}")
    lmp = new_lammps(log=str(out_dir / "log.lammps"))
    skin = neighbor_skin_m(s.material, s.law, float(s.diameters_m.min()), float(s.diameters_m.max()))
    lmp.commands_string(lammps_setup(s, source, skin))
    if resume:
        lmp.command(f"reset_timestep {steps}")
    return lmp


def gather(lmp, name: str, width: int) -> np.ndarray:
    """Per-atom property ``name`` of all ranks in atom-ID order, (N, width) (width 1: (N,)),
    a view of LAMMPS's buffer."""
    a = np.ctypeslib.as_array(lmp.gather_atoms(name, 1, width))
    return a if width == 1 else a.reshape(-1, width)


def bulk_kinetic_energy(lmp, n_excluded: int, masses_kg: np.ndarray,
                        radii_m: np.ndarray) -> tuple[float, float]:
    """Kinetic energy (J, translation + rotation) of all particles but the n_excluded
    most energetic ones, and the horizontal drift (m/s) of the whole bed
    (analysis.sample.relaxation).  The masses and radii (constant, ID k+1 = entry k) are passed
    in, not gathered each check."""
    v, w = gather(lmp, "v", 3), gather(lmp, "omega", 3)
    per_atom = relaxation.kinetic_energies(v, w, radii_m, masses_kg)
    return relaxation.bulk_kinetic_energy(per_atom, n_excluded), relaxation.drift_speed(v, masses_kg)


def spring_energy_j(lmp) -> tuple[list[float], float]:
    """The tangential springs' energy ledger (J) of this LAMMPS instance, pair and floor
    contacts together: ([gained by pair contacts, gained by floor contacts, removed by
    sliding], held now). "Gained" is the energy from stiffness changes at a fixed history
    (positive only in the displacement form of Eq. 5, which is not conservative:
    laws/powder_law.h tangential_step); held is the sum of k_t |zeta|^2 / 2 (incremental
    form: |F_s|^2 / (2 k_t)). The first three count from this instance's start. A
    diagnostic; collective under MPI."""
    pair = [float(lmp.extract_fix("POWDER_HISTORY", 0, 1, k)) for k in range(3)]
    floor = [float(lmp.extract_fix("floor", 0, 1, k)) for k in range(3)]
    return [pair[0], floor[0], pair[2] + floor[2]], pair[1] + floor[1]


def check_state(lmp, steps: int, n: int, ke: float, ke_runaway: float):
    """Numerical guards: NaN, runaway kinetic energy, particles lost or outside the box."""
    natoms = int(lmp.get_natoms())
    if natoms != n:
        raise RuntimeError(f"step {steps}: {n - natoms} particles left the box")
    if math.isfinite(ke) and ke < ke_runaway:
        return
    x, v = gather(lmp, "x", 3), gather(lmp, "v", 3)
    bad = ~np.isfinite(v).all(axis=1) | ~np.isfinite(x).all(axis=1)
    k = int(np.argmax(bad)) if bad.any() else int(np.argmax((v * v).sum(axis=1)))
    cause = "NaN position/velocity" if bad.any() else (
        f"runaway kinetic energy {ke:.3e} J (> {ke_runaway:.3e} J, ten times the potential "
        f"energy of the column)")
    raise RuntimeError(f"step {steps}: {cause}; particle id {k + 1} at x = {x[k].tolist()} m, "
                       f"v = {v[k].tolist()} m/s: time step too large or parameters unphysical")


def write_dump(lmp, path, columns: str = "id type radius x y z", exact: bool = False):
    """``write_dump all custom`` of ``columns`` to path; exact: all 17 digits."""
    from powderpack.engine import lammps_path

    lmp.command(f"write_dump all custom {lammps_path(path)} {columns}"
                + (" modify format float %.17g" if exact else ""))
