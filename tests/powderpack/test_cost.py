"""What a batch costs before it runs (powderpack.cost)."""

import math


def test_cost_of_a_table_in_table_order():
    """Rows start on the first free slot in table order: 4 rows of 1 h on 2 jobs take 2 h,
    on 2 jobs of 2 ranks 1 h; an empty table takes nothing."""
    from powderpack import cost

    assert cost.makespan_hours([1, 1, 1, 1], jobs=2, ranks=1) == 2
    assert cost.makespan_hours([1, 1, 1, 1], jobs=2, ranks=2) == 1
    assert cost.makespan_hours([3, 1, 1, 1], jobs=2, ranks=1) == 3
    assert cost.makespan_hours([], jobs=2, ranks=1) == 0


def test_batch_eta_from_the_estimate_corrected_by_finished_rows():
    """Rows of 6, 1, 1, 1 expected core-hours on 2 jobs take 6 h (the long row sets it).
    Before any row finishes, at 0.5 h: 5.5 h left.  The first small row finished in half
    its estimate, with two rows not started: the estimate halves, 3 h - 0.5 h = 2.5 h.
    Late in the batch the rows not started bound it from below, never below zero."""
    from powderpack import cost

    todo = [6, 1, 1, 1]
    assert cost.batch_eta_hours(todo, [1, 1], 0, 0, 0.5, jobs=2, ranks=1) == 5.5
    assert cost.batch_eta_hours(todo, [1, 1], 0.5, 1, 0.5, jobs=2, ranks=1) == 2.5
    assert cost.batch_eta_hours(todo, [1], 1, 1, 7.0, jobs=2, ranks=1) == 1
    assert cost.batch_eta_hours(todo, [], 1, 1, 7.0, jobs=2, ranks=1) == 0


def test_a_checkpointed_run_costs_its_rest():
    """A run of 1000 particles expected to take 1e6 steps (limit 3e6), checkpointed at
    4e5 steps after 200 s on 2 ranks (1e-6 core-s per particle-step, above the model's
    5e-7): its rest is 6e5 steps at 1e-6, 1/6 core-hour; 400 s spent.  Past its expected
    steps (at 1.1e6, not relaxed) it runs to the next history row (every half fall time,
    2.5e5 steps: at 1.25e6), and at its limit nothing.  A young run, at 2e5 steps after
    20 s on 1 rank (1e-7: its cheap start), costs what the row expects minus what it spent,
    500 - 20 core-s, not its 8e5 steps left at the model's rate (400 core-s)."""
    from powderpack import cost

    row = cost.RowCost(1000, 0.01, 1e-9, 5e-4, 2.0, 6.0, 1e6, 1e9, 5e-7 * 1e9 / 3600,
                       5e-7 * 3e9 / 3600, core_s_per_particle_step=5e-7)
    ck = {"state": {"steps": 4e5, "wall_before_s": 200.0}, "mpi_ranks": 2}
    rest = cost.resumed_cost(row, ck)
    assert math.isclose(rest.core_hours_left, 6e5 * 1000 * 1e-6 / 3600)
    assert math.isclose(rest.spent_core_hours, 400 / 3600) and rest.core_hours == row.core_hours
    past = cost.resumed_cost(row, {"state": {"steps": 1.1e6, "wall_before_s": 200.0}})
    assert math.isclose(past.core_hours_left, 1.5e5 * 1000 * 5e-7 / 3600)    # the model's rate
    at_limit = cost.resumed_cost(row, {"state": {"steps": 3e6, "wall_before_s": 200.0}})
    assert at_limit.core_hours_left == 0
    young = cost.resumed_cost(row, {"state": {"steps": 2e5, "wall_before_s": 20.0}})
    assert math.isclose(young.core_hours_left, (500 - 20) / 3600)
    assert cost.resumed_cost(row, {"state": {"steps": 0}}).core_hours_left == row.core_hours


def test_a_run_is_priced_by_its_cpu_time_where_it_has_one():
    """A run of 1000 particles x 1e6 steps that waited on a shared machine (wall 3000 s on
    2 ranks, CPU 2000 core-s) costs 2e-6 core-s per particle-step, not 6e-6; a run that
    recorded no CPU time (or 0) costs its wall x ranks; a checkpoint likewise."""
    from powderpack import cost

    r = {"steps": 1e6, "wall_s": 3000.0, "n_particles": 1000, "mpi_ranks": 2, "sim_time_s": 1.0}
    assert math.isclose(cost.measured_run(dict(r, core_s=2000.0)).core_s_per_particle_step, 2e-6)
    for old in (r, dict(r, core_s=None), dict(r, core_s=0.0)):
        assert math.isclose(cost.measured_run(old).core_s_per_particle_step, 6e-6)
    ck = {"state": {"steps": 4e5, "wall_before_s": 200.0, "core_before_s": 150.0}, "mpi_ranks": 2}
    assert cost._steps_and_core_s(ck) == (4e5, 150.0)


def test_rates_from_peers_and_the_samples_own_runs():
    """Runs (sample, model, bed: cost per particle-step in 1e-7 core-s, fall times):
    x jkr 6x10 (2, 2), y jkr 6x10 (4, 3), z none 6x10 (1, 2), x jkr 3.5x10 (1, 1).
    A new sample of jkr in the 6x10 bed costs its peers' median, 3.  Sample y costs
    twice its peers among the other samples (4 against x's 2), so y of none costs 2 x 1
    and relaxes in 2 x 3/2 fall times.  Sample x costs 0.5 (2 against y's 4) and 0.25
    (1 against jkr's other runs, none in its bed) of its peers: x jkr 6x10 costs 4 x
    0.375 = 1.5.  With no peer in the bed the model's runs price it (median of 2, 4, 1),
    with no run of the model every run (1.5), with no run at all the fallback, with the
    sample's own runs only those.  A checkpointed run counts for the cost, not for the
    fall times."""
    from powderpack import cost

    B, S = (6.0, 10.0), (3.5, 10.0)
    rates = cost.Rates((cost.MeasuredRun("x", "jkr", B, 2.0, 2.0), cost.MeasuredRun("y", "jkr", B, 4.0, 3.0),
                        cost.MeasuredRun("z", "none", B, 1.0, 2.0), cost.MeasuredRun("x", "jkr", S, 1.0, 1.0)))
    assert math.isclose(rates.rate("w", "jkr", B), 3.0)
    assert math.isclose(rates.rate("y", "none", B), 2.0)
    assert math.isclose(rates.falls("y", "none", B), 3.0)
    assert math.isclose(rates.rate("x", "jkr", B), 1.5)
    assert math.isclose(rates.rate("w", "jkr", (4.5, 6.0)), 2.0)
    assert math.isclose(rates.rate("w", "jkr+vdw", B), 1.5)
    assert cost.Rates().rate("w", "jkr", B) == cost.FALLBACK["core_s_per_particle_step"]
    assert cost.Rates(rates.runs[:1]).rate("x", "jkr", B) == 2.0
    running = rates.with_runs([cost.MeasuredRun("w", "none", B, 2.0)])
    assert math.isclose(running.rate("w", "jkr", B), 3.0 * 2.0)
    assert math.isclose(running.falls("w", "none", B), 2.0) and running.n_runs == 5


def test_a_checkpoint_prices_its_sample():
    """A checkpoint of sample b (jkr+vdw, 6x10 bed) at 1e6 steps of 1000 particles after
    400 s on 1 rank, past two fall times (four rows of packing history, one per half fall
    time), costs 4e-7 core-s per particle-step; one that does not record its particles
    takes them from the run's set-up, or counts for nothing; before its first step it
    counts for nothing, and so it does at 1.5 fall times (three rows), where a run's cost
    per step so far is still well below its mean (the frozen rules start at two).  The
    same folder found twice (committed and in the batch's --out) counts once."""
    from types import SimpleNamespace

    from powderpack import cost

    rows = [[0.0] * 6] * 4
    ck = {"config": {"sample": "b", "model": "jkr+vdw"},
          "state": {"steps": 1e6, "wall_before_s": 400.0, "phi_history": rows},
          "mpi_ranks": 1, "n_particles": 1000, "box_factor": 6.0, "bed_depth_factor": 10.0}
    run = cost.checkpointed_run(ck, source="/r/b")
    assert (run.sample, run.model, run.bed, run.relax_falls) == ("b", "jkr+vdw", (6.0, 10.0), None)
    assert math.isclose(run.core_s_per_particle_step, 4e-7)
    old = {k: v for k, v in ck.items() if k not in ("n_particles", "box_factor", "bed_depth_factor")}
    setup = SimpleNamespace(diameters_m=[1e-6] * 500, preset=SimpleNamespace(box_factor=6.0, bed_depth_factor=10.0))
    assert math.isclose(cost.checkpointed_run(old, setup).core_s_per_particle_step, 8e-7)
    assert cost.checkpointed_run(old) is None
    assert cost.checkpointed_run(dict(ck, state={"steps": 0, "phi_history": rows})) is None
    assert cost.checkpointed_run(dict(ck, state=dict(ck["state"], phi_history=rows[:3]))) is None
    assert cost.Rates((run,)).with_runs([run, cost.MeasuredRun("b", "none", (6.0, 10.0), 1e-7)]).n_runs == 2


def test_cost_check_summary_of_priced_runs():
    """Three runs at 1, 2 and 1/2 times their estimate of 1 core-hour: ratios 0.50-2.00,
    median 1.00, SD of the log ratio ln 2 * sqrt(2/3) = 0.566, sums 3.5 / 3 = 1.17; the
    2-times run is named (outside 0.6-1.6) and so is the half, the one at 1 is not."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "cost_check.py"
    spec = importlib.util.spec_from_file_location("cost_check", path)
    cost_check = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cost_check)
    rows = [("even", 1.0, 1.0), ("slow", 1.0, 2.0), ("fast", 1.0, 0.5)]
    assert math.isclose(math.log(2) * math.sqrt(2 / 3), 0.566, abs_tol=5e-4)
    assert cost_check.summary(rows) == (
        "the 3 runs took 0.50–2.00 times their estimate, median 1.00, standard deviation "
        "of the log ratio 0.57, 1.17 times in sum")
    text = cost_check.markdown(rows, "results/x")
    assert "`slow` 2.00 (2.00 against 1.00), `fast` 0.50 (0.50 against 1.00)" in text
    assert "`even`" not in text
