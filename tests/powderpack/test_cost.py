"""What a batch costs before it runs (powderpack.cost)."""


def test_cost_of_a_table_in_table_order():
    """Rows start on the first free slot in table order: 4 rows of 1 h on 2 jobs take 2 h,
    on 2 jobs of 2 ranks 1 h; an empty table takes nothing."""
    from powderpack import cost

    assert cost.makespan_hours([1, 1, 1, 1], jobs=2, ranks=1) == 2
    assert cost.makespan_hours([1, 1, 1, 1], jobs=2, ranks=2) == 1
    assert cost.makespan_hours([3, 1, 1, 1], jobs=2, ranks=1) == 3
    assert cost.makespan_hours([], jobs=2, ranks=1) == 0
