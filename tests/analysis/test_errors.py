"""The messages of bad input (analysis.errors.plain): a NumPy number prints as Python
prints it."""
import numpy as np
import pytest

from analysis.model import forces
from tests.helpers.model import MAT


def test_error_messages_print_numpy_numbers_plainly():
    """A NumPy scalar in a message reads as the number (r1_m=-1e-06), not as its repr
    (np.float64(-1e-06)): the messages are for people."""
    from analysis.model import collision

    with pytest.raises(ValueError) as bad_radius:
        forces.normal_force(0.0, np.float64(-1e-6), 1e-6, "none", MAT)
    with pytest.raises(ValueError) as bad_e:
        collision.damping_time_from_restitution(np.float64(1.5), 5e-6, 1.0, MAT)
    for exc in (bad_radius, bad_e):
        assert "np." not in str(exc.value) and "float64" not in str(exc.value)
    assert "r1_m=-1e-06" in str(bad_radius.value) and "e=1.5" in str(bad_e.value)
