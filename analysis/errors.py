"""The error type of bad input, and numbers as its messages print them."""
from __future__ import annotations


class ParameterError(ValueError):
    """A physical parameter is out of its allowed range; the message names it."""


def plain(value):
    """A number for a message, as Python prints it: a NumPy scalar becomes its Python value
    (np.float64(-1.0) -> -1.0); anything else is returned as it is."""
    return value.item() if type(value).__module__ == "numpy" and hasattr(value, "item") else value
