"""Checkpoint and resume of a deposition: checkpoint.<generation>.restart (LAMMPS) +
checkpoint.json (the configuration, the chosen time step, the driver's state and the
generation of its restart), written every checkpoint_minutes of wall time and on
SIGINT/SIGTERM, and read back by ``--resume``.  The restart of a new generation is written
first, the json naming it last, then the older restarts go: a run killed between two of
these steps resumes from the pair the json names.

Under MPI rank 0 decides when to checkpoint and announces the chunk through the file
.checkpoint_request.json, a few chunks ahead, so that every rank calls the collective
write_restart after the same chunk.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import signal
import time
from pathlib import Path

import numpy as np

from analysis.atomic_write import replacing, write_json_atomic
from analysis.errors import ParameterError
from analysis.model.material import Material
from powderpack.deposit.record import code_changes, code_version
from powderpack.deposit.setup import RunConfig, Setup, check_time_limits, effective_time_limit_s, falls_to_s

CHECKPOINT_JSON = "checkpoint.json"
CHECKPOINT_RESTART = "checkpoint.restart"    # the one restart of a checkpoint without generations
LEGACY_PAIR_SLACK_NS = 60 * 10**9    # a restart newer than its json by more is of a later checkpoint
REQUEST_JSON = ".checkpoint_request.json"
MPI_LEAD_CHUNKS = 5    # how many chunks ahead rank 0 announces a checkpoint


class Interrupted(Exception):
    """SIGINT/SIGTERM arrived; a checkpoint was written."""


def config_to_json(cfg: RunConfig) -> dict:
    d = dataclasses.asdict(cfg)
    d["material"] = dataclasses.asdict(cfg.material)
    return d


# what a checkpoint or result.json written before these choices were recorded ran with
UNRECORDED_CHOICES = {"adhesion_scaling": "none", "vdw_contact": "on"}


def config_from_json(d: dict) -> RunConfig:
    d = {**UNRECORDED_CHOICES, **d}
    d["material"] = Material(**d["material"])
    return RunConfig(**d)


def network_to_state(pairs: np.ndarray) -> str:
    """A contact network (M, 2) as one line of checkpoint.json: "i j i j ..." (a list of
    pairs would take four lines per contact in the indented JSON)."""
    return " ".join(map(str, np.asarray(pairs, dtype=np.int64).ravel().tolist()))


def network_from_state(value) -> np.ndarray:
    """The (M, 2) network of network_to_state, or of a list of pairs (older checkpoints)."""
    if isinstance(value, str):
        return np.array(value.split(), dtype=np.int64).reshape(-1, 2)
    return np.asarray(value, dtype=np.int64).reshape(-1, 2)


def new_state() -> dict:
    """The driver's state at step 0 (what checkpoint.json keeps under "state")."""
    return {"steps": 0, "below": 0, "snap_k": 0, "next_snap": 0.0, "wall_before_s": 0.0,
            "core_before_s": 0.0,
            "phi_history": []}


def restart_name(generation: int) -> str:
    return f"checkpoint.{int(generation)}.restart"


def latest_generation(out_dir: Path) -> int:
    """The highest generation of the restarts in out_dir (0: none)."""
    numbers = [p.name.split(".")[1] for p in out_dir.glob("checkpoint.*.restart")]
    return max([int(n) for n in numbers if n.isdigit()], default=0)


def load_json(path: Path) -> dict:
    """A JSON record; an unreadable or truncated one is refused naming the file."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ParameterError(f"{path} is unreadable ({exc}): move it aside to start the run again") from None


def restart_file(out_dir: Path, saved: dict | None = None) -> Path:
    """The restart that belongs to out_dir/checkpoint.json (``saved``, read if None): the
    one its generation names (checkpoint.restart, written before it, for a checkpoint
    without generations); a pair that does not match is refused naming both files."""
    ck = out_dir / CHECKPOINT_JSON
    saved = load_json(ck) if saved is None else saved
    restart = out_dir / (restart_name(saved["generation"]) if "generation" in saved else CHECKPOINT_RESTART)
    if not restart.exists():
        raise ParameterError(f"{ck} names the restart {restart.name}, which is not there: "
                             f"the checkpoint pair does not match")
    # without generations only the order of writing ties them: the restart comes first.  A
    # restart of a later checkpoint is newer by a checkpoint interval (minutes); a checkout
    # or a copy writes the two files within a second, in either order
    if ("generation" not in saved
            and restart.stat().st_mtime_ns > ck.stat().st_mtime_ns + LEGACY_PAIR_SLACK_NS):
        raise ParameterError(f"{restart} is newer than {ck}: the checkpoint pair does not match "
                             f"(the json holds the state of an older restart)")
    return restart


def upgraded_state(saved: dict) -> dict:
    """The driver's state of checkpoint.json ``saved``, with what older checkpoints lack:
    the code version list, and the CPU time of the earlier segments, counted at their
    wall time x the checkpoint's ranks where it was not kept."""
    state = dict(new_state(), **saved["state"])
    if "code_versions" not in state and saved.get("code_version"):
        state["code_versions"] = [saved["code_version"]]
    if "core_before_s" not in saved["state"]:
        state["core_before_s"] = float(state["wall_before_s"]) * float(saved.get("mpi_ranks") or 1)
    return state


def read_checkpoint(out_dir: Path, time_limit_s=None, time_limit_falls=None):
    """(configuration, state, checkpoint.json) of the interrupted run in out_dir; the
    configuration carries the time step chosen at the start (so no capture check runs)."""
    ck = out_dir / CHECKPOINT_JSON
    if not ck.exists():
        raise ParameterError(f"--resume {out_dir}: no {CHECKPOINT_JSON} there")
    saved = load_json(ck)
    restart_file(out_dir, saved)
    cfg = config_from_json(saved["config"])
    cfg.dt_s = saved["dt_s"]
    state = upgraded_state(saved)
    check_time_limits(time_limit_s, time_limit_falls, ("--time-limit-s", "--time-limit-falls"))
    return cfg, state, saved


def resume_setup(cfg: RunConfig, s: Setup, state: dict, saved: dict, time_limit_s=None,
                 time_limit_falls=None):
    """Bring the fresh set-up of a resumed run to the checkpoint's: its time steps, and a
    new time limit (in seconds, recorded in state["time_limit_changes"]) if one is given."""
    if time_limit_s is not None or time_limit_falls is not None:
        old_s = effective_time_limit_s(cfg, s)
        new_s = time_limit_s if time_limit_s is not None else falls_to_s(s, time_limit_falls)
        if new_s != old_s:
            state.setdefault("time_limit_changes", []).append(
                {"at_sim_time_s": state["steps"] * saved["dt_s"], "from_s": old_s, "to_s": new_s})
        cfg.time_limit_s, cfg.time_limit_falls = new_s, None    # the checkpoint keeps seconds
    s.dt_capture_s = saved.get("dt_capture_s")
    s.dt_eq13_s = saved.get("dt_eq13_s", s.dt_eq13_s)


def begin_segment(state: dict, dt_s: float) -> list[float]:
    """Start this process's segment of the run: upgrade the state of an older checkpoint
    and return the springs' ledger of the earlier segments (J; this process's LAMMPS
    counts from 0)."""
    base = [float(v) for v in state.get("spring_energy_j", (0.0, 0.0, 0.0))]
    if "spring_energy_j" not in state:    # a checkpoint older than the ledger counts from here
        state["spring_ledger_from_s"] = state["steps"] * dt_s
    # every code version that advanced this run (a resume may use a newer plugin)
    state.setdefault("code_versions", [])
    if not state["code_versions"] or state["code_versions"][-1] != code_version():
        state["code_versions"].append(code_version())
    code_changes()    # read now, with code_version, not when the run ends
    return base


class RunClock:
    """Wall time (s) and CPU time (core-seconds, all ranks) of a run over all its
    segments: the earlier ones' plus this one's.  A segment's CPU time is this process's
    (LAMMPS runs in it, OpenMP threads included) times the ranks, which do alike."""

    def __init__(self, state: dict, nranks: int):
        self.start, self.cpu_start = time.time(), time.process_time()
        self.before_s, self.nranks = float(state["wall_before_s"]), int(nranks)
        self.core_before_s = float(state["core_before_s"])

    def segment_s(self) -> float:
        return time.time() - self.start

    def total_s(self) -> float:
        return self.before_s + self.segment_s()

    def core_total_s(self) -> float:
        return self.core_before_s + (time.process_time() - self.cpu_start) * self.nranks


@contextlib.contextmanager
def stop_on_signal():
    """Within the block, SIGINT and SIGTERM only set ``stop["signal"]`` (the driver
    checkpoints and stops at the end of the chunk); the handlers are restored after."""
    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signum

    old_handlers = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for sig, handler in old_handlers.items():
            signal.signal(sig, handler)


class Checkpointer:
    """Writes the checkpoint of a run after the chunks where one is due: every ``minutes``
    of wall time and after a signal (then raises Interrupted), on every rank together."""

    def __init__(self, runner, out_dir: Path, cfg: RunConfig, s: Setup, root: bool, nranks: int,
                 minutes: float, clock: RunClock):
        self.runner, self.out_dir, self.cfg, self.s = runner, out_dir, cfg, s
        self.root, self.nranks, self.minutes, self.clock = root, nranks, minutes, clock
        self.request = out_dir / REQUEST_JSON
        self.n_chunk, self.due, self.stop_now = 0, None, False
        self.generation = latest_generation(out_dir)
        self.last = time.time()

    def write(self, state: dict):
        """The restart of the next generation (collective) and, on rank 0, checkpoint.json
        naming it; then the older restarts are removed."""
        self.generation += 1
        restart = restart_name(self.generation)
        with replacing(self.out_dir / restart, commit=self.root) as tmp:
            self.runner.write_restart(tmp)
        if not self.root:
            return
        s = self.s
        write_json_atomic(self.out_dir / CHECKPOINT_JSON, {
            "generation": self.generation, "restart": restart,
            "config": config_to_json(self.cfg), "dt_s": s.dt_s, "dt_eq13_s": s.dt_eq13_s,
            "dt_capture_s": s.dt_capture_s, "state": dict(state, wall_before_s=self.clock.total_s(),
                                                          core_before_s=self.clock.core_total_s()),
            "mpi_ranks": self.nranks,
            "n_particles": len(s.diameters_m), "box_factor": s.preset.box_factor,
            "bed_depth_factor": s.preset.bed_depth_factor,    # what the dry-run prices it by
            "written": time.strftime("%Y-%m-%d %H:%M:%S"), "code_version": code_version()})
        for old in self.out_dir.glob("checkpoint*.restart"):
            if old.name != restart:
                old.unlink()

    def after_chunk(self, state: dict, stop_signal):
        """Count a chunk; write the checkpoint if it is due (all ranks in the same chunk)."""
        self.n_chunk += 1
        if self.root and self.due is None and (
                stop_signal is not None or time.time() - self.last > 60.0 * self.minutes):
            self.due = self.n_chunk + (0 if self.nranks == 1 else MPI_LEAD_CHUNKS)
            if self.nranks > 1:
                write_json_atomic(self.request, {"chunk": self.due, "stop": stop_signal is not None})
        if not self.root and self.request.exists():
            ask = json.loads(self.request.read_text())
            self.due, self.stop_now = ask["chunk"], ask["stop"]
        if self.due is None or self.n_chunk < self.due:
            return
        stopping = stop_signal is not None if self.root else self.stop_now
        self.write(state)
        self.due, self.last = None, time.time()
        if self.root and self.request.exists():
            self.request.unlink()
        if stopping:
            raise Interrupted(f"signal at step {state['steps']}: checkpoint written to "
                              f"{self.out_dir}; continue with powderpack run --resume {self.out_dir}")
