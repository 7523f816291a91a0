"""A batch of runs (`powderpack batch`): the parameter table (table), the plan of its rows
and their checks (plan), the progress report (progress) and the runner (runner)."""
