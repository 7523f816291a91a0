"""What a deposition will cost before it runs: steps, particle-steps and core-hours.

A run of N particles at time step dt that relaxes after T of simulated time takes T/dt
steps and costs c N T/dt core-seconds, where c (core-seconds per particle-step: CPU time
where the run recorded it, else wall time x ranks, analysis.post.fit.core_seconds) and the
relaxation time in fall times T/t_fall are taken from measured runs (finished runs'
result.json, and for c the checkpoint.json of unfinished ones past FROZEN_AFTER fall
times, before which a run's cost so far is well below its mean): the median over the runs
of the same model and bed (box and bed depth in <d>), else of the same model, else of
all, times the sample's factor, the median ratio of the sample's own runs to their
peers' medians among the other samples (1 for a sample that has not run). The cost per
particle-step follows the model (an adhesive run costs about twice a cohesionless one
per step), the fall times to relax follow the PSD (fines thrown off a wide PSD's surface
land late). MPI ranks are assumed to scale perfectly (the core-hours stay the same, the
wall time divides); the estimate is an expectation, not a bound: the upper bound is the
time limit (the preset's fall times).
"""
from __future__ import annotations

import dataclasses
import glob
import json
import math
import statistics
from pathlib import Path

from analysis.paths import REPO_ROOT
from analysis.post.fit import core_seconds
from analysis.sample.relaxation import FROZEN_AFTER, HISTORY_INTERVAL

# used only where no measured run of any model is known (a fresh study folder)
FALLBACK = {"core_s_per_particle_step": 2.0e-7, "relax_falls": 2.5}


@dataclasses.dataclass(frozen=True)
class MeasuredRun:
    """What one run was (sample, model, bed: box and bed depth in <d>) and what it
    took: core-seconds per particle-step, and fall times to relax (None: it has not
    relaxed, or is still running)."""

    sample: str | None
    model: str | None
    bed: tuple
    core_s_per_particle_step: float
    relax_falls: float | None = None
    source: str | None = None    # the run's folder: a run found twice counts once


@dataclasses.dataclass(frozen=True)
class Rates:
    """The measured runs an estimate is taken from."""

    runs: tuple = ()

    @property
    def n_runs(self) -> int:
        return len(self.runs)

    def with_runs(self, more) -> "Rates":
        """These runs and ``more``, each folder once."""
        known = {r.source for r in self.runs if r.source}
        return Rates(self.runs + tuple(r for r in more if not (r.source and r.source in known)))

    def rate(self, sample, model, bed) -> float:
        """Expected core-seconds per particle-step of a run of ``sample``, ``model``, ``bed``."""
        return self._expected("core_s_per_particle_step", sample, model, bed)

    def falls(self, sample, model, bed) -> float:
        """Expected fall times to relax of a run of ``sample``, ``model``, ``bed``."""
        return self._expected("relax_falls", sample, model, bed)

    def _values(self, what, model=None, bed=None, other_than=None):
        return [getattr(r, what) for r in self.runs if getattr(r, what) is not None
                and (model is None or r.model == model) and (bed is None or r.bed == bed)
                and (other_than is None or r.sample != other_than)]

    def _peer_median(self, what, model, bed, other_than=None) -> float | None:
        """Median over the runs (of samples other than ``other_than``) of the same model
        and bed, else model, else all."""
        for values in (self._values(what, model, tuple(bed), other_than),
                       self._values(what, model, None, other_than),
                       self._values(what, None, None, other_than)):
            if values:
                return statistics.median(values)
        return None

    def _expected(self, what, sample, model, bed) -> float:
        """The peers' median times the sample's factor: the median ratio of its own runs
        to their peers among the other samples (no factor where no other sample has run)."""
        peer = self._peer_median(what, model, bed, sample) if sample is not None else None
        if peer is None:
            peer = self._peer_median(what, model, bed)
            return FALLBACK[what] if peer is None else peer
        own = [getattr(r, what) / self._peer_median(what, r.model, r.bed, sample)
               for r in self.runs if r.sample == sample and getattr(r, what) is not None]
        return peer * (statistics.median(own) if own else 1.0)


def _result_files(patterns) -> list[Path]:
    """The result.json files matching the glob patterns (relative to the repository root
    unless absolute), each once however many patterns match it."""
    found = {}
    for pattern in patterns:
        root = "" if Path(pattern).is_absolute() else str(REPO_ROOT) + "/"
        for f in glob.glob(root + pattern, recursive=True):
            found.setdefault(Path(f).resolve(), None)
    return list(found)


def measured_run(result: dict, source: str | None = None) -> MeasuredRun | None:
    """The MeasuredRun of a finished run (its result.json as a dict); None for a run
    with no steps, wall time or particles."""
    try:
        steps, wall, npart = float(result["steps"]), float(result["wall_s"]), float(result["n_particles"])
    except (KeyError, ValueError, TypeError):
        return None
    if not (steps > 0 and wall > 0 and npart > 0):
        return None
    core_s = core_seconds(result.get("core_s"), wall, result.get("mpi_ranks"))
    fall_s = result.get("rest_fall_time_s") or result.get("fall_time_s")    # falls from rest
    falls = float(result["sim_time_s"]) / float(fall_s) if result.get("relaxed") and fall_s else None
    return MeasuredRun(result.get("sample"), result.get("model"),
                       (result.get("box_factor"), result.get("bed_depth_factor")),
                       core_s / (npart * steps), falls, source)


def checkpointed_run(checkpoint: dict, setup=None, source: str | None = None) -> MeasuredRun | None:
    """The cost per particle-step so far of a checkpointed run (its checkpoint.json as a
    dict; the particle count and bed from it or, where it has none, from ``setup``, the
    run's powderpack.deposit.Setup).  None where neither knows the particle count, and
    before the run has made FROZEN_AFTER fall times (its rows of packing history): the
    cost per step rises as the bed forms, so a younger one would price its sample low
    (benchmarks/checkpoint_maturity.py measures by how much)."""
    if len(checkpoint.get("state", {}).get("phi_history", ())) * HISTORY_INTERVAL < FROZEN_AFTER:
        return None
    steps, core_s = _steps_and_core_s(checkpoint)
    n = checkpoint.get("n_particles") or (len(setup.diameters_m) if setup is not None else None)
    bed = ((checkpoint["box_factor"], checkpoint["bed_depth_factor"]) if "box_factor" in checkpoint
           else bed_of(setup) if setup is not None else None)
    if not (steps > 0 and core_s > 0 and n and bed):
        return None
    cfg = checkpoint.get("config", {})
    return MeasuredRun(cfg.get("sample"), cfg.get("model"), tuple(bed), core_s / (float(n) * steps),
                       None, source)


def measured_rates(patterns=("results/**/result.json",),
                   checkpoints=("results/**/checkpoint.json",)) -> Rates:
    """Rates from every result.json matching the glob patterns and every checkpoint.json
    of an unfinished run matching ``checkpoints`` (both relative to the repository root
    unless absolute); runs with no steps or no wall time are skipped."""
    runs = []
    for f in _result_files(patterns):
        try:
            runs.append(measured_run(json.loads(f.read_text()), str(f.parent)))
        except (OSError, ValueError):
            continue
    for f in _result_files(checkpoints):
        if (f.parent / "result.json").exists():
            continue
        try:
            runs.append(checkpointed_run(json.loads(f.read_text()), source=str(f.parent)))
        except (OSError, ValueError):
            continue
    return Rates(tuple(r for r in runs if r is not None))


def _steps_and_core_s(checkpoint: dict) -> tuple[float, float]:
    """(steps made, core-seconds spent) of a checkpointed run (its checkpoint.json)."""
    state = checkpoint.get("state", {})
    return (float(state.get("steps", 0)),
            core_seconds(state.get("core_before_s"), state.get("wall_before_s", 0.0),
                         checkpoint.get("mpi_ranks")))


def bed_of(setup) -> tuple:
    """(box factor, bed depth factor) of the run ``setup`` describes: the peers it is priced by."""
    return (setup.preset.box_factor, setup.preset.bed_depth_factor)


@dataclasses.dataclass(frozen=True)
class RowCost:
    """The expected cost of one run (SI; core_hours at one core per rank)."""

    n_particles: int
    stiffness_scale: float
    dt_s: float
    fall_time_s: float
    expected_falls: float
    limit_falls: float
    steps: float
    particle_steps: float
    core_hours: float
    core_hours_limit: float
    core_s_per_particle_step: float = 0.0    # the rate it is priced at
    steps_done: float = 0.0          # a checkpointed run: the steps it has made
    spent_core_hours: float = 0.0    # ... and what they cost
    left_core_hours: float | None = None    # expected for the rest (None: core_hours)

    @property
    def core_hours_left(self) -> float:
        return self.core_hours if self.left_core_hours is None else self.left_core_hours


def row_cost(setup, rates: Rates) -> RowCost:
    """Expected cost of the run that ``setup`` (powderpack.deposit.Setup) describes."""
    # priced in fall times from rest, the unit of the time limit whatever the release speed
    limit = setup.preset.time_limit_falls
    if setup.config.time_limit_s is not None:
        limit = setup.config.time_limit_s / setup.rest_fall_time_s
    return expected_cost(rates, (setup.config.sample, setup.config.model, bed_of(setup)),
                         len(setup.diameters_m), setup.dt_s, setup.rest_fall_time_s, limit,
                         setup.preset.stiffness_scale)


def expected_cost(rates: Rates, who: tuple, n_particles: int, dt_s: float, fall_time_s: float,
                  limit_falls: float, stiffness_scale: float = math.nan) -> RowCost:
    """Expected cost of a run of ``who`` = (sample, model, bed) with N particles at time
    step dt (s), fall time t_fall (s) and a time limit of ``limit_falls`` fall times:
    steps = min(falls, limit) t_fall / dt, core-hours = c N steps / 3600."""
    falls = min(rates.falls(*who), limit_falls)
    steps = falls * fall_time_s / dt_s
    rate = rates.rate(*who)
    return RowCost(n_particles, stiffness_scale, dt_s, fall_time_s, falls, limit_falls,
                   steps, n_particles * steps, rate * n_particles * steps / 3600.0,
                   rate * n_particles * limit_falls * fall_time_s / dt_s / 3600.0, rate)


# the most one row may be expected to take: five times the paper preset's largest row
# (sample a, about 1,800 core-hours, results/paper_cost.json); more is a mistyped table
MAX_ROW_CORE_HOURS = 10_000.0


def refusal(row: RowCost) -> str | None:
    """Why a row is not run though its set-up is valid (None: it may run)."""
    if not row.core_hours <= MAX_ROW_CORE_HOURS:
        return (f"expected {row.core_hours:,.0f} core-hours ({row.n_particles} particles, "
                f"{row.steps:.3g} steps), over the {MAX_ROW_CORE_HOURS:,.0f} one row may take")
    return None


def resumed_cost(row: RowCost, checkpoint: dict) -> RowCost:
    """The cost of the rest of a checkpointed run (``checkpoint``: its checkpoint.json):
    the steps from the checkpoint to the expected ones or, past them, to the next row of
    the packing history (every HISTORY_INTERVAL fall times, where the frozen rules are
    checked), at most to the time limit; at the larger of the run's own cost per
    particle-step so far and the row's expected one (the cost per step rises as the bed
    closes and its contacts multiply).  Before its expected steps the rest is no less
    than the row's expected core-hours minus those spent: a young run's early steps ran
    cheap (benchmarks/checkpoint_maturity.py), so its rest costs more than the mean."""
    done, spent_core_s = _steps_and_core_s(checkpoint)
    if done <= 0:
        return row
    rate = max(spent_core_s / (row.n_particles * done), row.core_s_per_particle_step)
    limit_steps = row.limit_falls * row.fall_time_s / row.dt_s
    row_steps = HISTORY_INTERVAL * row.fall_time_s / row.dt_s
    next_row = (math.floor(done / row_steps) + 1) * row_steps
    left_steps = min(max(row.steps, next_row), limit_steps) - done
    left_core_h = rate * row.n_particles * left_steps / 3600.0
    if done < row.steps:
        left_core_h = max(left_core_h, row.core_hours - spent_core_s / 3600.0)
    return dataclasses.replace(row, steps_done=done, spent_core_hours=spent_core_s / 3600.0,
                               left_core_hours=left_core_h)


def makespan_hours(row_hours, jobs: int, ranks: int) -> float:
    """Wall time (h) of rows run in table order on ``jobs`` slots of ``ranks`` ranks each:
    each row starts on the first free slot (what `batch` does)."""
    slots = [0.0] * max(1, jobs)
    for h in row_hours:
        k = slots.index(min(slots))
        slots[k] += h / ranks
    return max(slots) if row_hours else 0.0


def batch_eta_hours(todo_hours, left_hours, measured_core_h: float, expected_core_h: float,
                    elapsed_h: float, jobs: int, ranks: int) -> float:
    """Wall time (h) a batch still needs.  ``todo_hours``: expected core-hours of every row
    the batch set out to run, in table order; ``left_hours``: those of the rows not yet
    started; ``measured_core_h`` / ``expected_core_h``: what the finished rows cost
    against what they were expected to (their ratio corrects the estimate; 1 before any
    row finishes).  The larger of what the whole batch then takes minus ``elapsed_h``, and
    what the rows not started take on their own, so it never falls below zero."""
    ratio = measured_core_h / expected_core_h if expected_core_h > 0 else 1.0
    return max(makespan_hours(todo_hours, jobs, ranks) * ratio - elapsed_h,
               makespan_hours(left_hours, jobs, ranks) * ratio)


def format_hours(h: float) -> str:
    if not math.isfinite(h):
        return "?"
    return f"{h * 60:.0f} min" if h < 2 else f"{h:.1f} h"
