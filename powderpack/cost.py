"""What a deposition will cost before it runs: steps, particle-steps and core-hours.

A run of N particles at time step dt that relaxes after T of simulated time takes
T/dt steps and costs c N T/dt core-seconds, where c (core-seconds per particle-step) and
the relaxation time in fall times T/t_fall are taken from finished runs (their
result.json): the median over the runs of the same model, else over all runs.  MPI
ranks are assumed to scale perfectly (the core-hours stay the same, the wall time
divides); the estimate is an expectation, not a bound: the upper bound is the time
limit (the preset's fall times).
"""
from __future__ import annotations

import dataclasses
import glob
import json
import math
import statistics
from pathlib import Path

from analysis.paths import REPO_ROOT
from analysis.sample.relaxation import HISTORY_INTERVAL

# used only where no finished run of any model is known (a fresh study folder)
FALLBACK_CORE_S_PER_PARTICLE_STEP = 2.0e-7
FALLBACK_RELAX_FALLS = 2.5


@dataclasses.dataclass(frozen=True)
class Rates:
    """Measured medians: core-seconds per particle-step and relaxation time in fall
    times, per model (key None: over every model), and how many runs gave them."""

    core_s_per_particle_step: dict
    relax_falls: dict
    n_runs: int

    def rate(self, model: str) -> float:
        return self.core_s_per_particle_step.get(model, self.core_s_per_particle_step.get(
            None, FALLBACK_CORE_S_PER_PARTICLE_STEP))

    def falls(self, model: str) -> float:
        return self.relax_falls.get(model, self.relax_falls.get(None, FALLBACK_RELAX_FALLS))


def _result_files(patterns) -> list[Path]:
    """The result.json files matching the glob patterns (relative to the repository root
    unless absolute), each once however many patterns match it."""
    found = {}
    for pattern in patterns:
        root = "" if Path(pattern).is_absolute() else str(REPO_ROOT) + "/"
        for f in glob.glob(root + pattern, recursive=True):
            found.setdefault(Path(f).resolve(), None)
    return list(found)


def measured_rates(patterns=("results/**/result.json",)) -> Rates:
    """Rates from every result.json matching the glob patterns (relative to the
    repository root unless absolute); runs with no steps or no wall time are skipped."""
    per_step, falls = {}, {}
    n = 0
    for f in _result_files(patterns):
        try:
            r = json.loads(f.read_text())
            steps, wall, npart = float(r["steps"]), float(r["wall_s"]), float(r["n_particles"])
            model = r.get("model")
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if not (steps > 0 and wall > 0 and npart > 0):
            continue
        n += 1
        cores = float(r.get("mpi_ranks") or 1)
        per_step.setdefault(model, []).append(wall * cores / (npart * steps))
        if r.get("relaxed") and r.get("fall_time_s"):
            falls.setdefault(model, []).append(float(r["sim_time_s"]) / float(r["fall_time_s"]))

    def medians(d):
        out = {k: statistics.median(v) for k, v in d.items() if v}
        every = [x for v in d.values() for x in v]
        if every:
            out[None] = statistics.median(every)
        return out
    return Rates(medians(per_step), medians(falls), n)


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
    steps_done: float = 0.0          # a checkpointed run: the steps it has made
    spent_core_hours: float = 0.0    # ... and what they cost
    left_core_hours: float | None = None    # expected for the rest (None: core_hours)

    @property
    def core_hours_left(self) -> float:
        return self.core_hours if self.left_core_hours is None else self.left_core_hours


def row_cost(setup, rates: Rates) -> RowCost:
    """Expected cost of the run that ``setup`` (powderpack.deposit.Setup) describes."""
    limit = setup.preset.time_limit_falls
    if setup.config.time_limit_s is not None:
        limit = setup.config.time_limit_s / setup.fall_time_s
    falls = min(rates.falls(setup.config.model), limit)
    n = len(setup.diameters_m)
    steps = falls * setup.fall_time_s / setup.dt_s
    rate = rates.rate(setup.config.model)
    return RowCost(n, setup.preset.stiffness_scale, setup.dt_s, setup.fall_time_s, falls, limit,
                   steps, n * steps, rate * n * steps / 3600.0,
                   rate * n * limit * setup.fall_time_s / setup.dt_s / 3600.0)


def resumed_cost(row: RowCost, checkpoint: dict, rates: Rates, model: str) -> RowCost:
    """The cost of the rest of a checkpointed run (``checkpoint``: its checkpoint.json):
    the steps from the checkpoint to the expected ones or, past them, to the next row of
    the packing history (every HISTORY_INTERVAL fall times, where the frozen rules are
    checked), at most to the time limit; at the larger of the run's own cost per
    particle-step so far and the model's median (the cost per step rises as the bed
    closes and its contacts multiply)."""
    state = checkpoint.get("state", {})
    done = float(state.get("steps", 0))
    spent_core_s = float(state.get("wall_before_s", 0.0)) * float(checkpoint.get("mpi_ranks") or 1)
    if done <= 0:
        return row
    rate = max(spent_core_s / (row.n_particles * done), rates.rate(model))
    limit_steps = row.limit_falls * row.fall_time_s / row.dt_s
    row_steps = HISTORY_INTERVAL * row.fall_time_s / row.dt_s
    next_row = (math.floor(done / row_steps) + 1) * row_steps
    left_steps = min(max(row.steps, next_row), limit_steps) - done
    return dataclasses.replace(row, steps_done=done, spent_core_hours=spent_core_s / 3600.0,
                               left_core_hours=rate * row.n_particles * left_steps / 3600.0)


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
