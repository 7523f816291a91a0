"""Helpers that the test modules of several folders share, one module a topic:

laws        the pairs of sizes the compiled law is checked on
model       the material and the pairs of radii of the NumPy twin's tests
beds        lattice beds, LAMMPS dumps and PSD tables written for a test
cli         a parser of the psd, phi and contacts subcommands
data        the committed inputs (tests/data, results/quick), synthetic convergence and results tables
deposition  the small deposition of the set-up and driver tests
yade        running YADE's scripts, and the small deposition of the YADE tests
"""
