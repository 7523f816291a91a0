"""What a batch costs before it runs (powderpack.cost)."""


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
