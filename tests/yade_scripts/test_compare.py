"""The YADE/LAMMPS cross-check table (yade_scripts/compare.py), without YADE."""
from __future__ import annotations

import compare  # noqa: E402  (yade_scripts/ is on sys.path: tests/conftest.py)


def test_pairs_compared_only_at_the_same_particles_and_stiffness():
    """A YADE row of sample i at S = 1/200 (the previous quick table's softening) is not
    the same deposition as the quick run at S = 1/1000, nor as one with other particles:
    the row names what differs instead of a Delta Phi whose |value| <= 0.02 would mean
    nothing.  Same N and S: comparable."""
    yade = {"n_particles": 1368, "stiffness_scale": 0.005}
    assert compare.mismatch(yade, {"n_particles": 1368, "stiffness_scale": 0.005}) is None
    assert compare.mismatch(yade, {"n_particles": 1368, "stiffness_scale": 0.001}) == \
        "S 0.005 (YADE) vs 0.001 (LAMMPS)"
    assert compare.mismatch(yade, {"n_particles": 1334, "stiffness_scale": 0.005}) == \
        "N 1368 (YADE) vs 1334 (LAMMPS)"
