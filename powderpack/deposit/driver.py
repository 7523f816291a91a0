"""One deposition from start to record: set-up -> LAMMPS instance -> chunks of
1/200 fall time until a relaxation criterion holds (analysis.sample.relaxation) or the time limit
-> Eq. 11 of the bed -> result.json.  Checkpoints on the way (powderpack.deposit.checkpoint).
"""
from __future__ import annotations

import contextlib
import math
import time
from pathlib import Path

import numpy as np

from analysis.errors import ParameterError
from analysis.model import forces as npforces
from analysis.sample import packing, relaxation
from powderpack import folder_lock, output_folder
from powderpack.deposit import checkpoint, instance, setup
from powderpack.deposit.checkpoint import Checkpointer, Interrupted, RunClock, stop_on_signal
from powderpack.deposit.progress import ProgressLine
from powderpack.deposit.record import RunEnd, result_record, write_result
from powderpack.deposit.setup import RunConfig, Setup, effective_time_limit_s, write_data_file
from powderpack.deposit.snapshots import Snapshots, write_failure_dump, write_vtk
from powderpack.engine import lammps_path

CHECKS_PER_FALL = 200    # a check every 1/200 of the fall time ...
MIN_CHUNK_STEPS = 200    # ... but at least every 200 steps


def prepare(cfg: RunConfig, log=print) -> Setup:
    """powderpack.deposit.setup.prepare with the capture check of powderpack.two_body (a
    two-particle LAMMPS run)."""
    from powderpack.two_body import capture_time_step

    return setup.prepare(cfg, capture_step=capture_time_step, log=log)


class Chunks:
    """The chunked LAMMPS run of a deposition and what each check measures: the kinetic
    energies (J), the drift (m/s), the springs' ledger, and every half fall time a row of
    the packing, contact and spring histories (kept in ``state``, the checkpoint's)."""

    def __init__(self, lmp, s: Setup, state: dict, spring_base_j: list[float]):
        from powderpack.engine import ChunkRunner

        self.lmp, self.s, self.state, self.spring_base_j = lmp, s, state, spring_base_j
        self.runner = ChunkRunner(lmp)    # the chunk after a restart is written does its setup
        mat, preset = s.material, s.preset
        self.n = len(s.diameters_m)
        self.radii = s.diameters_m / 2    # atom ID k+1 has diameters_m[k] (write_data_file)
        self.masses = npforces.sphere_mass(self.radii, mat)
        self.ke_target = relaxation.ke_target_j(preset.ke_relative, self.masses, mat.gravity_m_s2,
                                                s.mean_d_m)
        # ten times the column's energy at the start: potential plus, if released, kinetic
        released = 0.5 * float((self.masses * s.release_speeds_m_s ** 2).sum())
        self.ke_runaway = 10.0 * (float(self.masses.sum()) * mat.gravity_m_s2 * s.fill_height_m + released)
        self.n_rattlers = relaxation.n_rattlers(preset.rattler_fraction, self.n)
        self.chunk = max(MIN_CHUNK_STEPS, int(s.fall_time_s / CHECKS_PER_FALL / s.dt_s))
        self.steps = state["steps"]
        self.t = self.t_start = self.steps * s.dt_s
        self.ke = self.ke_bulk = self.drift = self.spring_held = 0.0

    def advance(self):
        """Run one chunk, check the state and measure the energies."""
        lmp, state = self.lmp, self.state
        self.runner.run(self.chunk)
        self.steps += self.chunk
        state["steps"] = self.steps
        self.t = self.steps * self.s.dt_s
        self.ke = float(lmp.extract_variable("ekin"))
        instance.check_state(lmp, self.steps, self.n, self.ke, self.ke_runaway)
        self.ke_bulk, self.drift = instance.bulk_kinetic_energy(lmp, self.n_rattlers, self.masses, self.radii)
        counted, self.spring_held = instance.spring_energy_j(lmp)
        state["spring_energy_j"] = [b + e for b, e in zip(self.spring_base_j, counted)]
        state["max_drift_m_s"] = max(state.get("max_drift_m_s", 0.0), self.drift)

    def kinetic_relaxed(self) -> bool:
        """Criterion 1 of analysis.sample.relaxation after this check."""
        self.state["below"] = relaxation.checks_below(self.state["below"], self.t, self.s.fall_time_s,
                                                      self.ke_bulk, self.ke_target)
        return self.state["below"] >= relaxation.KE_CHECKS and not self.in_flight()

    def in_flight(self, n_airborne: int | None = None) -> bool:
        """Whether particles in flight keep this run from relaxing (relaxation.flight_blocks:
        a run released at a speed or with drag); n_airborne None: counted now."""
        u0, air_drag = self.s.config.release_velocity_m_s, self.s.air is not None
        if not relaxation.flights_matter(u0, air_drag):
            return False
        if n_airborne is None:
            x = instance.gather(self.lmp, "x", 3)
            n_airborne = int(packing.airborne_mask(x, self.radii, self.s.lx_m, self.s.lx_m).sum())
        return relaxation.flight_blocks(u0, n_airborne, air_drag)

    def record_history(self) -> str | None:
        """Every half fall time: a row of each history, then criteria 2 and 3; returns the
        criterion that holds, if one does."""
        s, state = self.s, self.state
        if not relaxation.history_due(len(state["phi_history"]), self.t, s.fall_time_s):
            return None
        # particles in flight left out; heights from the bed's bottom (a hopping cake)
        bed = packing.bed_packing(instance.gather(self.lmp, "x", 3), self.radii, s.lx_m, s.lx_m,
                                  with_contacts=True)
        state["phi_history"].append(relaxation.packing_row(self.t, bed, self.ke, self.ke_bulk))
        # the contact network, rows in atom-ID order (gather_atoms), and its changes
        network = bed["contact_pairs"]
        changed = (packing.contact_changes(checkpoint.network_from_state(state["last_contacts"]), network)
                   if "last_contacts" in state else -1)
        state["last_contacts"] = checkpoint.network_to_state(network)
        state.setdefault("contact_history", []).append([self.t, len(network), changed])
        gp, gf, loss = state["spring_energy_j"]
        state.setdefault("spring_energy_history", []).append([self.t, gp, gf, self.spring_held, loss])
        if not relaxation.frozen_rules_apply(self.t, s.fall_time_s) or self.in_flight(bed["n_airborne"]):
            return None
        if relaxation.packing_frozen(state["phi_history"], s.preset.frozen_tolerance):
            return "frozen packing"
        if relaxation.contacts_frozen(state["contact_history"], s.preset.frozen_tolerance):
            return "frozen contacts"
        return None


def _run_chunks(chunks: Chunks, snapshots: Snapshots, checkpointer: Checkpointer,
                line: ProgressLine | None, stop: dict, time_limit_s: float) -> str | None:
    """Chunks until a relaxation criterion holds (returned) or the time limit (None)."""
    state = chunks.state
    while chunks.t < time_limit_s:
        snapshots.maybe_write(chunks.lmp, chunks.t, state)
        chunks.advance()
        if chunks.kinetic_relaxed():
            return "kinetic energy"
        relaxed_by = chunks.record_history()
        if relaxed_by:
            return relaxed_by
        checkpointer.after_chunk(state, stop["signal"])
        if line is not None:
            line.maybe_print(chunks.t, chunks.ke, chunks.ke_bulk, chunks.drift,
                             state["spring_energy_j"], chunks.spring_held)
    return None


def _share_particles(out_dir: Path, s: Setup, root: bool):
    """Rank 0 writes particles.data; the other ranks wait for it."""
    if root:
        write_data_file(out_dir / "particles.data", s)
        return
    for _ in range(6000):
        if (out_dir / "particles.data").exists():
            break
        time.sleep(0.05)
    time.sleep(0.5)


def _start(cfg: RunConfig | None, out_dir: Path, resume: bool, time_limit_s, time_limit_falls):
    """(configuration, set-up, state) of a new run or of the interrupted one in out_dir."""
    if (out_dir / "result.json").exists():
        raise ParameterError(f"{out_dir / 'result.json'} exists: not overwriting a finished run")
    if resume:
        cfg, state, saved = checkpoint.read_checkpoint(out_dir, time_limit_s, time_limit_falls)
    elif cfg is None:
        raise ParameterError("run needs a configuration or resume=True")
    else:
        state = checkpoint.new_state()
    s = prepare(cfg)    # bad parameters fail here, before anything is written
    if resume:
        checkpoint.resume_setup(cfg, s, state, saved, time_limit_s, time_limit_falls)
    return cfg, s, state


def run(cfg: RunConfig | None, out_dir: Path, progress=True, resume=False,
        checkpoint_minutes: float = 10.0, time_limit_s: float | None = None,
        time_limit_falls: float | None = None) -> dict:
    """Run (or, with resume=True, continue from its checkpoint) one deposition.

    ``time_limit_s`` (s of simulated time) or ``time_limit_falls`` (free-fall times of the
    column top) on resume replaces the interrupted run's time limit (recorded in
    ``time_limit_changes``, in s); a limit already passed ends the run at once.

    Writes under out_dir: particles.data (initial state), log.lammps, snapshots/,
    checkpoint.restart + checkpoint.json (every checkpoint_minutes of wall time and on
    SIGINT/SIGTERM, which then raises Interrupted), and at the end final.dump (OVITO),
    final.vtk (ParaView) and result.json (written last, atomically)."""
    out_dir = Path(out_dir)
    if not (checkpoint_minutes > 0 and math.isfinite(checkpoint_minutes)):    # nan: never
        raise ParameterError(f"--checkpoint-minutes={checkpoint_minutes} must be a positive number")
    lammps_path(out_dir)    # a folder LAMMPS cannot name is refused before anything is written
    root = instance.mpi_rank() == 0
    with contextlib.ExitStack() as hold:
        locked = root and out_dir.is_dir()
        if locked:    # before its checkpoint is read: one writer per folder
            hold.enter_context(_own(out_dir, resume))
        cfg, s, state = _start(cfg, out_dir, resume, time_limit_s, time_limit_falls)
        if root and not locked:
            hold.enter_context(_own(out_dir, resume))
        out_dir.mkdir(parents=True, exist_ok=True)
        return _deposit(cfg, s, state, out_dir, root, progress, resume, checkpoint_minutes)


def _own(out_dir: Path, resume: bool):
    """Mark ``out_dir`` as a run's (an unrelated folder is refused; a resumed one holds the
    run's checkpoint) and return the lock the run holds on it while it lives."""
    output_folder.claim(out_dir, force=True if resume else None)
    return folder_lock.held(out_dir, "run folder")


def _deposit(cfg: RunConfig, s: Setup, state: dict, out_dir: Path, root: bool, progress: bool,
             resume: bool, checkpoint_minutes: float) -> dict:
    """The deposition of :func:`run` once its folder is held."""
    if not resume:
        _share_particles(out_dir, s, root)
    snapshots = Snapshots(out_dir, cfg.snapshots, s.fall_time_s)
    lmp = instance.open_instance(s, out_dir, resume, state["steps"])
    nranks = int(lmp.extract_setting("world_size"))
    clock = RunClock(state, nranks)
    chunks = Chunks(lmp, s, state, checkpoint.begin_segment(state, s.dt_s))
    checkpointer = Checkpointer(chunks.runner, out_dir, cfg, s, root, nranks, checkpoint_minutes, clock)
    time_limit = effective_time_limit_s(cfg, s)
    line = ProgressLine(f"{setup.source_name(cfg)} {cfg.model} {cfg.preset}", progress, s.fall_time_s,
                        time_limit, chunks.ke_target, chunks.n_rattlers, clock, chunks.t_start) if root else None
    with stop_on_signal() as stop:
        try:
            relaxed_by = _run_chunks(chunks, snapshots, checkpointer, line, stop, time_limit)
        except Interrupted:
            raise
        except Exception:
            write_failure_dump(lmp, out_dir, chunks.steps)
            raise
    if line is not None:
        line.finish()
    return _finish(lmp, chunks, snapshots, out_dir, root, clock, relaxed_by, resume, time_limit, nranks)


def _finish(lmp, chunks: Chunks, snapshots: Snapshots, out_dir: Path, root: bool, clock: RunClock,
            relaxed_by: str | None, resumed: bool, time_limit_s: float, nranks: int) -> dict:
    """Final dumps, Eq. 11 of the bed and, on rank 0, final.vtk and result.json (returned;
    {} on the other ranks)."""
    from powderpack.engine import LAMMPS_VERSION

    s = chunks.s
    snapshots.write_final(lmp, out_dir)
    pos = np.array(instance.gather(lmp, "x", 3), dtype=float)
    rad = np.array(instance.gather(lmp, "radius", 1), dtype=float)
    lmp.close()
    # Eq. 11 of the bed: particles still in flight (bouncing on the surface, e(v) -> 1 as
    # v -> 0) are not part of the packing and would set z_max (docs/protocol.md)
    bed = packing.bed_packing(pos, rad, s.lx_m, s.lx_m)
    if not root:
        return {}
    write_vtk(out_dir / "final.vtk", pos, rad)
    end = RunEnd(t_s=chunks.t, steps=chunks.steps, wall_s=clock.total_s(), core_s=clock.core_total_s(),
                 relaxed_by=relaxed_by,
                 resumed=resumed, ke_j=chunks.ke, ke_bulk_j=chunks.ke_bulk,
                 spring_held_j=chunks.spring_held, n_rattlers=chunks.n_rattlers,
                 ke_target_j=chunks.ke_target, time_limit_s=time_limit_s, mpi_ranks=nranks,
                 engine_version=f"LAMMPS {LAMMPS_VERSION}")
    result = result_record(s, chunks.state, bed, end)
    write_result(out_dir, result)
    return result
