"""One deposition: particles from a PSD poured under gravity onto the floor (STUDY.md
"Deposition protocol"), run in LAMMPS with the powderpack plugin.

Sequence: PSD -> sizes (mass fractions follow q3) -> random non-overlapping placement at
Phi(0) = 0.2 in a periodic Lx x Ly column -> time step (Eq. 13, the capture check, the
damping bound) -> LAMMPS run in chunks until a relaxation criterion holds -> Eq. 11 ->
result.json.  One module a part:

setup       the configuration, presets and the pure set-up (sizes, placement, material, dt)
instance    the LAMMPS instance: its input, what the driver reads back, the guards
checkpoint  checkpoint/resume and the MPI checkpoint handshake
snapshots   snapshots, final.dump, final.vtk, the failure dump
progress    the progress line
record      result.json
driver      run(): the sequence above

The relaxation criteria are analysis.sample.relaxation (NumPy only; YADE's deposition uses them too).
"""
from powderpack.deposit.checkpoint import Interrupted
from powderpack.deposit.driver import prepare, run
from powderpack.deposit.record import code_version, spring_net_work_j
from powderpack.deposit.setup import (PHI_RCP, PRESETS, UM, Preset, RunConfig, Setup, auto_stiffness_scale,
                                      build_psd, effective_time_limit_s, write_data_file)

__all__ = ["Interrupted", "PHI_RCP", "PRESETS", "Preset", "RunConfig", "Setup", "UM",
           "auto_stiffness_scale", "build_psd", "code_version", "effective_time_limit_s",
           "prepare", "run", "spring_net_work_j", "write_data_file"]
